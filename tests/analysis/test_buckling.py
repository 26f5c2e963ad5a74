import numpy as np
import pytest

from hoomd_confsusp.analysis import synthetic
from hoomd_confsusp.analysis.buckling import displacement_structure_factor, layer_stripes


@pytest.mark.parametrize("mode", [(0, 3), (0, 5), (2, 0), (3, 4), (1, -2)])
def test_imposed_buckle_recovered_exactly(mode):
    c, q = synthetic.buckled_layer(nx=24, nz=24, mode=mode, amplitude=0.3)
    (s,) = layer_stripes(c)
    dqx, dqz = 2 * np.pi / c.box[0], 2 * np.pi / c.box[2]
    # within one wavevector bin (S(q) = S(-q): compare up to sign)
    sign = 1 if (q[0] > 0 or (q[0] == 0 and q[1] > 0)) else -1
    assert abs(s.q[0] - sign * q[0]) <= dqx + 1e-9 and abs(s.q[1] - sign * q[1]) <= dqz + 1e-9
    assert s.wavelength == pytest.approx(2 * np.pi / np.hypot(*q), rel=1e-6)
    assert s.amplitude == pytest.approx(0.3, rel=0.02)
    stripe_angle = np.degrees(np.arctan2(abs(q[0]), abs(q[1])))
    assert s.angle_deg == pytest.approx(stripe_angle, abs=1e-6)
    assert s.buckled


def test_stripes_along_flow_have_zero_angle():
    c, q = synthetic.buckled_layer(nx=30, nz=30, wavelength=8.0, angle_deg=90, amplitude=0.2)
    (s,) = layer_stripes(c)
    assert s.angle_deg == pytest.approx(0.0) and s.q[0] == 0.0
    assert s.wavelength == pytest.approx(2 * np.pi / q[1])


@pytest.mark.parametrize("shear", [0.0, 30.0, 90.0, 120.0, -60.0, 200.0])
def test_stripe_angle_relative_to_the_shear_direction(shear):
    # an oblique buckle: its stripes run perpendicular to the imposed wavevector q
    c, q = synthetic.buckled_layer(nx=40, nz=40, mode=(2, 3), amplitude=0.2)
    stripes = np.degrees(np.arctan2(q[1], q[0])) + 90.0  # from x towards z
    (s,) = layer_stripes(c, shear_direction=shear)
    # the acute angle between two lines, computed from the imposed wavevector
    want = abs((stripes - shear + 90.0) % 180.0 - 90.0)
    assert s.angle_deg == pytest.approx(want, abs=1e-6)
    assert 0.0 <= s.angle_deg <= 90.0


def test_noisy_flat_layers_are_not_buckled():
    c = synthetic.layered_crystal(2, nx=16, nz=16, noise=0.1, seed=4)
    out = layer_stripes(c)
    assert len(out) == 2 and not any(s.buckled for s in out)
    assert all(s.contrast < 20 for s in out)


def test_structure_factor_of_a_plane_wave_and_grid():
    c, q = synthetic.buckled_layer(nx=20, nz=20, mode=(0, 2), amplitude=1.0)
    p = c.suspension_positions()
    u = p[:, 1] - p[:, 1].mean()
    qx, qz, s, f = displacement_structure_factor(p, u, c.box, 2.0)
    n = len(u)
    k = np.argmin(abs(qz - q[1]))
    assert s[0, k] == pytest.approx(n / 4, rel=1e-6)  # S_u(q0) = n A^2 / 4
    assert np.isnan(s[0, : len(qz) // 2 + 1]).all()  # q = 0 and redundant half masked
    assert np.nanmax(s) == pytest.approx(s[0, k])


def test_keep_maps_and_labels_check():
    c, _ = synthetic.buckled_layer(nx=12, nz=12, mode=(0, 2))
    (s,) = layer_stripes(c, keep_maps=True)
    assert s.s_u.shape == (len(s.qx), len(s.qz))
    with pytest.raises(ValueError):
        layer_stripes(c, labels=np.zeros(2, int))
