"""The Monaghan & Kos time step and the cell-list bounding box, reduced in one chunk per
thread, against NumPy's whole-array versions (exact: a minimum does not round), and a
non-finite force must give a non-finite step so that the blow-up guard stops the run."""

import math

import numpy as np
import pytest

from sphillway.neighbours import _bounding_box
from sphillway.scheme import time_step

H, C0, RHO0, CFL = 0.01, 20.0, 1000.0, 0.3


def reference(ax, az, rho, cv, kind):
    """SPEC §1: Δt = CFL min(min_a sqrt(h/|f_a|), min_a h/(c_a + cv_a)), c_a = c0 (ρ/ρ0)³."""
    fl = kind != 1
    f = np.hypot(ax, az)[fl]
    dt_f = np.sqrt(H / f[f > 0]).min() if np.any(f > 0) else np.inf
    c = C0 * (rho[fl] / RHO0) ** 3
    return CFL * min(dt_f, (H / (c + cv[fl])).min())


@pytest.mark.parametrize("n", [10, 5000, 20001])
@pytest.mark.parametrize("threads", [1, 2, 8])
def test_time_step_equals_whole_array_minimum(n, threads):
    rng = np.random.default_rng(n)
    ax, az = rng.normal(0, 50, n), rng.normal(-9.81, 50, n)
    rho = rng.uniform(990, 1010, n)
    cv = rng.uniform(0, 5, n)
    kind = rng.choice(np.array([0, 1, 2], dtype=np.int8), n)
    got = time_step(ax, az, rho, cv, kind, H, C0, RHO0, CFL, threads)
    assert got == pytest.approx(reference(ax, az, rho, cv, kind), rel=1e-14)


@pytest.mark.parametrize("field", ["ax", "rho", "cv"])
def test_time_step_is_nan_when_a_fluid_value_is(field):
    n = 20000
    arrays = {"ax": np.zeros(n), "az": np.full(n, -9.81), "rho": np.full(n, RHO0),
              "cv": np.zeros(n)}
    arrays[field][12345] = np.nan
    dt = time_step(arrays["ax"], arrays["az"], arrays["rho"], arrays["cv"],
                   np.zeros(n, dtype=np.int8), H, C0, RHO0, CFL, 2)
    assert math.isnan(dt)


@pytest.mark.parametrize("n", [1, 7, 4096, 50001])
def test_bounding_box_equals_numpy(n):
    rng = np.random.default_rng(n)
    x, z = rng.normal(size=n), rng.normal(size=n)
    assert _bounding_box(x, z, 2) == (x.min(), x.max(), z.min(), z.max())
