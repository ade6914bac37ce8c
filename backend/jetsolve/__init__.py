"""jetsolve: the numerical core of Jetfield (numpy and scipy only).

Kernels, jet-particle fields, trace-constrained momentum solves, curve frames and
generators, streamline integration, and the scene format.  See
``../shared/docs/conventions.md`` in the project for the index and sign conventions.

``import jetsolve`` loads nothing heavy (the console script sets BLAS threads before
numpy loads); ``jetsolve.JetField`` and ``jetsolve.FieldSample`` load on first use.
"""

__all__ = ["FieldSample", "JetField"]
__version__ = "0.1.0"


def __getattr__(name):
    if name in __all__:
        from . import field

        return getattr(field, name)
    raise AttributeError(f"module 'jetsolve' has no attribute {name!r}")
