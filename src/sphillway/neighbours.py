"""Neighbour search: a cell list with square cells of side ``2h / CELL_REACH`` (h by default).

Every step the particles are binned by a counting sort (O(N)): ``order`` lists particle indices
cell by cell and ``cell_start[c]:cell_start[c+1]`` is the slice of ``order`` holding cell ``c``,
with cells numbered row by row (``c = iz * ncx + ix``).  The interaction loops *gather*: each
particle visits the block of ``2 CELL_REACH + 1`` cells square around its own (5 x 5 cells of
side h by default), i.e. one contiguous run of ``order`` per cell row.  The gather loop
(:func:`sphillway.scheme.make_interaction`) writes only each particle's own results; the
default pair loop (:func:`sphillway.scheme.make_pair_interaction`) visits half of that block
and keeps one accumulator per thread; neither needs atomics.

Every ``resort_interval`` steps the solver permutes the particle arrays into cell order, so that
the gathered neighbours sit next to each other in memory.
"""

from __future__ import annotations

import math

import numpy as np
from numba import get_num_threads, njit, prange

__all__ = ["CellList", "build_cell_list", "neighbour_pairs", "CELL_REACH", "cell_size",
           "occupied_neighbourhood"]

#: Cells visited on each side of a particle's own cell.  The cells have side
#: ``support / CELL_REACH``: with 2 (cells of side h, a 5 x 5 block) a particle checks about
#: 42 candidates for its ~21 neighbours at h = 1.3 dx, against 61 with cells of side 2h
#: (3 x 3).
CELL_REACH = 2


def cell_size(h: float) -> float:
    """Side of the cells (m) for smoothing length ``h``: the support ``2h`` / :data:`CELL_REACH`."""
    return 2.0 * h / CELL_REACH


class CellList:
    """Result of :func:`build_cell_list` (all arrays, no behaviour)."""

    __slots__ = ("order", "cell_start", "cell_of", "ncx", "ncz", "x0", "z0", "size")

    def __init__(self, order, cell_start, cell_of, ncx, ncz, x0, z0, size):
        self.order = order
        self.cell_start = cell_start
        self.cell_of = cell_of
        self.ncx = ncx
        self.ncz = ncz
        self.x0 = x0
        self.z0 = z0
        self.size = size


@njit(cache=True, parallel=True)
def _bounding_box(x, z, threads):
    """``(xmin, xmax, zmin, zmax)`` of the points in one pass, one chunk per thread."""
    n = x.shape[0]
    nchunks = max(1, min(threads, n // 4096))
    box = np.empty((nchunks, 4))
    for c in prange(nchunks):
        lo = (c * n) // nchunks
        x_lo = x_hi = x[lo]
        z_lo = z_hi = z[lo]
        for i in range(lo + 1, ((c + 1) * n) // nchunks):
            x_lo = min(x_lo, x[i])
            x_hi = max(x_hi, x[i])
            z_lo = min(z_lo, z[i])
            z_hi = max(z_hi, z[i])
        box[c, 0] = x_lo
        box[c, 1] = x_hi
        box[c, 2] = z_lo
        box[c, 3] = z_hi
    return box[:, 0].min(), box[:, 1].max(), box[:, 2].min(), box[:, 3].max()


@njit(cache=True, parallel=True, error_model="numpy")
def _counting_sort(cell_of, ncell, threads):
    """Stable counting sort of the particles by cell: ``order`` (particle indices, cell by
    cell, ascending index within a cell) and ``cell_start`` (``ncell + 1`` offsets).  The
    particles are cut into one chunk per thread (``threads``); each chunk counts and
    scatters its own particles, so the result is the same as a serial sort for any thread
    count."""
    n = cell_of.shape[0]
    nchunks = max(1, min(threads, n // 4096))
    counts = np.zeros((nchunks, ncell), dtype=np.int64)
    for c in prange(nchunks):
        for i in range((c * n) // nchunks, ((c + 1) * n) // nchunks):
            counts[c, cell_of[i]] += 1
    # exclusive prefix sum, cell-major and chunk-minor: chunk c's particles of a cell follow
    # those of chunks < c, which keeps the order stable
    cell_start = np.empty(ncell + 1, dtype=np.int64)
    total = 0
    for k in range(ncell):
        cell_start[k] = total
        for c in range(nchunks):
            t = counts[c, k]
            counts[c, k] = total
            total += t
    cell_start[ncell] = total
    order = np.empty(n, dtype=np.int64)
    for c in prange(nchunks):
        for i in range((c * n) // nchunks, ((c + 1) * n) // nchunks):
            k = cell_of[i]
            order[counts[c, k]] = i
            counts[c, k] += 1
    return order, cell_start


@njit(cache=True, parallel=True)
def _cell_index(x, z, x0, z0, inv_size, ncx, ncz):
    n = x.shape[0]
    cell_of = np.empty(n, dtype=np.int64)
    for i in prange(n):
        ix = min(max(int((x[i] - x0) * inv_size), 0), ncx - 1)
        iz = min(max(int((z[i] - z0) * inv_size), 0), ncz - 1)
        cell_of[i] = iz * ncx + ix
    return cell_of


def build_cell_list(x: np.ndarray, z: np.ndarray, cell_size: float, bounds=None) -> CellList:
    """Bin points into square cells of side ``cell_size`` (m).

    ``bounds = (xmin, xmax, zmin, zmax)`` fixes the grid (points outside are clamped into the
    border cells, which keeps the search exact since border cells are still visited); by default
    the grid covers the points' bounding box.
    """
    if x.shape[0] == 0:
        xmin = xmax = zmin = zmax = 0.0
    elif bounds is None:
        xmin, xmax, zmin, zmax = _bounding_box(x, z, get_num_threads())
    else:
        xmin, xmax, zmin, zmax = bounds
    ncx = max(int(math.floor((xmax - xmin) / cell_size)) + 1, 1)
    ncz = max(int(math.floor((zmax - zmin) / cell_size)) + 1, 1)
    if ncx * ncz > 50_000_000:
        raise RuntimeError(
            f"cell grid of {ncx} x {ncz} cells: particles spread over "
            f"[{xmin:.3g}, {xmax:.3g}] x [{zmin:.3g}, {zmax:.3g}] m; the run has diverged"
        )
    cell_of = _cell_index(x, z, xmin, zmin, 1.0 / cell_size, ncx, ncz)
    order, cell_start = _counting_sort(cell_of, ncx * ncz, get_num_threads())
    return CellList(order, cell_start, cell_of, ncx, ncz, xmin, zmin, cell_size)


@njit(inline="always")
def neighbour_cell_rows(c, ncx, ncz):
    """The block of cells around cell ``c`` (:data:`CELL_REACH` on each side): returns
    ``iz_lo, iz_hi, ix_lo, ix_hi`` so that rows ``iz_lo..iz_hi`` and columns ``ix_lo..ix_hi``
    are visited, one contiguous run of ``order`` per row."""
    iz = c // ncx
    ix = c - iz * ncx
    return (max(iz - CELL_REACH, 0), min(iz + CELL_REACH, ncz - 1),
            max(ix - CELL_REACH, 0), min(ix + CELL_REACH, ncx - 1))


@njit(cache=True, parallel=True)
def _count_pairs(x, z, order, cell_start, cell_of, ncx, ncz, radius2):
    n = x.shape[0]
    counts = np.zeros(n, dtype=np.int64)
    for i in prange(n):
        iz_lo, iz_hi, ix_lo, ix_hi = neighbour_cell_rows(cell_of[i], ncx, ncz)
        cnt = 0
        for iz in range(iz_lo, iz_hi + 1):
            for k in range(cell_start[iz * ncx + ix_lo], cell_start[iz * ncx + ix_hi + 1]):
                j = order[k]
                if j > i:
                    dx = x[i] - x[j]
                    dz = z[i] - z[j]
                    if dx * dx + dz * dz < radius2:
                        cnt += 1
        counts[i] = cnt
    return counts


@njit(cache=True, parallel=True)
def _fill_pairs(x, z, order, cell_start, cell_of, ncx, ncz, radius2, offsets, pairs):
    n = x.shape[0]
    for i in prange(n):
        iz_lo, iz_hi, ix_lo, ix_hi = neighbour_cell_rows(cell_of[i], ncx, ncz)
        pos = offsets[i]
        for iz in range(iz_lo, iz_hi + 1):
            for k in range(cell_start[iz * ncx + ix_lo], cell_start[iz * ncx + ix_hi + 1]):
                j = order[k]
                if j > i:
                    dx = x[i] - x[j]
                    dz = z[i] - z[j]
                    if dx * dx + dz * dz < radius2:
                        pairs[pos, 0] = i
                        pairs[pos, 1] = j
                        pos += 1


def neighbour_pairs(x: np.ndarray, z: np.ndarray, radius: float) -> np.ndarray:
    """All pairs ``(i, j)``, ``i < j``, closer than ``radius`` (m), each found once.

    Returns an ``(npairs, 2)`` int64 array sorted lexicographically.  This is the cell-list
    search the solver uses, exposed for inspection and testing.
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    z = np.ascontiguousarray(z, dtype=np.float64)
    cl = build_cell_list(x, z, radius / CELL_REACH)
    r2 = radius * radius
    counts = _count_pairs(x, z, cl.order, cl.cell_start, cl.cell_of, cl.ncx, cl.ncz, r2)
    offsets = np.zeros(x.shape[0], dtype=np.int64)
    if x.shape[0]:
        offsets[1:] = np.cumsum(counts)[:-1]
    pairs = np.empty((int(counts.sum()), 2), dtype=np.int64)
    _fill_pairs(x, z, cl.order, cl.cell_start, cl.cell_of, cl.ncx, cl.ncz, r2, offsets, pairs)
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]


def occupied_neighbourhood(cl: CellList) -> np.ndarray:
    """Per cell: whether any point lies in its stencil (the cells a particle there visits).

    For a static point set such as the repulsive wall particles this lets a loop skip, with one
    lookup, the particles of the fluid that are nowhere near a wall (most of them)."""
    count = np.diff(cl.cell_start).reshape(cl.ncz, cl.ncx) > 0
    near = np.zeros_like(count)
    for dz in range(-CELL_REACH, CELL_REACH + 1):
        for dx in range(-CELL_REACH, CELL_REACH + 1):
            src = count[max(dz, 0):cl.ncz + min(dz, 0), max(dx, 0):cl.ncx + min(dx, 0)]
            near[max(-dz, 0):cl.ncz + min(-dz, 0), max(-dx, 0):cl.ncx + min(-dx, 0)] |= src
    return near.ravel()
