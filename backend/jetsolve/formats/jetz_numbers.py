"""How a .jetz file stores its numbers: float32, float16 scaled by a power of two, float32
with rounded mantissas, and scattered positions quantised over their box (docs/jetz.md,
"Precision and quantisation").  Each encoder returns what it stores and what a reader gets
back, so the writer can report the error it added."""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "FLOAT_DTYPES",
    "MANTISSA_BITS",
    "MIN_MANTISSA_BITS",
    "POSITION_DTYPES",
    "encode_float",
    "pow2_scale",
    "quantise_positions",
    "round_mantissa",
]

#: float32 keeps 23 mantissa bits; ``write_jetz(mantissa_bits=k)`` rounds them to k (to nearest,
#: ties to even), which deflate then stores in fewer bytes.  Below this many the rounding is a
#: coarser quantisation than float16's, which is the precision to ask for then.
MANTISSA_BITS = 23
MIN_MANTISSA_BITS = 10
FLOAT_DTYPES = {"float32": "<f4", "float16": "<f2"}
POSITION_DTYPES = {16: "<u2", 32: "<u4"}


def pow2_scale(x: np.ndarray) -> float:
    """A power of two s with max|x| / s in (0.5, 1]: float16 keeps 11 bits relative to it."""
    peak = float(np.abs(x).max(initial=0.0))
    return 1.0 if peak == 0.0 else float(2.0 ** math.ceil(math.log2(peak)))


def round_mantissa(x: np.ndarray, bits: int) -> np.ndarray:
    """float32 values with their mantissas rounded to ``bits`` bits (to nearest, ties to even):
    a relative change of at most 2^-(bits + 1).  Values that would round past the largest
    float32 keep their mantissa."""
    x32 = np.ascontiguousarray(x, dtype=np.float32)
    drop = MANTISSA_BITS - int(bits)
    if drop <= 0:
        return x32
    u = x32.view(np.uint32)
    half = np.uint32((1 << (drop - 1)) - 1)
    mask = np.uint32((0xFFFFFFFF << drop) & 0xFFFFFFFF)
    rounded = ((u + half + ((u >> np.uint32(drop)) & np.uint32(1))) & mask).view(np.float32)
    return np.where(np.isfinite(rounded), rounded, x32)


def encode_float(x: np.ndarray, precision: str, mantissa_bits=None):
    """(stored array, scale, decoded values); refuses values outside float32."""
    scale = pow2_scale(x) if precision == "float16" else 1.0
    with np.errstate(over="ignore"):
        stored = (x / scale).astype(FLOAT_DTYPES[precision])
    if not np.all(np.isfinite(stored)):
        raise ValueError(f"values up to {float(np.abs(x).max()):.3g} do not fit in {precision}")
    if mantissa_bits is not None and precision == "float32":
        stored = round_mantissa(stored, mantissa_bits)
    return stored, scale, stored.astype(float) * scale


def quantise_positions(q: np.ndarray, bits: int):
    """(stored uint array, min (d,), step (d,), decoded): step = extent / (2^bits - 1)."""
    lo = q.min(axis=0) if q.size else np.zeros(q.shape[1])
    hi = q.max(axis=0) if q.size else lo
    step = (hi - lo) / float(2**bits - 1)
    safe = np.where(step > 0, step, 1.0)
    k = np.clip(np.rint((q - lo) / safe), 0, 2**bits - 1).astype(POSITION_DTYPES[bits])
    return k, lo, step, lo + k.astype(float) * step
