"""The warm-up compiles the dynamics' sums too, so a server's first simulation does not wait."""

from jetsolve import warmup
from jetsolve.dynamics import _rates_compiled


def test_the_dynamics_warm_up_compiles_the_pair_sums():
    warmup._warm_up_dynamics()
    assert _rates_compiled._sums.signatures  # compiled (or loaded from numba's cache)
