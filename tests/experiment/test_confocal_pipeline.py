"""End to end with the real tools: synthetic confocal stacks featured by trackpy.

Known configurations (four layers of 2 um spheres between plates 8 um apart, sheared with
a prescribed oscillatory linear profile and slip at both plates) are rendered as 3D
stacks (voxels 0.2 x 0.2 x 0.135 um, the seed's 0.135 um in z; a Gaussian point-spread
function, background and noise: :func:`hoomd_confsusp.experiment.render_stack`),
featured with ``trackpy.locate`` in 3D and linked with ``trackpy.link``. xi, the walls,
the layer positions, the density profile and the effective strain of the featured
coordinates must match those of the true coordinates within the stated tolerances.
"""

import numpy as np
import pytest

from hoomd_confsusp import experiment
from hoomd_confsusp.analysis import strain
from hoomd_confsusp.analysis.layering import layering_order
from hoomd_confsusp.analysis.profiles import density_profile, pool_profiles

pd = pytest.importorskip("pandas", reason="pip install 'hoomd-confsusp[experiment]'")
tp = pytest.importorskip("trackpy", reason="pip install 'hoomd-confsusp[experiment]'")
tp.quiet()
# trackpy 0.7 calls pandas APIs that pandas 3 deprecates
pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

VOXEL = np.array([0.2, 0.2, 0.135])  # um per pixel along x, y, z
SIGMA_UM = np.array([0.25, 0.25, 0.35])  # PSF standard deviations
D, GAP, Z0 = 2.0, 8.0, 1.0  # diameter, plate gap, z of the bottom plate in the stack [um]
GAMMA, SLIP_B = 0.25 * np.exp(-0.3j), 0.15 * np.exp(0.2j)
FPC = 16  # frames per cycle, one cycle at 1 Hz
FOV = 24.0  # image width along x and y [um]
DIAMETERS_PX = (13, 7, 7)  # trackpy's feature diameters along (z, y, x)
MARGIN_PX = DIAMETERS_PX[2] // 2  # trackpy finds no centre closer to an image edge
#: the region where centres can be found [um]: the field of view of the tracks
FOUND = FOV - 2 * MARGIN_PX * VOXEL[0]


def configurations(seed=4, spacing=2.2, fov=FOV, spread=0.45):
    rng = np.random.default_rng(seed)
    rows = int(fov / (spacing * np.sqrt(3) / 2)) + 1
    sites = np.array([[(i + 0.5 * (j % 2)) * spacing, j * spacing * np.sqrt(3) / 2]
                      for j in range(rows) for i in range(int(fov / spacing) + 1)])  # fmt: skip
    layers = []
    for k, h in enumerate((1.0, 3.0, 5.0, 7.0)):
        q = sites + (k % 2) * np.array([spacing / 2, spacing * np.sqrt(3) / 6])
        q = q + rng.normal(0, 0.1, q.shape)
        z = np.clip(h + rng.normal(0, spread, len(q)), 1.0, GAP - 1.0)  # spheres touch the plates
        layers.append(np.column_stack([q, z]))
    P0 = np.vstack(layers)
    U = SLIP_B + GAMMA * P0[:, 2]
    out = []
    for k in range(FPC + 1):
        P = P0.copy()
        P[:, 0] += (U * np.exp(2j * np.pi * k / FPC)).imag
        out.append(P)
    return out


@pytest.fixture(scope="module")
def tracks():
    rng = np.random.default_rng(7)
    true_frames = configurations()
    shape = (int(round((GAP + 2 * Z0) / VOXEL[2])), int(FOV / VOXEL[1]), int(FOV / VOXEL[0]))
    found, truth = [], []
    for k, P in enumerate(true_frames):
        px = np.column_stack([P[:, 0] / VOXEL[0], P[:, 1] / VOXEL[1], (P[:, 2] + Z0) / VOXEL[2]])
        # the true centres inside the region where trackpy can find them (its margin)
        inside = np.all((px[:, :2] >= MARGIN_PX) & (px[:, :2] < FOV / VOXEL[:2] - MARGIN_PX), 1)
        truth.append(pd.DataFrame({"x": px[inside, 0], "y": px[inside, 1], "z": px[inside, 2],
                                   "frame": k, "particle": np.flatnonzero(inside)}))  # fmt: skip
        stack = experiment.render_stack(px, shape, SIGMA_UM / VOXEL, noise=0.03, rng=rng)
        f = tp.locate(stack, DIAMETERS_PX, separation=(11, 5, 5))
        f["frame"] = k
        found.append(f)
    feat = pd.concat(found, ignore_index=True)
    for c, v in zip("xyz", VOXEL, strict=True):
        feat[c + "_um"] = feat[c] * v
    linked = tp.link(feat, 1.0, pos_columns=["x_um", "y_um", "z_um"])
    kw = dict(pixel_size=tuple(VOXEL), frame_interval=1.0 / FPC, diameter=D, frequency=1.0,
              strain_amplitude=0.3, field_of_view=(FOUND, FOUND))  # fmt: skip
    return (experiment.read_tracks(pd.concat(truth), walls=(Z0, Z0 + GAP), **kw),
            experiment.read_tracks(linked, **kw))  # fmt: skip


def pooled(tr):
    return layering_order(pool_profiles([density_profile(c) for c in tr.configurations()]))


def test_featured_walls_layers_xi_and_profile_match_the_truth(tracks):
    true, feat = tracks
    bottom = feat.origin_um[1] - 0.5 * feat.gap
    assert bottom == pytest.approx(Z0, abs=0.05)  # walls found from the histogram
    assert bottom + feat.gap == pytest.approx(Z0 + GAP, abs=0.05)
    lt, lf = pooled(true), pooled(feat)
    assert lt.n_layers == lf.n_layers == 4
    assert 0.3 < lt.xi < 0.99
    assert lf.xi == pytest.approx(lt.xi, abs=0.05)

    # layer positions: mean height within 0.5 um of each true layer, above the true plate
    def layer_means(tr):
        z = np.concatenate([p[:, 1] for p in tr.positions]) + tr.origin_um[1] - Z0
        return np.array([z[np.abs(z - h) < 0.5].mean() for h in (1.0, 3.0, 5.0, 7.0)])

    ht, hf = layer_means(true), layer_means(feat)
    np.testing.assert_allclose(hf, ht, atol=0.03)
    print(
        f"confocal: xi {lf.xi:.4f} (true {lt.xi:.4f}), walls {bottom:.4f} "
        f"{bottom + feat.gap:.4f} (true {Z0}, {Z0 + GAP}), layers {np.round(hf, 4)} "
        f"(true {np.round(ht, 4)}) um"
    )

    # density profiles n(h) above the true plate: shape (largest difference of the
    # cumulative distributions) and magnitude (spheres per wall area and frame)
    def profile(tr):
        h = np.concatenate([p[:, 1] for p in tr.positions]) + tr.origin_um[1] - Z0
        counts, _ = np.histogram(h, bins=np.linspace(0.0, GAP, 60))
        return counts, h.size / (tr.box[0] * tr.box[2] * tr.n_frames)

    (ct, nt), (cf, nf) = profile(true), profile(feat)
    ks = np.abs(np.cumsum(cf) / cf.sum() - np.cumsum(ct) / ct.sum()).max()
    assert ks < 0.03
    assert nf == pytest.approx(nt, rel=0.05)
    print(f"confocal: profile KS distance {ks:.4f}, spheres per um^2 {nf:.4f} (true {nt:.4f})")


def test_featured_effective_strain_matches_the_truth(tracks):
    true, feat = tracks
    rt, rf = strain.effective_strain(true), strain.effective_strain(feat)
    assert rt.amplitude == pytest.approx(abs(GAMMA), abs=1e-3)  # the true coordinates
    assert rf.amplitude == pytest.approx(rt.amplitude, abs=0.01)
    assert rf.phase == pytest.approx(rt.phase, abs=0.05)
    assert abs(rf.slip_bottom - rt.slip_bottom) < 0.05
    assert abs(rf.slip_top - rt.slip_top) < 0.05
    print(
        f"confocal: gamma_eff {rf.amplitude:.4f} (true {rt.amplitude:.4f}), phase "
        f"{rf.phase:+.4f} ({rt.phase:+.4f}), slip bottom {abs(rf.slip_bottom):.4f} "
        f"({abs(rt.slip_bottom):.4f}), top {abs(rf.slip_top):.4f} ({abs(rt.slip_top):.4f})"
    )
