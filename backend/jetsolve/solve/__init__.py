"""Trace-constrained momentum solves: particles that meet velocity and gradient targets.

``momenta.solve_momenta`` is the entry point: ``assembly`` builds the collocation matrix (the
numpy reference, or ``_assembly_compiled``), ``factorised`` solves it and estimates its
condition (with ``band`` for particles along curves), ``residual`` measures a solution on
the field itself, and ``combined`` gives the gradient targets of the "combined" mode.
"""
