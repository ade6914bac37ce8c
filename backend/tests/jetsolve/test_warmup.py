"""The warm-up compiles the dynamics' sums and the deform paths too, so a server's first
simulation or frame deformation does not wait for numba."""

from jetsolve import warmup
from jetsolve.deform import _cubic
from jetsolve.dynamics import _rates_compiled


def test_the_dynamics_warm_up_compiles_the_pair_sums():
    warmup._warm_up_dynamics()
    assert _rates_compiled._sums.signatures  # compiled (or loaded from numba's cache)


def test_the_deform_warm_up_compiles_the_path_steps_of_both_dimensions():
    warmup._warm_up_deform()
    assert _cubic._rk4_step2.signatures and _cubic._rk4_step3.signatures
