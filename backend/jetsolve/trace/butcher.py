"""Butcher tableaus of the explicit Runge-Kutta methods used for streamlines.

Notes
-----
An explicit s-stage method for y' = f(y) with step h::

    k_i   = f(y + h sum_{j<i} a[i, j] k_j),   (c_i = sum_j a[i, j])
    y_new = y + h sum_i b[i] k_i

An embedded pair also carries lower-order weights ``b_low``; the local error
estimate is ``h sum_i e[i] k_i`` with ``e = b - b_low`` (of order ``error_order``).
FSAL ("first same as last"): the last stage is evaluated at ``y_new``, so it is
the first stage of the next step.

Dormand-Prince 5(4): J. R. Dormand, P. J. Prince, "A family of embedded
Runge-Kutta formulae", J. Comp. Appl. Math. 6 (1980), with the coefficients
of Hairer, Norsett and Wanner, "Solving ODEs I", table II.5.2.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["ButcherTableau", "RK4", "DOPRI5", "TABLEAUS"]


class ButcherTableau(NamedTuple):
    """Coefficients of an explicit Runge-Kutta method.

    Attributes
    ----------
    name : str
    a : ndarray, shape (s, s)
        Strictly lower-triangular stage matrix.
    b : ndarray, shape (s,)
        Weights of the propagated solution.
    c : ndarray, shape (s,)
        Nodes, ``c = a.sum(axis=1)``.
    order : int
        Order of the propagated solution.
    b_low : ndarray, shape (s,) or None
        Weights of the embedded lower-order solution (None without a pair).
    e : ndarray, shape (s,) or None
        Error weights ``b - b_low``.
    error_order : int or None
        Order of ``b_low``; the step-size controller uses exponent
        ``-1 / (error_order + 1)``.
    fsal : bool
        The last stage is evaluated at the new point.
    """

    name: str
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    order: int
    b_low: np.ndarray | None
    e: np.ndarray | None
    error_order: int | None
    fsal: bool

    @property
    def stages(self) -> int:
        return self.b.shape[0]


def _frozen(values) -> np.ndarray:
    arr = np.array(values, dtype=float)
    arr.setflags(write=False)
    return arr


RK4 = ButcherTableau(
    name="rk4",
    a=_frozen(
        [
            [0.0, 0.0, 0.0, 0.0],
            [0.5, 0.0, 0.0, 0.0],
            [0.0, 0.5, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
        ]
    ),
    b=_frozen([1 / 6, 1 / 3, 1 / 3, 1 / 6]),
    c=_frozen([0.0, 0.5, 0.5, 1.0]),
    order=4,
    b_low=None,
    e=None,
    error_order=None,
    fsal=False,
)

_DP_B = [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0.0]
_DP_B_LOW = [5179 / 57600, 0.0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40]

DOPRI5 = ButcherTableau(
    name="dopri5",
    a=_frozen(
        [
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [1 / 5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [3 / 40, 9 / 40, 0.0, 0.0, 0.0, 0.0, 0.0],
            [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0, 0.0, 0.0],
            [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0, 0.0, 0.0],
            [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0.0, 0.0],
            _DP_B,
        ]
    ),
    b=_frozen(_DP_B),
    c=_frozen([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0]),
    order=5,
    b_low=_frozen(_DP_B_LOW),
    e=_frozen(np.subtract(_DP_B, _DP_B_LOW)),
    error_order=4,
    fsal=True,
)

TABLEAUS = {RK4.name: RK4, DOPRI5.name: DOPRI5}
