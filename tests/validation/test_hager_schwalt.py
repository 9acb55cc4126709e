"""Validation: the broad-crested weir of Hager & Schwalt (1994) at dx = 0.01 m (issue 7).

Reference: Hager & Schwalt's measured unit discharge q_exp(H_o) (``data/hager_schwalt_1994.csv``,
interpolated log-log).  Each run holds the measured upstream level in an inflow reach
(``sphillway.validation.hager_schwalt``, level-controlled inflow), runs 6 s and averages the
last 2 s; the discharge through the critical section is compared with q_exp at the simulated
upstream head.  The 2013 study got -9.0 to -12.8 % at dx = 0.01 m.

The scheme is ``hager_schwalt.WEIR_SCHEME``: the validation scheme (δ-SPH Fourtakas, XSPH
off) with the log-law wall function on the repulsive walls (fifteenth session).

Budget: all six heads took 6.6 minutes on the 2 cores of the tenth session's Intel Xeon
machine (a low-priority sweep beside), 6.8-7.7 minutes in the fifteenth session.  Measured
on two threads (docs/validation.md, "The wall function"): with the wall function +2.1, +7.2,
+6.1, +6.4, +6.2, +6.3 % with machine code compiled in the test's process, +1.8, +7.9, +6.2,
+6.9, +6.5, +5.9 % with the same code loaded from Numba's cache (the two differ at round-off,
which the flow amplifies).  Free-slip, H_o = 0.0844 m gave +8.0 % (CI, a fresh compile) and
+5.9 % (cached): that head sat at the band's edge either way.

Sixteenth session: the repulsive row draws the crest's sharp corners sharp
(``physics.convex_corners = "sharp"``; docs/validation.md, "Sharp corners"), and the six
heads read -5.0, -1.0, -1.8, +0.3, +0.6, +0.4 % (one thread), 3-7 points inside the band.
"""

import math

import pytest

from sphillway.validation import hager_schwalt as hs

pytestmark = pytest.mark.slow

DX = 0.01
#: Hager & Schwalt's six measured heads H_o (m)
HEADS = tuple(float(H) for H in hs.measured()[0])
SCHEME = hs.WEIR_SCHEME


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = tmp_path_factory.mktemp("hager_schwalt")
    return {H: hs.run_weir(H, DX, out, SCHEME, threads=2) for H in HEADS}


@pytest.mark.parametrize("H_o", HEADS)
def test_weir_run_is_steady_and_conserves_mass(runs, H_o):
    """The run finishes (no guard stop), the upstream head varies by under 2 % (std) over
    the averaging window, and it lies within 15 % of the measured head held at the inlet."""
    r = runs[H_o]
    assert not r["failed"], r["run"]["error"]
    # the wall function's crest layer is simulated, so no ISO 4374 correction is offered
    assert r["wall_function"] == "log_law" and math.isnan(r["error_boundary_layer"])
    assert r["H_std"] < 0.02
    assert abs(r["H_o"] / H_o - 1) < 0.15


@pytest.mark.parametrize("H_o", HEADS)
def test_discharge_error_within_8_percent(runs, H_o):
    """Issue 7 acceptance at dx = 0.01 m: |q - q_exp(H_o,sim)| / q_exp(H_o,sim) < 8 %
    (Hager & Schwalt 1994; the 2013 study: -9.0 to -12.8 %)."""
    r = runs[H_o]
    assert math.isfinite(r["error"])
    assert abs(r["error"]) < 0.08, f"error {100 * r['error']:+.1f} % at H_o = {r['H_o']:.4f} m"
