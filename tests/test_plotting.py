"""``plotting.draw_particles``: every particle drawn once, in its own layer, fluid coloured by
the field asked for (brute-force count against the input)."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from sphillway.plotting import draw_particles  # noqa: E402


def test_draw_particles_layers_and_colours():
    rng = np.random.default_rng(3)
    n = 50
    kind = np.array([0] * 30 + [1] * 12 + [2] * 8, dtype=np.int8)
    frame = {"x": rng.random(n), "z": rng.random(n), "u": rng.normal(size=n),
             "w": rng.normal(size=n), "p": rng.normal(size=n), "kind": kind}
    wx, wz = np.linspace(0, 1, 20), np.zeros(20)
    fig, ax = plt.subplots()
    sc = draw_particles(ax, frame, wx, wz, "speed")
    walls, dynamic, buffer, fluid = ax.collections
    assert len(walls.get_offsets()) == 20 and len(dynamic.get_offsets()) == 12
    assert len(buffer.get_offsets()) == 8 and fluid is sc
    assert np.allclose(sc.get_offsets(), np.column_stack([frame["x"], frame["z"]])[:30])
    assert np.allclose(sc.get_array(), np.hypot(frame["u"], frame["w"])[:30], rtol=0, atol=1e-15)
    assert len(fig.axes) == 2  # the colour bar
    plt.close(fig)
    fig, ax = plt.subplots()
    sc = draw_particles(ax, frame, wx, wz, "p", colorbar=False)
    assert np.array_equal(sc.get_array(), frame["p"][:30]) and len(fig.axes) == 1
    with pytest.raises(ValueError, match="field"):
        draw_particles(ax, frame, wx, wz, "vorticity")
    plt.close(fig)
