"""Evaluating u and grad u of a set of jet particles, and fields sampled on grids.

``jet_field.JetField`` is the field of 0-jet and 1-jet particles, evaluated by the numpy
reference or by the compiled cell-list pair sums (``_pair_sums`` and the private modules
behind it, numba).  ``sampling`` has the cell-centred ``GridSpec`` and the slab-wise
sampling of a field; ``grid_field.GridField`` holds samples on a grid and interpolates them.
"""
