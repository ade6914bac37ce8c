"""Streamlines of a velocity field: where they start, how they are integrated, when they stop.

``streamlines.py`` is the entry point: lines through given seeds (all at once or in batches)
and evenly spaced 2D lines (``evenly_spaced.py``), on any velocity callable.  Lines are
integrated in arc length by RK4, turn-limited RK4 or DOPRI5 (``steppers.py``, driven by
``integrate.py``) until an event of ``termination.py`` stops them; ``seeding.py`` makes seeds
(grids, planes, rings round particles, curves) and keeps a budget of them.  These numpy
modules are the reference; the private ``_compiled*.py`` modules run the same rules in numba
on a ``FastField`` (a JetField's exact sums or an interpolated grid), with the same lines,
and ``streamlines.py`` chooses by the velocity it is given.  ``scene_lines.py`` traces the
editor's lines of a solved scene (a quick coarse pass, then the full set).
"""
