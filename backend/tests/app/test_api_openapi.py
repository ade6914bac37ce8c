from fastapi.testclient import TestClient


def test_openapi_documents_every_route_with_role_named_models(client: TestClient) -> None:
    response = client.get("/openapi.json")
    assert response.status_code == 200
    doc = response.json()
    assert set(doc["paths"]) >= {"/api/health", "/api/streamlines"}
    post = doc["paths"]["/api/streamlines"]["post"]
    assert post["requestBody"]["content"]["application/json"]["schema"]["$ref"].endswith(
        "/StreamlinesRequest"
    )
    assert post["responses"]["422"]["content"]["application/json"]["schema"]["$ref"].endswith(
        "/ErrorPublic"
    )
    schemas = doc["components"]["schemas"]
    assert {
        "StreamlinesRequest",
        "StreamlinesPublic",
        "PolylinePublic",
        "HealthPublic",
        "ErrorPublic",
    } <= set(schemas)
    assert set(schemas["StreamlinesRequest"]["properties"]) == {
        "scene",
        "maxLines",
        "seed",
        "field",
    }


def test_docs_page_is_served(client: TestClient) -> None:
    response = client.get("/docs")
    assert response.status_code == 200
    assert "swagger" in response.text.lower()
