"""The app's logic, one module per resource; the routers call these and translate the answers.

A service raises the errors of :mod:`app.core.errors` (``NotFound``, ``Invalid``, ...) with the
JSON pointer of the request part at fault; it knows nothing of HTTP otherwise.
"""
