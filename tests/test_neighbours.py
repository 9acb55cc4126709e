"""The cell-list search finds exactly the pairs of a brute-force O(N²) search."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from sphillway.neighbours import neighbour_pairs


def brute_force_pairs(x, z, radius):
    d2 = (x[:, None] - x[None, :]) ** 2 + (z[:, None] - z[None, :]) ** 2
    i, j = np.nonzero(np.triu(d2 < radius * radius, k=1))
    return np.column_stack([i, j])


@settings(max_examples=60, deadline=None)
@given(n=st.integers(0, 300), seed=st.integers(0, 2**31 - 1),
       radius=st.floats(0.01, 0.5), spread=st.floats(0.05, 3.0))
def test_pairs_equal_brute_force(n, seed, radius, spread):
    rng = np.random.default_rng(seed)
    x = rng.uniform(-spread, spread, n)
    z = rng.uniform(0.0, 0.5 * spread, n)
    got = neighbour_pairs(x, z, radius)
    want = brute_force_pairs(x, z, radius)
    assert got.shape == want.shape
    assert np.array_equal(got, want)  # both lexicographically sorted, each pair once


def test_lattice_neighbour_count():
    # on a square lattice with spacing 1 and radius 2.6, an interior point has 20 neighbours
    # (all lattice points with 0 < i² + j² < 6.76)
    g = np.arange(20.0)
    x, z = [a.ravel() for a in np.meshgrid(g, g)]
    pairs = neighbour_pairs(x, z, 2.6)
    centre = int(np.flatnonzero((x == 10) & (z == 10))[0])
    assert int(((pairs[:, 0] == centre) | (pairs[:, 1] == centre)).sum()) == 20


def test_occupied_neighbourhood_matches_brute_force():
    """A cell is marked exactly when some point lies within CELL_REACH cells of it."""
    from sphillway.neighbours import CELL_REACH, build_cell_list, occupied_neighbourhood

    rng = np.random.default_rng(3)
    x = rng.uniform(0.0, 1.0, 15)
    z = rng.uniform(0.0, 0.6, 15)
    cl = build_cell_list(x, z, 0.05, (0.0, 1.0, 0.0, 0.6))
    near = occupied_neighbourhood(cl)
    occupied = {(int(c // cl.ncx), int(c % cl.ncx)) for c in cl.cell_of}
    for c in range(cl.ncx * cl.ncz):
        iz, ix = divmod(c, cl.ncx)
        expected = any(abs(iz - oz) <= CELL_REACH and abs(ix - ox) <= CELL_REACH
                       for oz, ox in occupied)
        assert bool(near[c]) == expected
    assert 0 < near.sum() < near.size
