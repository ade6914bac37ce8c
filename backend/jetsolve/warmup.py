"""Compile every numba kernel once, so the first edit, solve or trace does not wait for it.

numba caches compiled code on disk (``cache=True``); a warm-up on a machine that has compiled
before only loads that cache. The web app runs :func:`warm_up` in a background thread at start.
"""

from __future__ import annotations

import numpy as np

__all__ = ["warm_up"]


def _spinning_pair(dim: int):
    """Two particles, one of them a 1-jet, so both the 0-jet and 1-jet kernels compile."""
    from jetsolve.field.jet_field import JetField

    mu = np.zeros((2, dim, dim))
    mu[1, 0, 1], mu[1, 1, 0] = -1.0, 1.0
    return JetField(np.eye(2, dim), np.ones((2, dim)), mu, 0.5, backend="numba")


def _warm_up_field() -> None:
    for dim in (2, 3):
        field = _spinning_pair(dim)
        field.velocity_and_gradient(np.zeros((4, dim)))
        field.velocity_on_grid([np.linspace(-1, 1, 4)] * dim)


def _warm_up_tracer() -> None:
    """Both field modes, RK4 and DOPRI5 batches, and the evenly spaced 2D lines."""
    from jetsolve.trace._compiled_field import FastField
    from jetsolve.trace.streamlines import TraceParams, evenly_spaced_2d, trace_streamlines

    for dim in (2, 3):
        field = _spinning_pair(dim)
        lo, hi = (-1.0,) * dim, (1.0,) * dim
        params = TraceParams(step=0.1, max_steps=8, bounds_min=lo, bounds_max=hi)
        dopri = TraceParams(method="dopri5", step=0.1, max_steps=8)
        for mode in ("exact", "grid"):
            fast = FastField.for_field(field, mode, lo, hi)
            trace_streamlines(fast, np.zeros((2, dim)), params)
            trace_streamlines(fast, np.zeros((2, dim)), dopri)
            if dim == 2:
                evenly_spaced_2d(fast, params, 0.4, max_lines=2)


def _warm_up_dynamics() -> None:
    """The dynamics' pair sums (field only, and with the force p' needs); 2D runs as 3D."""
    from jetsolve.dynamics import _rates_compiled
    from jetsolve.dynamics.hamiltonian import JetState

    field = _spinning_pair(3)
    state = JetState(field.positions, field.momenta, field.mu, 0.5)
    _rates_compiled.compiled_rates(state)
    _rates_compiled.compiled_energy(state)


def _warm_up_deform() -> None:
    """The grid method's B-spline paths (with the Jacobian), as a frame deformation runs them."""
    from jetsolve.deform.flow import SteadyField
    from jetsolve.deform.grid_flow import backward_map

    for dim in (2, 3):
        field = SteadyField(_spinning_pair(dim))
        backward_map(field, [np.linspace(-1, 1, 4)] * dim, 0.1, 2, check_samples=0)


def warm_up() -> None:
    """Compile (or load from numba's cache) the field, assembly, tracer, dynamics and deform
    kernels."""
    from jetsolve.solve import _assembly_compiled

    _warm_up_field()
    _assembly_compiled.warm_up()
    _warm_up_tracer()
    _warm_up_dynamics()
    _warm_up_deform()
