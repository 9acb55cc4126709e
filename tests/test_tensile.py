"""Tensile correction (Monaghan 2000, ``physics.tensile_correction``): the pair term by hand,
and in the force loop the difference it makes equals a brute-force O(N²) sum of
``-m_b (R_a + R_b) (W_ab/W(dx))^4 ∇_a W_ab`` over all fluid pairs."""

import numpy as np
import pytest

from sphillway import get_kernel
from sphillway.equations import tensile_correction, tensile_stress

from test_pair_loop import disturbed


def test_tensile_stress_and_pair_term_by_hand():
    assert tensile_stress(-4.0e-3) == pytest.approx(0.2 * 4.0e-3, rel=1e-15)  # tension: R > 0
    assert tensile_stress(3.0e-3) == pytest.approx(0.01 * 3.0e-3, rel=1e-15)
    assert tensile_stress(0.0) == 0.0
    # R_a + R_b > 0 and f = 1.5: -m_b (R_a + R_b) f^4 (pushes a away from b along ∇_a W)
    got = tensile_correction(0.025, 1.5, 8.0e-4, 2.0e-4)
    assert got == pytest.approx(-0.025 * 1.0e-3 * 1.5 ** 4, rel=1e-14)


def test_tensile_term_in_the_loop_equals_brute_force():
    phys = {"density_filter": "delta_fourtakas"}
    on = disturbed({**phys, "tensile_correction": True}, "pairs")
    off = disturbed(phys, "pairs")
    pa = on.particles
    # a state with tension somewhere, so that both branches of R are exercised
    k = on.constants
    assert (pa.p < 0).any() and (pa.p > 0).any()
    on.evaluate()
    off.evaluate()
    dax = on.forces["ax"] - off.forces["ax"]
    daz = on.forces["az"] - off.forces["az"]
    kern = get_kernel(on.case.physics["kernel"])
    h, dx = k.h, on.case.particles["dx"]
    w_dx = kern.w(dx, h)
    fl = np.flatnonzero(pa.kind == 0)
    x, z, m = pa.x[fl], pa.z[fl], pa.mass[fl]
    r_t = np.array([tensile_stress(p / r ** 2) for p, r in zip(pa.p[fl], pa.rho[fl])])
    want_x, want_z = np.zeros(len(fl)), np.zeros(len(fl))
    for i in range(len(fl)):
        ddx, ddz = x[i] - x, z[i] - z
        r = np.hypot(ddx, ddz)
        near = (r > 0) & (r < 2 * h)
        for j in np.flatnonzero(near):
            f_ab = kern.f(r[j], h)
            fp = -m[j] * (r_t[i] + r_t[j]) * (kern.w(r[j], h) / w_dx) ** 4
            want_x[i] += fp * f_ab * ddx[j]
            want_z[i] += fp * f_ab * ddz[j]
    scale = np.abs(want_x).max()
    assert scale > 0
    assert np.abs(dax[fl] - want_x).max() <= 1e-8 * scale
    assert np.abs(daz[fl] - want_z).max() <= 1e-8 * np.abs(want_z).max()
