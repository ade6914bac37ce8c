"""Jetfield web API: a FastAPI app over the ``jetsolve`` numerical core (its public API only).

Build the app with :func:`app.main.create_app`; run it with ``python -m app``.

- ``main.py``: the composition root, ``__main__.py``: uvicorn.
- ``routers/``: one per resource; HTTP in, a service call, HTTP out.
- ``models/``: the pydantic request and response bodies.
- ``services/``: the logic, one module per resource; raises ``core.errors`` kinds.
- ``session/``: the live editing session over the WebSocket.
- ``jobs/``: background jobs with progress and cancel.
- ``store/``: the preset database; ``field_cache/``: imported fields kept for a while.
- ``core/``: settings, errors and their handlers, dependencies, limits, shared answers.
"""
