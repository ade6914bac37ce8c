"""A two-level additive Schwarz preconditioner for the lattice normal equations.

Notes
-----
For Gaussian kernels of sigma ~ the lattice spacing the normal matrix ``N + shift I`` of a
fit has a condition number near 1 / ridge (1e8): its high lattice frequencies are nearly
null, and near the box faces (where the samples end) the lattice is anything but Toeplitz.
Both are local, so exact solves on small overlapping sub-boxes of the lattice capture them;
what local solves miss are the smooth modes, which a coarse lattice (linear interpolation
of the unknowns from every ``coarse``-th lattice point per axis) captures.  The
preconditioner is ``sum_j R_j^T N_jj^-1 R_j + P N_0^-1 P^T``: symmetric positive definite,
so CG keeps its guarantees.

Every block is exact (``LatticeNormal.block``).  Sub-boxes whose per-axis tables agree
(away from the faces, where the lattice is translation invariant to rounding or to the
sampling's aliasing) share one inverse, so the blocks cost what a few faces cost.  When a
sub-grid of samples is held out (the sigma choice) the blocks are those of all samples
scaled by the fraction kept: the held-out sub-grid and the lattice beat against each other,
so exact blocks would all differ, and these are SPD all the same.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import scipy.linalg as sla
from scipy.linalg import lapack

from jetsolve.fit.lattice_normal import LatticeNormal

__all__ = ["SchwarzLayout", "LatticeSchwarz", "face_cores", "schwarz_layout", "interpolation"]

#: Sub-boxes whose per-axis tables differ by less than this (relative to the largest entry
#: of each power pair of the table) share an inverse: a block of another range is the exact
#: normal matrix of that range, still SPD, so sharing only makes the preconditioner coarser.
SHARE_TOL = 1e-5
#: Most unknowns of one block (its Cholesky costs the cube: 3D 1-jets get small sub-boxes).
MAX_BLOCK_UNKNOWNS = 800
#: ... and of a 3D 1-jet fit with a sub-grid held out (the sigma sweep), whose cores are 3
#: points: its blocks are scaled blocks of all samples (module notes), a rougher match than a
#: final fit's exact ones, and on a 64^3 plume's sweep cores of 2 left the fit at sigma / h
#: 1.25 unconverged after 500 iterations where cores of 3 converged in 139.
MAX_HELD_OUT_BLOCK_UNKNOWNS = 1400
#: Classes of sub-boxes with this many members or more keep the inverse factor G (their solves
#: are then two matrix products); a class of one (3D corners) keeps the Cholesky factor L: two
#: triangular solves of one vector cost what the products do, and the inverse would cost
#: another factorisation's time.  With more members the products are faster (measured).
INVERT_MEMBERS = 2
#: Most unknowns of a corner sub-box with widened face cores (``face_cores``): a Cholesky of
#: this size costs about as much as 30 of the interior's, and there are 2^d of them.
MAX_FACE_UNKNOWNS = 2000
#: Most bytes the block factors may take (the coarse matrix: as much again at most).
BUDGET_BYTES = 1_000_000_000


class SchwarzLayout:
    """Sub-box cores per axis, the overlap added to each side, the coarse factor and, per
    axis, the (low, high) cores of the face sub-boxes (``core`` when not widened)."""

    def __init__(self, core: int, overlap: int, coarse: int, faces=None):
        self.core, self.overlap, self.coarse = int(core), int(overlap), int(coarse)
        self.faces = None if faces is None else tuple((int(a), int(b)) for a, b in faces)

    def face(self, k: int) -> tuple[int, int]:
        return (self.core, self.core) if self.faces is None else self.faces[k]

    def __repr__(self) -> str:
        return (
            f"SchwarzLayout(core={self.core}, overlap={self.overlap}, coarse={self.coarse}, "
            f"faces={self.faces})"
        )


def schwarz_layout(normal: LatticeNormal, spacing: float) -> SchwarzLayout:
    """Cores of 2 (3D; 3 for held-out 1-jets) or 3 (2D) lattice points, an overlap that grows
    with sigma / spacing (the reach of the near-null modes), a coarse lattice of every 2nd
    (2D) or 4th (3D) point; smaller when the blocks would exceed ``BUDGET_BYTES``.  Then the
    face cores are widened (``face_cores``).

    In 3D the coarse lattice barely moves the iteration counts (every 3rd, 4th or 6th point:
    the same counts within 2 % on the nine fits of a 64^3 plume's ratio fit, 0- and 1-jets),
    while its dense factor at every 3rd point costs a third of a 1-jet apply: hence 4."""
    ratio = normal.sigma / spacing
    overlap = 1 if ratio <= 1.25 else 2
    held_out_1jets = normal.d == 3 and normal.order == 1 and len(normal.signs) > 1
    core = 3 if normal.d == 2 or held_out_1jets else 2
    coarse = 2 if normal.d == 2 else 4
    limit = MAX_HELD_OUT_BLOCK_UNKNOWNS if held_out_1jets else MAX_BLOCK_UNKNOWNS

    def too_big(core, overlap):
        unknowns = (core + 2 * overlap) ** normal.d * normal.width
        layout = SchwarzLayout(core, overlap, coarse)
        return unknowns > limit or _block_bytes(normal, layout) > BUDGET_BYTES

    while overlap > 1 and too_big(core, overlap):
        overlap -= 1
    while core > 1 and too_big(core, overlap):
        core -= 1
    while coarse < 8 and _coarse_bytes(normal, coarse) > BUDGET_BYTES / 4:
        coarse += 1
    plain = SchwarzLayout(core, overlap, coarse)
    wide = SchwarzLayout(core, overlap, coarse, face_cores(normal, core, overlap))
    return wide if _block_bytes(normal, wide) <= BUDGET_BYTES else plain


def face_cores(normal: LatticeNormal, core: int, overlap: int) -> list[tuple[int, int]]:
    """Per axis, the (low, high) face cores that leave the fewest distinct sub-boxes.

    Near a face (where the samples end) the per-axis tables differ from the interior's for
    as far as the kernel reaches, so sub-boxes of ``core`` points there are all distinct, and
    in 3D their products (corners, edges) are hundreds of inverses used once each: memory
    bound to apply and costly to factor.  One wider core per face covering that reach leaves
    three classes per axis (low face, interior, high face).  A corner sub-box stays within
    ``MAX_FACE_UNKNOWNS``.
    """
    d, D = normal.d, normal.width
    leading = len(normal.signs) > 1
    limit = max(1, int((MAX_FACE_UNKNOWNS / D) ** (1.0 / d)))  # points per axis of a corner
    out = []
    for table, m in zip(normal.tables, normal.counts):
        table = table[:1] if leading else table
        best = (len(_axis_classes(table, _axis_ranges(m, core, overlap))[0]), core, core)
        for face in range(core + 1, limit - overlap + 1):
            high = face + (m - 2 * face) % core
            if 2 * face + core > m or high + overlap > limit:
                break
            ranges = _axis_ranges(m, core, overlap, face, high)
            count = len(_axis_classes(table, ranges)[0])
            if count < best[0]:
                best = (count, face, high)
            if count <= 3:
                break
        out.append(best[1:])
    return out


def _block_bytes(normal: LatticeNormal, layout: SchwarzLayout) -> int:
    """Bytes of the distinct block inverses of this layout (the classes are cheap to find):
    the classes are products of per-axis classes, so the sum of their squared sizes is the
    product of per-axis sums."""
    total = (normal.width**2) * 4
    for k, (t, m) in enumerate(zip(normal.tables, normal.counts)):
        ranges = _axis_ranges(m, layout.core, layout.overlap, *layout.face(k))
        representatives, _members = _axis_classes(t[:1], ranges)
        total *= sum(r.size**2 for r in representatives)
    return total


def _coarse_bytes(normal: LatticeNormal, coarse: int) -> int:
    size = math.prod(max(2, -(-m // coarse)) for m in normal.counts) * normal.width
    return size * size * 8


def interpolation(m: int, m0: int) -> np.ndarray:
    """(m, m0) linear interpolation from m0 cell-centred points to m, clamped at the ends."""
    fine = (np.arange(m) + 0.5) / m
    coarse = (np.arange(m0) + 0.5) / m0
    P = np.zeros((m, m0))
    if m0 == 1:
        P[:, 0] = 1.0
        return P
    j = np.clip(np.searchsorted(coarse, fine) - 1, 0, m0 - 2)
    t = np.clip((fine - coarse[j]) / (coarse[j + 1] - coarse[j]), 0.0, 1.0)
    P[np.arange(m), j] = 1.0 - t
    P[np.arange(m), j + 1] += t
    return P


def _axis_ranges(m: int, core: int, overlap: int, low=None, high=None) -> list[np.ndarray]:
    """Sub-box index ranges along one axis: cores of ``core`` points (the last one what is
    left), or ``low`` points at the start, ``high`` at the end and ``core`` between; each
    widened by ``overlap`` on both sides (clipped to the axis)."""
    if low is None and high is None:
        starts = list(range(0, m, core))  # the last core takes what is left
    else:
        starts = [0]
        if low + high < m:
            starts += list(range(low, m - high, core)) + [m - high]
    cores = list(zip(starts, starts[1:] + [m]))
    out = []
    for a, b in cores:
        lo, hi = max(0, a - overlap), min(m, b + overlap)
        out.append(np.arange(lo, hi))
    return out


def _axis_classes(table: np.ndarray, ranges) -> tuple[list, list]:
    """Group ``ranges`` whose sub-tables agree to SHARE_TOL: (representatives, members)."""
    scale = np.abs(table).max(axis=(-2, -1))
    scale[scale == 0] = 1.0
    reps, members, subs = [], [], []
    for r in ranges:
        sub = table[..., r, :][..., r]
        for k, (rep, other) in enumerate(zip(reps, subs)):
            if rep.size == r.size and np.all(
                np.abs(other - sub).max(axis=(-2, -1)) <= SHARE_TOL * scale
            ):
                members[k].append(r)
                break
        else:
            reps.append(r)
            subs.append(sub)
            members.append([r])
    return reps, members


class LatticeSchwarz:
    """``M^-1 r`` for ``N + shift I`` (module notes).

    Parameters
    ----------
    normal : LatticeNormal
    shift : float
        The ridge of the fit (added to the diagonal of every block).
    layout : SchwarzLayout
    parts : int
        The block solves split into this many groups of about equal cost, for :meth:`apply`
        to run them on a thread pool (each group a few large matrix products, which release
        the GIL).
    """

    def __init__(self, normal: LatticeNormal, shift: float, layout: SchwarzLayout, parts: int = 1):
        self.normal, self.shift, self.layout = normal, float(shift), layout
        d, D = normal.d, normal.width
        leading = len(normal.signs) > 1
        scale = normal.kept_fraction if leading else 1.0
        per_axis = [
            _axis_classes(
                t[:1] if leading else t,
                _axis_ranges(m, layout.core, layout.overlap, *layout.face(k)),
            )
            for k, (t, m) in enumerate(zip(normal.tables, normal.counts))
        ]
        # (unknown indices (blocks, E*D), F (E*D, E*D), whether F is the Cholesky factor L or
        # G = L^-1): the inverse is G^T G either way
        self.blocks = []
        unknowns = np.arange(normal.n * D).reshape(*normal.counts, D)
        for combo in itertools.product(*[range(len(reps)) for reps, _ in per_axis]):
            reps = [per_axis[k][0][c] for k, c in enumerate(combo)]
            matrix = scale * normal.block(reps, leading=leading)
            matrix[np.diag_indices_from(matrix)] += self.shift
            groups = [per_axis[k][1][c] for k, c in enumerate(combo)]
            members = math.prod(len(g) for g in groups)
            factor = _cholesky(matrix)
            inverted = members >= INVERT_MEMBERS
            factor = _inverse(factor) if inverted else factor.astype(np.float32)
            index = []
            for ranges in itertools.product(*groups):
                index.append(unknowns[np.ix_(*ranges)].reshape(-1))
            self.blocks.append((np.array(index), factor, not inverted))
        self.distinct = len(self.blocks)
        self.count = sum(ix.shape[0] for ix, _, _ in self.blocks)
        self._groups = _balanced_groups(self.blocks, parts)
        self._scatters = [np.concatenate([ix.ravel() for ix, _, _ in g]) for g in self._groups]
        self.coarse_maps = [
            interpolation(m, max(2, -(-m // layout.coarse))) if m > 2 else np.eye(m)
            for m in normal.counts
        ]
        coarse = normal.contracted(self.coarse_maps)
        gram = self.coarse_maps[0].T @ self.coarse_maps[0]
        for P in self.coarse_maps[1:]:
            gram = np.kron(gram, P.T @ P)
        coarse += self.shift * np.kron(gram, np.eye(D))
        self.coarse_factor = sla.cho_factor(coarse + _jitter(coarse))
        self._d = d

    def apply(self, r, pool=None) -> np.ndarray:
        """``M^-1 r``; with ``pool`` (an executor), the block groups and the coarse solve run
        on it, the first group in the calling thread."""
        r = np.asarray(r, float)
        r32 = r.astype(np.float32)
        if pool is None:
            parts = [self._local(k, r32) for k in range(len(self._groups))]
            return sum(parts) + self._coarse(r)
        futures = [pool.submit(self._local, k, r32) for k in range(1, len(self._groups))]
        coarse = pool.submit(self._coarse, r)
        out = self._local(0, r32)
        for f in futures:
            out += f.result()
        return out + coarse.result()

    def _local(self, k: int, r32) -> np.ndarray:
        """The sum of the block solves of group k, scattered to the whole vector."""
        local = np.concatenate(
            [_block_solve(r32[index], F, lower).ravel() for index, F, lower in self._groups[k]]
        )
        return np.bincount(self._scatters[k], weights=local, minlength=r32.size)

    def _coarse(self, r) -> np.ndarray:
        n = self.normal
        R = r.reshape(*n.counts, n.width)
        for k, P in enumerate(self.coarse_maps):  # P^T r, axis by axis
            R = np.moveaxis(np.tensordot(P.T, R, axes=([1], [k])), 0, k)
        small = sla.cho_solve(self.coarse_factor, R.reshape(-1)).reshape(R.shape)
        for k, P in enumerate(self.coarse_maps):
            small = np.moveaxis(np.tensordot(P, small, axes=([1], [k])), 0, k)
        return small.reshape(-1)

    @property
    def nbytes(self) -> int:
        return sum(F.nbytes + ix.nbytes for ix, F, _ in self.blocks) + self.coarse_factor[0].nbytes


def _balanced_groups(blocks, parts: int) -> list:
    """``blocks`` in ``parts`` groups of about equal cost (largest first, each to the lightest
    group).  A class's solves read its factor once and multiply it by every member's rows;
    the weight of a row against the read (an eighth) is a rough guess: the groups need only
    be about equal."""
    groups = [[] for _ in range(max(1, min(int(parts), len(blocks))))]
    load = [0.0] * len(groups)
    for block in sorted(blocks, key=lambda b: -_solve_cost(b)):
        k = load.index(min(load))
        groups[k].append(block)
        load[k] += _solve_cost(block)
    return groups


def _solve_cost(block) -> float:
    index, factor, _lower = block
    return float(factor.size) * (1.0 + index.shape[0] / 8.0)


def _jitter(matrix: np.ndarray) -> np.ndarray:
    """A diagonal of rounding size: the Cholesky of a matrix at condition 1e8 must not fail."""
    return 1e-13 * float(np.abs(np.diag(matrix)).max()) * np.eye(matrix.shape[0])


def _cholesky(matrix: np.ndarray) -> np.ndarray:
    """The lower Cholesky factor (LAPACK potrf: several times faster than numpy's)."""
    lower, info = lapack.dpotrf(matrix + _jitter(matrix), lower=1, clean=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"a Schwarz block is not positive definite (potrf {info})")
    return lower


def _inverse(lower: np.ndarray) -> np.ndarray:
    """G = L^-1 in float32: G^T G is the inverse, and stays SPD whatever the rounding (a Gram
    matrix), which a rounded inverse would not at condition 1e8; half the bytes of a float64
    inverse.  LAPACK trtri: several times faster than a triangular solve of the identity."""
    G, info = lapack.dtrtri(lower, lower=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"a Schwarz block's factor is singular (trtri {info})")
    return G.astype(np.float32)


def _block_solve(rows: np.ndarray, factor: np.ndarray, lower: bool) -> np.ndarray:
    """(N_jj^-1 r_j)^T for the rows r_j of every member of a class: two products with G, or
    two triangular solves with L (the same bytes read, no inverse to compute)."""
    if not lower:
        return (rows @ factor.T) @ factor
    y = sla.solve_triangular(factor, rows.T, lower=True, check_finite=False)
    return sla.solve_triangular(factor, y, lower=True, trans="T", check_finite=False).T
