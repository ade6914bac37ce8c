"""Projecting sampled velocity fields onto jet particles, and summaries of imported fields.

``projection.project`` lays particles out, chooses sigma (``sigma_sweep``), fits them
(``grid_fit``: the sparse design matrix of ``least_squares`` or matrix-free CGLS over
``grid_design``) and reports the result (``projection_report``).  ``field_summary`` gives
the first look at an imported field; ``baselines`` the naive stores a fit is compared with.
"""
