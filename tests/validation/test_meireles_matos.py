"""Validation: the stepped spillway of Meireles & Matos (2009) (issue 7).

References: the critical depth ``h_c = (q²/g)^(1/3)`` and Meireles & Matos's inception
point ``L_i/K_s = 5.25 F*^0.95``, ``d_i/K_s = 0.28 F*^0.68`` (``data/meireles_matos_2009.csv``;
SPEC §4), evaluated at the simulated crest discharge (the inflow reach holds a level, so the
discharge follows from the flow; it lands within a few per cent of the measured one, checked
below).  Each run: 6 s, averaged over the last 2 s (``sphillway.validation.meireles_matos``).

Budget (tests/validation must stay under 20 minutes on 2 cores, the weir tests included):
dx = 0.01 m at the two ends of the range, h_c/h_s = 1.27 and 1.74 (the four discharges are
in ``benchmarks/validation/meireles_matos.py`` and docs/validation.md), and dx = 0.005 m at
h_c/h_s = 1.74 (830 s on one thread of the tenth session's Intel Xeon machine, 600 s on two;
the whole module 13 minutes, the weir module 6.6, both beside a low-priority sweep).

The scheme is the validation scheme (``VALIDATION_SCHEME``: δ-SPH Fourtakas, no XSPH, the
log-law wall function on the repulsive walls; the weir's since the fifteenth session, the
spillway's since the thirty-eighth).  Critical depth at 1.27, dx = 0.01 m, over 2 s windows:
-3.5 ... -4.2 % over four one-thread realisations (mean -3.84 %), -2.8, -3.2 and -3.7 % on
two threads; free-slip walls read -4.2 ... -5.4 % over builds, thread counts and machines,
and the 5 % band could not be asserted (docs/validation.md, "The wall function on the
spillway's crest").  The crest's friction deepens the supercritical crest flow towards
critical.  Critical flow (Froude number 1) still lies at 0.39-0.40 of the crest at 1.27,
upstream of the ½ ... ⅔ band, so the band's nearest section is its upstream end, where
the surface falls by about 1 % of h_c per 2.5 cm (a strict expected failure pins it).  Near
critical flow the specific energy hardly depends on the depth (5 % below h_c costs 0.27 %
of it), so this depth is ill-conditioned: a fraction of a per cent in head or in the
pressure's departure from hydrostatic moves it by points (docs/validation.md,
"Nineteenth session").  Where the flow turns critical is set by the round nose, whose
radius the sources do not give (0.05 m assumed, ``ROUND_CORNER_RADIUS``): Froude 1 lies
about 0.15 m downstream of the nose's end, and with r = 0.1 m the band reads -1.6 % (1.27)
and +0.7 % (1.74), with r = 0.02 m -5.1 and -4.4 % (free-slip; docs/validation.md, "The
radius of the crest corner"); the tests keep the assumed radius.

L_i -67 % (1.27) and -73 % (1.74) on two threads (free-slip -70 and -74 %): at dx = 0.01 m
the clear-water depth on the chute is 3-4 particles, the velocity profiles are smoothed over
the whole depth and the boundary layer reaches the surface at the second step edge.  That
band is a strict expected failure beside looser guards that pass.  At h_c/h_s = 1.74 the
chute's excess head loss over the measured one falls as 41-49 dx over dx = 0.01 ... 0.003 m,
and L_i read on d_eq is -0.6 % at dx = 0.003 m (free-slip; docs/validation.md, "Spillway at
dx = 0.003 m") and +5.7 % with the wall function (forty-first session, "The wall function
adopted for the spillway"): the short inception point of these spacings is their
resolution, not a missing model.
"""

import math

import pytest

from sphillway.validation import meireles_matos as mm

pytestmark = pytest.mark.slow

ROWS = {r["hc_over_hs"]: r for r in mm.measured()}
#: the subset run here (both ends of the range)
HC_HS = (1.27, 1.74)
THREADS = 2  # results are bit-identical for one thread count; the expected failures pin it


@pytest.fixture(scope="module")
def runs_01(tmp_path_factory):
    out = tmp_path_factory.mktemp("meireles_matos")
    return {k: mm.run_spillway(ROWS[k]["q_exp_m2s"], 0.01, out, threads=THREADS)
            for k in HC_HS}


@pytest.mark.parametrize("hc_hs", HC_HS)
def test_spillway_dx_01_runs_steady_at_the_measured_discharge(runs_01, hc_hs):
    """The run finishes and the crest discharge lies within 10 % of the measured one (the
    reach holds 1.05 times the critical-flow head of it, rounded to whole rows of dx); the
    regression guards: critical depth within 8 %, an inception point on the chute."""
    r = runs_01[hc_hs]
    assert not r["failed"], r["run"]["error"]
    assert abs(r["q"] / ROWS[hc_hs]["q_exp_m2s"] - 1) < 0.10
    assert abs(r["depth_error"]) < 0.08
    assert 0.05 < r["L_i"] < 1.118  # somewhere on the ten steps


def test_inception_point_of_sub_windows(runs_01):
    """The sub-window inception points: one sub-window is the whole window (the same L_i
    and d_i errors exactly); three give three finite readings (their spread is what one
    window determines, docs/validation.md)."""
    r = runs_01[1.74]
    one = mm.analyse_spillway(r["path"], r["t_from"], r["t_to"], sub_windows=1)
    assert one["L_i_error_windows"] == [r["L_i_error"]]
    assert one["d_i_error_windows"] == [r["d_i_error"]]
    assert len(r["L_i_error_windows"]) == 3
    assert all(math.isfinite(v) for v in r["L_i_error_windows"])


def test_clear_water_depth_against_the_relation_recomputed(runs_01):
    """``d_eq_error_max``: the equivalent clear-water depth against Meireles & Matos's
    ``d/d_i = 0.971 + 0.891 exp(-3.41 L/L_i)`` (reference ``L_i``, ``d_i``), recomputed edge by
    edge from the step table over ``L ≤ L_i_ref`` (at dx = 0.01 m five to eight edges)."""
    r = runs_01[1.74]
    worst, n = 0.0, 0
    for L, d_eq in zip(r["steps"]["L"], r["steps"]["d_eq"]):
        if L <= r["L_i_ref"]:
            ref = r["d_i_ref"] * (0.971 + 0.891 * math.exp(-3.41 * L / r["L_i_ref"]))
            worst, n = max(worst, abs(d_eq / ref - 1.0)), n + 1
    assert n >= 5
    assert r["d_eq_error_max"] == pytest.approx(worst, rel=1e-9)


@pytest.mark.parametrize("hc_hs", HC_HS)
def test_spillway_dx_01_critical_depth_within_5_percent(runs_01, hc_hs):
    """dx = 0.01 m: the depth at the critical section (between ½ and ⅔ of the crest, Froude
    number closest to 1) within 5 % of (q²/g)^(1/3) (issue 7).  Measured with the validation
    scheme: 1.27 -2.8 ... -3.7 % on two threads (-3.5 ... -4.2 % on one), 1.74 -1.9 ... -2.0 %;
    free-slip walls read -4.2 ... -5.4 % at 1.27, too close to the band to assert it."""
    r = runs_01[hc_hs]
    assert abs(r["depth_error"]) < 0.05, f"{100 * r['depth_error']:+.1f} %"


@pytest.mark.xfail(strict=True, raises=AssertionError,
                   reason="h_c/h_s = 1.27 at dx = 0.01 m: the flow turns critical at "
                   "0.39-0.40 of the crest with the wall function (0.35-0.40 free-slip), "
                   "upstream of the 1/2 ... 2/3 band, so the band reads a supercritical "
                   "depth 3-5 % below h_c; with the assumed corner radius 0.05 m, Froude 1 "
                   "lies about 0.15 m past the nose (0.1 m: in the band; thirty-fifth session)")
def test_spillway_dx_01_hc_hs_127_critical_flow_within_the_band(runs_01):
    """dx = 0.01 m, h_c/h_s = 1.27: critical flow (Froude number V/sqrt(g d) = 1) lies
    within SPEC's critical section, between ½ and ⅔ of the crest: at least one of its five
    sections reads a Froude number of 1 or less (issue 7: the reason the 5 % depth band is
    missed)."""
    fr = runs_01[1.27]["froude_sections"]
    assert min(fr) <= 1.0, f"Froude numbers {[round(f, 3) for f in fr]} in the band"


@pytest.mark.xfail(strict=True, reason="L_i -67 % (1.27) and -73 % (1.74) at dx = 0.01 m: "
                   "3-4 particles across the flow, the boundary layer meets the surface at the "
                   "second step edge")
@pytest.mark.parametrize("hc_hs", HC_HS)
def test_spillway_dx_01_inception_length_within_12_percent(runs_01, hc_hs):
    """dx = 0.01 m: L_i within 12 % of Meireles & Matos's 5.25 F*^0.95 K_s (issue 7)."""
    r = runs_01[hc_hs]
    assert math.isfinite(r["L_i_error"]), "no inception point found on the chute"
    assert abs(r["L_i_error"]) < 0.12, f"L_i = {r['L_i']:.3f} m vs {r['L_i_ref']:.3f} m"


@pytest.fixture(scope="module")
def run_005(tmp_path_factory):
    out = tmp_path_factory.mktemp("meireles_matos_005")
    return mm.run_spillway(ROWS[1.74]["q_exp_m2s"], 0.005, out, threads=THREADS)


def test_spillway_dx_005_hc_hs_174_critical_depth_within_4_percent(run_005):
    """dx = 0.005 m, h_c/h_s = 1.74: the run finishes and the critical depth lies within 4 %
    of (q²/g)^(1/3) (issue 7)."""
    r = run_005
    assert not r["failed"], r["run"]["error"]
    assert abs(r["depth_error"]) < 0.04, f"{100 * r['depth_error']:+.1f} %"


@pytest.mark.xfail(strict=True, reason="dx = 0.005 m, h_c/h_s = 1.74: L_i -20 ... -25 % and d_i "
                   "+22 % with the wall function (two runs; free-slip -10.5 ... "
                   "-25 % and +19 ... +23 %): the chute loses 1.65 times the measured head "
                   "(free-slip), so the flow is deeper and the boundary layer reaches the "
                   "surface early; a resolution error (the excess loss "
                   "falls as 41-49 dx and is gone from the energy flux at dx = 0.003 m, "
                   "thirty-second session)")
def test_spillway_dx_005_hc_hs_174_inception_point(run_005):
    """dx = 0.005 m, h_c/h_s = 1.74: L_i within 8 % and d_i within 10 % of Meireles & Matos's
    relations (issue 7; the study at dx = 0.005 m: L_i +5.7 %, d_i -6.2 %)."""
    r = run_005
    assert abs(r["L_i_error"]) < 0.08, f"L_i = {r['L_i']:.3f} m vs {r['L_i_ref']:.3f} m"
    assert abs(r["d_i_error"]) < 0.10, f"d_i error {100 * r['d_i_error']:+.1f} %"
