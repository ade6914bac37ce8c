"""Curves, frames along them, point layouts, profiles and gradient templates.

``curves`` (the base class, circles, helices) and ``splines`` are parametrised curves with
arc length and even sampling; ``frames`` the Frenet and Bishop frames along them;
``layouts`` regular grids and Poisson disks of points; ``profiles`` values along a curve
(sigma, speed, twist); ``templates`` the named velocity-gradient templates.
"""
