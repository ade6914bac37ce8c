"""Jetfield web API: a FastAPI app over the ``jetsolve`` numerical core.

Build the app with :func:`app.main.create_app`; run it with ``python -m app``.
"""
