"""Settings every test shares: the name Starlette's TestClient sends in ``Host``.

``TestClient`` requests ``http://testserver``; the server answers only the names it is told
(``JETFIELD_ALLOWED_HOSTS``), and the tests tell it this one the way a user would.
"""

import os

TEST_CLIENT_HOST = "testserver"


def pytest_configure() -> None:
    named = os.environ.get("JETFIELD_ALLOWED_HOSTS", "")
    os.environ["JETFIELD_ALLOWED_HOSTS"] = ",".join(filter(None, (named, TEST_CLIENT_HOST)))
