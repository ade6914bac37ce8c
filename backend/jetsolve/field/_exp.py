"""exp(-y) written out, so that the compiled loops over particles vectorise.

exp(-y) = 2^k exp(f) with k = round(-y / ln 2), a Cody-Waite reduction
f = -y - k ln 2 (|f| <= ln 2 / 2, ln 2 split in two so k ln2_hi is exact) and the
degree-13 Taylor polynomial of exp(f), whose truncation error is below
(ln 2 / 2)^14 / 14! e^(ln 2 / 2) = 5.9e-18.  Rounding in the Horner evaluation brings the
relative error to about one ulp; ``EXP_REL_ERROR`` is the bound the tests check over
[0, 708].  For y > 708 (exp(-y) < 3.3e-308) it returns 0.
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import njit, prange, types
from numba.extending import intrinsic

__all__ = ["EXP_REL_ERROR", "_LOOP_MATH", "_exp_neg", "exp_neg"]

#: Bound on the relative error of the hand-written exp(-y) over 0 <= y <= 708.
EXP_REL_ERROR = 1e-15

# exp constants: fdlibm's split of ln 2 (ln2_hi has 11 trailing zero bits).
_LOG2E = 1.4426950408889634
_LN2_HI = 6.93147180369123816490e-01
_LN2_LO = 1.90821492927058770002e-10
_Y_MAX = 708.0
_C2 = 1.0 / 2.0
_C3 = 1.0 / 6.0
_C4 = 1.0 / 24.0
_C5 = 1.0 / 120.0
_C6 = 1.0 / 720.0
_C7 = 1.0 / 5040.0
_C8 = 1.0 / 40320.0
_C9 = 1.0 / 362880.0
_C10 = 1.0 / 3628800.0
_C11 = 1.0 / 39916800.0
_C12 = 1.0 / 479001600.0
_C13 = 1.0 / 6227020800.0

# Pair loops may reassociate sums (that is what lets them vectorise) but keep
# NaN/Inf semantics; the exp itself only contracts to FMA (no reassociation,
# which would undo the Cody-Waite reduction).
_LOOP_MATH = {"nsz", "arcp", "contract", "reassoc"}
_EXP_MATH = {"contract"}


def exp_neg(y) -> np.ndarray:
    """The kernels' exp(-y) for y >= 0, elementwise (for tests and checks)."""
    y = np.asarray(y, dtype=float)
    if np.any(~(y >= 0)):
        raise ValueError("y must be >= 0 (and not NaN)")
    out = np.empty(y.size)
    _exp_neg_array(np.ascontiguousarray(y).ravel(), out)
    return out.reshape(y.shape)


@intrinsic
def _bits_to_float(typingctx, bits):
    """Reinterpret an int64 as the float64 with the same bits."""
    sig = types.float64(types.int64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return sig, codegen


@njit(cache=True, fastmath=_EXP_MATH)
def _exp_neg(y):
    x = -min(y, _Y_MAX)
    k = np.int64(x * _LOG2E - 0.5)  # x <= 0: truncation of x/ln2 - 1/2 rounds to nearest
    kf = np.float64(k)
    f = (x - kf * _LN2_HI) - kf * _LN2_LO
    e = _C13
    e = e * f + _C12
    e = e * f + _C11
    e = e * f + _C10
    e = e * f + _C9
    e = e * f + _C8
    e = e * f + _C7
    e = e * f + _C6
    e = e * f + _C5
    e = e * f + _C4
    e = e * f + _C3
    e = e * f + _C2
    e = e * f + 1.0
    e = e * f + 1.0
    e = e * _bits_to_float((k + 1023) << 52)
    return e if y <= _Y_MAX else 0.0


@njit(cache=True, parallel=True)
def _exp_neg_array(y, out):
    for i in prange(y.size):
        out[i] = _exp_neg(y[i])
