"""jetsolve is the numerical core: importing any of its modules loads no web or database code."""

import pkgutil
import subprocess
import sys

import jetsolve

FORBIDDEN = ("fastapi", "starlette", "pydantic", "uvicorn", "sqlalchemy", "alembic", "httpx", "app")


def test_no_jetsolve_module_imports_web_code():
    modules = sorted(
        m.name
        for m in pkgutil.walk_packages(jetsolve.__path__, "jetsolve.")
        if not m.name.endswith("_vdb_worker")
    )
    assert "jetsolve.field.jet_field" in modules and "jetsolve.cli" in modules
    code = (
        "import importlib, sys\n"
        f"for name in {modules!r}: importlib.import_module(name)\n"
        f"print(sorted(m for m in sys.modules if m.split('.')[0] in {FORBIDDEN!r}))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"
