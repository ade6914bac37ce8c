"""jetsolve: the numerical core of Jetfield (numpy and scipy only).

Kernels, jet-particle fields, trace-constrained momentum solves, curve frames and
generators, streamline integration, and the scene format.  See
``../shared/docs/conventions.md`` in the project for the index and sign conventions.
"""

from .field import FieldSample, JetField

__all__ = ["FieldSample", "JetField"]
__version__ = "0.1.0"
