"""Small PNG pictures of streamlines, drawn with numpy and written with zlib (no imaging library).

Lines are projected onto the x-y plane (3D scenes seen from +z), drawn at twice the
output resolution and box-filtered down, which anti-aliases them.
"""

import struct
import zlib
from collections.abc import Sequence

import numpy as np

THUMBNAIL_SIZE = (192, 144)
"""Default (width, height) in pixels."""
BACKGROUND = (16, 20, 26)
SUPERSAMPLE = 2
# Colour map stops for speed / max speed in [0, 1]: deep blue, teal, yellow.
COLOUR_STOPS = np.array([[0.0, 50, 90, 200], [0.5, 40, 190, 170], [1.0, 250, 220, 80]])


def encode_png(image: np.ndarray) -> bytes:
    """PNG bytes of an RGB image.

    Parameters
    ----------
    image : ndarray, shape (h, w, 3), dtype uint8

    Raises
    ------
    ValueError
        When ``image`` is not an (h, w, 3) uint8 array with h, w >= 1.
    """
    image = np.asarray(image)
    if (
        image.dtype != np.uint8
        or image.ndim != 3
        or image.shape[2] != 3
        or min(image.shape[:2]) < 1
    ):
        raise ValueError(
            f"image must be an (h, w, 3) uint8 array, got {image.dtype} of shape {image.shape}"
        )
    height, width = image.shape[:2]
    rows = np.concatenate(
        [np.zeros((height, 1), np.uint8), image.reshape(height, 3 * width)], axis=1
    )

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (
            struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
        )

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", header)
        + chunk(b"IDAT", zlib.compress(rows.tobytes(), 9))
        + chunk(b"IEND", b"")
    )


def colour_map(values: np.ndarray) -> np.ndarray:
    """RGB (float, 0-255) of values in [0, 1]; shape (k,) -> (k, 3)."""
    v = np.clip(values, 0.0, 1.0)
    return np.stack(
        [np.interp(v, COLOUR_STOPS[:, 0], COLOUR_STOPS[:, c]) for c in (1, 2, 3)], axis=1
    )


def _pixel_samples(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points every half pixel along a polyline of shape (k, 2) in pixel coordinates.

    Returns samples (s, 2), the index (s,) of the vertex starting each sample's
    segment, and the fraction (s,) of the way along that segment.
    """
    seg = np.diff(points, axis=0)
    counts = np.maximum(1, np.ceil(2.0 * np.linalg.norm(seg, axis=1)).astype(int))
    index = np.repeat(np.arange(len(seg)), counts)
    starts = np.cumsum(counts) - counts
    fraction = (np.arange(counts.sum()) - np.repeat(starts, counts)) / np.repeat(counts, counts)
    return points[index] + fraction[:, None] * seg[index], index, fraction


def render_streamlines(
    lines: Sequence[tuple[np.ndarray, np.ndarray]],
    bounds_min: Sequence[float],
    bounds_max: Sequence[float],
    *,
    size: tuple[int, int] = THUMBNAIL_SIZE,
) -> bytes:
    """A PNG of streamlines in the x-y plane, coloured by speed.

    Parameters
    ----------
    lines : sequence of (points, speeds)
        ``points`` shape (k, d) with d in {2, 3} (only x and y are drawn),
        ``speeds`` shape (k,).
    bounds_min, bounds_max : sequence of float, length d
        The scene box; its x-y rectangle is fitted into the picture, aspect kept.
    size : (int, int)
        (width, height) of the picture in pixels, each in [8, 1024].

    Returns
    -------
    bytes
        The PNG file.
    """
    width, height = size
    if not (8 <= width <= 1024 and 8 <= height <= 1024):
        raise ValueError(f"size must be (width, height) within [8, 1024], got {size!r}")
    lo = np.asarray(bounds_min, dtype=float)[:2]
    hi = np.asarray(bounds_max, dtype=float)[:2]
    w, h = width * SUPERSAMPLE, height * SUPERSAMPLE
    scale = min(w / (hi[0] - lo[0]), h / (hi[1] - lo[1]))
    offset = np.array([w, h]) / 2 - scale * (lo + hi) / 2
    canvas = np.empty((h, w, 3))
    canvas[:] = BACKGROUND
    top = max((float(np.max(s, initial=0.0)) for _, s in lines), default=0.0)
    for points, speeds in lines:
        pts = np.asarray(points, dtype=float)[:, :2]
        if len(pts) < 2:
            continue
        px = pts * scale + offset
        px[:, 1] = h - px[:, 1]  # y up
        samples, index, fraction = _pixel_samples(px)
        speed = np.asarray(speeds, dtype=float)
        value = speed[index] + fraction * (speed[index + 1] - speed[index])
        ij = np.floor(samples).astype(int)
        keep = (ij[:, 0] >= 0) & (ij[:, 0] < w) & (ij[:, 1] >= 0) & (ij[:, 1] < h)
        colours = colour_map(value[keep] / top if top > 0 else np.zeros(keep.sum()))
        canvas[ij[keep, 1], ij[keep, 0]] = colours
    small = canvas.reshape(height, SUPERSAMPLE, width, SUPERSAMPLE, 3).mean(axis=(1, 3))
    return encode_png(np.clip(np.rint(small), 0, 255).astype(np.uint8))
