"""Count the floating-point operations per pair of ``jetsolve.field.jet_field._pair_terms``.

The function is run once on instrumented arrays: every element an arithmetic
ufunc writes (add, subtract, multiply, divide, negative) is one flop, every
exp is counted separately (and as one flop in the totals), an einsum costs
its multiplications plus its additions over the full loop, a trace its
additions.  Broadcast products by constants (``xp * eye``) count every element
numpy computes, zeros included: the count is what the code executes, not the
minimum the formula needs.  The displacement (d subtractions) and the
accumulation into the output (d or d + d^2 additions) done by the callers are
added on top.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from jetsolve.field import jet_field as jet_field
from jetsolve.kernel.gaussian import kernel_coefficients

_ARITHMETIC = {np.add, np.subtract, np.multiply, np.divide, np.true_divide, np.negative}


class FlopCount(NamedTuple):
    """Operations per pair.

    Attributes
    ----------
    arithmetic : int
        +, -, *, / (and einsum/trace multiply-adds) per pair inside ``_pair_terms``.
    exp : int
        exp calls per pair.
    outside : int
        Displacement and accumulation per pair done by the callers.
    """

    arithmetic: int
    exp: int
    outside: int

    @property
    def total(self) -> int:
        """All of the above, exp counted as one flop."""
        return self.arithmetic + self.exp + self.outside


class _Counter:
    def __init__(self):
        self.flops = 0
        self.exp = 0


class _Counted(np.ndarray):
    """An ndarray whose arithmetic is tallied in the class attribute ``counter``."""

    counter: _Counter = _Counter()

    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
        args = [np.asarray(a) if isinstance(a, _Counted) else a for a in inputs]
        out = getattr(ufunc, method)(*args, **kwargs)
        if method == "__call__":
            if ufunc is np.exp:
                _Counted.counter.exp += np.size(out)
            elif ufunc in _ARITHMETIC:
                _Counted.counter.flops += np.size(out)
            else:
                raise NotImplementedError(f"flop count of ufunc {ufunc.__name__} is not defined")
        elif method == "reduce":
            _Counted.counter.flops += np.size(args[0]) - np.size(out)
        return _wrap(out)

    def __array_function__(self, func, types, args, kwargs):
        plain = [np.asarray(a) if isinstance(a, _Counted) else a for a in args]
        if func is np.einsum:
            _Counted.counter.flops += _einsum_flops(plain[0], plain[1:])
        elif func is np.trace:
            a = plain[0]
            axes = (kwargs.get("axis1", 0), kwargs.get("axis2", 1))
            k = min(a.shape[axes[0]], a.shape[axes[1]])
            _Counted.counter.flops += (a.size // (a.shape[axes[0]] * a.shape[axes[1]])) * (k - 1)
        elif func not in (np.swapaxes, np.transpose, np.broadcast_to):
            raise NotImplementedError(f"flop count of {func.__name__} is not defined")
        return _wrap(func(*plain, **kwargs))


def _wrap(out):
    return out.view(_Counted) if isinstance(out, np.ndarray) else out


def _einsum_flops(subscripts: str, operands) -> int:
    inputs, output = subscripts.replace(" ", "").split("->")
    sizes = {}
    for spec, op in zip(inputs.split(","), operands):
        for letter, size in zip(spec, np.shape(op)):
            sizes[letter] = size
    loop = int(np.prod([sizes[c] for c in sizes]))
    out_size = int(np.prod([sizes[c] for c in output])) if output else 1
    n_ops = len(inputs.split(","))
    return loop * (n_ops - 1) + (loop - out_size)


def pair_flops(dim: int, one_jets: bool, with_gradient: bool, pairs: int = 7) -> FlopCount:
    """Flops per pair of ``field._pair_terms`` for the given case (see module notes)."""
    rng = np.random.default_rng(0)
    x = rng.standard_normal((pairs, dim)).view(_Counted)
    p = rng.standard_normal((pairs, dim)).view(_Counted)
    mu = rng.standard_normal((pairs, dim, dim)).view(_Counted) if one_jets else None
    s, ac = kernel_coefficients(np.ones(pairs), dim, 1.0)
    _Counted.counter = _Counter()
    jet_field._pair_terms(x, p, mu, s.view(_Counted), ac.view(_Counted), with_gradient)
    counter = _Counted.counter
    if counter.flops % pairs or counter.exp % pairs:
        raise RuntimeError(
            "operation count is not a multiple of the pair count: some operation is not per pair"
        )
    outside = dim + dim + (dim * dim if with_gradient else 0)
    return FlopCount(counter.flops // pairs, counter.exp // pairs, outside)


# -- the compiled kernels of jetsolve.field._pair_sums ---------------------------------------

#: fastsum pair-loop functions by (one_jets, with_gradient).
FAST_KERNELS = {
    (False, False): "_run_p_v",
    (False, True): "_run_p_vg",
    (True, False): "_run_mu_v",
    (True, True): "_run_mu_vg",
}


class _CountedFloat(float):
    """A float whose +, -, *, / and negation are tallied in ``_CountedFloat.flops``."""

    flops = 0

    def _op(value):
        _CountedFloat.flops += 1
        return _CountedFloat(value)

    def __add__(self, o):
        return _CountedFloat._op(float(self) + float(o))

    __radd__ = __add__

    def __sub__(self, o):
        return _CountedFloat._op(float(self) - float(o))

    def __rsub__(self, o):
        return _CountedFloat._op(float(o) - float(self))

    def __mul__(self, o):
        return _CountedFloat._op(float(self) * float(o))

    __rmul__ = __mul__

    def __truediv__(self, o):
        return _CountedFloat._op(float(self) / float(o))

    def __rtruediv__(self, o):
        return _CountedFloat._op(float(o) / float(self))

    def __neg__(self):
        return _CountedFloat._op(-float(self))


def fast_pair_flops(one_jets: bool, with_gradient: bool) -> FlopCount | None:
    """Flops per visited pair of the numba pair loop, counted by running its Python source.

    The loop body of ``fastsum._run_*`` (``.py_func``) runs once for a single
    particle on counting floats, with the hand-written exp replaced by a counted
    call (``exp`` = 1 there, though it costs ~30 flops of polynomial).  Returns
    None when the kernels do not look like this (another name or signature).
    """
    from jetsolve.field import _pair_sums as fastsum

    func = getattr(fastsum, FAST_KERNELS[(one_jets, with_gradient)], None)
    py_func = getattr(func, "py_func", None)
    if py_func is None:
        return None
    rows = 18 if one_jets else 9
    rng = np.random.default_rng(0)
    table = np.empty((rows, 1), dtype=object)
    for r in range(rows):
        table[r, 0] = _CountedFloat(rng.standard_normal())
    table[6, 0] = _CountedFloat(1.0)  # s
    table[8, 0] = _CountedFloat(100.0)  # radius^2: inside the cutoff
    out = np.empty((1, 12), dtype=object)
    out[:] = [_CountedFloat(0.0) for _ in range(12)]
    exps = []
    namespace = py_func.__globals__
    saved = namespace.get("_exp_neg")

    def counted_exp(y):
        exps.append(1)
        return _CountedFloat(np.exp(-float(y)))

    namespace["_exp_neg"] = counted_exp
    _CountedFloat.flops = 0
    try:
        py_func(_CountedFloat(0.3), _CountedFloat(-0.2), _CountedFloat(0.1), table, 0, 1, out, 0)
    except Exception:  # noqa: BLE001 - a changed kernel signature: report no count
        return None
    finally:
        namespace["_exp_neg"] = saved
    # The per-point writes to out (once per point, not per pair) were counted too: remove them.
    width = 12 if with_gradient else 3
    return FlopCount(_CountedFloat.flops - width, len(exps), 0)
