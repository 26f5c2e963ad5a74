import numpy as np
import pytest
from two_layer_frames import two_layer_frames

from hoomd_confsusp.analysis import synthetic
from hoomd_confsusp.analysis.trajectory import (
    AnalysisOptions,
    analyze_frame,
    analyze_trajectory,
    select_frames,
)


def test_select_frames():
    assert select_frames(None, 4) == [0, 1, 2, 3]
    assert select_frames("1:3", 4) == [1, 2]
    assert select_frames("::2", 5) == [0, 2, 4]
    assert select_frames("last:2", 5) == [3, 4]
    assert select_frames(-1, 5) == [4]
    assert select_frames("2", 5) == [2]
    assert select_frames([0, -1], 3) == [0, 2]
    for bad in ("a:b", "9", "1:2:3:4"):
        with pytest.raises(ValueError):
            select_frames(bad, 5)
    with pytest.raises(ValueError, match="do not exist"):
        select_frames([7], 3)


@pytest.fixture
def traj(tmp_path):
    confs = [synthetic.layered_crystal(3, nx=10, nz=10, noise=0.05, seed=s) for s in range(4)]
    path = tmp_path / "t.gsd"
    synthetic.write_trajectory(path, confs)
    return path


def test_trajectory_series_and_averages(traj):
    res = analyze_trajectory(traj, frames="1:", progress=False)
    assert res.frames == [1, 2, 3]
    assert res.series["step"] == [1, 2, 3]
    av = res.averages()
    assert av["xi"]["mean"] > 0.95 and av["n_layers"]["mean"] == 3
    assert av["regime_counts"]["bridged"] == 3 and av["regime"] == "bridged"
    assert len(res.mean_profile["centers"]) == len(res.mean_profile["density"]["all"])
    assert res.mean_rdf is not None and len(res.mean_rdf["g"]) == 100
    d = res.to_dict()
    assert len(d["per_frame"]) == 3 and d["per_frame"][0]["n_layers"] == 3


def test_trajectory_from_configurations():
    confs = [synthetic.layered_crystal(2, nx=8, nz=8) for _ in range(2)]
    res = analyze_trajectory(confs, progress=False, options=AnalysisOptions(compute_rdf=False))
    assert res.mean_rdf is None and res.frames == [0, 1]
    with pytest.raises(ValueError, match="no frames"):
        analyze_trajectory([], progress=False)


def test_frame_summary_is_complete():
    fa = analyze_frame(synthetic.layered_crystal(2, "square", nx=8, nz=8))
    s = fa.summary()
    for key in ("xi", "n_layers", "layers", "stripes", "bridges", "regime", "gap_over_d"):
        assert key in s
    assert [layer["lattice"] for layer in s["layers"]] == ["square", "square"]
    assert np.isclose(s["gap_over_d"], fa.gap / 2.0)


def test_pooled_xi_finds_layers_that_single_small_frames_cannot():
    # two layers of 15 spheres (centres 1 from each wall) per frame: too few for the 5-sigma
    # peak test of one frame, clearly significant once 8 frames are pooled
    from hoomd_confsusp.analysis.layering import layering_order
    from hoomd_confsusp.analysis.profiles import density_profile, pool_profiles
    from hoomd_confsusp.analysis.trajectory import analyze_trajectory

    frames = two_layer_frames()
    single = layering_order(frames[0])
    pooled = layering_order(pool_profiles([density_profile(f) for f in frames]))
    assert single.xi == 0.0
    assert pooled.n_layers == 2 and pooled.xi > 0.9
    ta = analyze_trajectory(frames, progress=False)
    assert ta.mean_profile["xi_pooled"] == pytest.approx(pooled.xi)
    assert ta.mean_profile["n_layers_pooled"] == 2
    # issue 15, bug 6: the trajectory quotes the pooled xi and says so; every frame's
    # layers (psi, stripes) and regime come from the pooled peaks, its own xi stays 0
    lay = ta.layering_summary()
    assert lay["xi"] == pytest.approx(pooled.xi) and lay["n_layers"] == 2
    assert lay["source"] == "histogram pooled over 8 frames" and lay["xi_frame_mean"] == 0.0
    assert ta.to_dict()["layering"] == lay
    for s in ta.per_frame:
        assert s["xi"] == 0.0 and s["layers_from"] == "pooled"
        assert s["layers_xi"] == pytest.approx(pooled.xi) and len(s["layers"]) == 2
        assert s["regime"] != "disordered"  # layered, or bridged where spheres touch
    assert ta.averages()["regime"] == "layered"
    # one frame: its own peaks, nothing pooled
    one = analyze_trajectory(frames[:1], progress=False).layering_summary()
    assert one["source"] == "single frame" and one["xi"] == 0.0
