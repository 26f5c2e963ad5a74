import numpy as np
import pytest

from hoomd_confsusp.analysis import synthetic
from hoomd_confsusp.analysis.layering import assign_layers, find_layer_peaks, layering_order


@pytest.mark.parametrize("lattice", ["triangular", "square"])
@pytest.mark.parametrize("n_layers", [1, 2, 3, 5])
def test_crystals_are_layered(lattice, n_layers):
    c = synthetic.layered_crystal(n_layers, lattice, nx=10, nz=10, noise=0.05, seed=n_layers)
    res = layering_order(c)
    assert res.n_layers == n_layers
    assert res.xi > 0.95
    labels = assign_layers(c, res)
    # construction order: layer k holds particles k*100 ... (k+1)*100 - 1
    assert np.array_equal(labels, np.repeat(np.arange(n_layers), 100))


@pytest.mark.parametrize("n", [500, 2000, 20000])
def test_ideal_fluid_is_not_layered(n):
    xis = [layering_order(synthetic.ideal_fluid(n, 40, 40, 20.0, seed=s)).xi for s in range(5)]
    assert max(xis) < 0.1


def test_xi_of_a_known_histogram():
    # peaks of 1000 with valleys of 500 between them: each peak's higher adjacent minimum is 500
    counts = np.zeros(60)
    for centre in (10, 25, 40):
        counts[centre - 5 : centre + 6] = 500
        counts[centre - 1 : centre + 2] = 1000
    counts[15:21] = 500
    counts[30:36] = 500
    idx, fmax, fmin = find_layer_peaks(counts, 0.1, 1.0)
    assert len(idx) == 3
    assert np.allclose(fmax, 1000) and np.allclose(fmin, 500)
    assert 1 - np.mean(fmin / fmax) == pytest.approx(0.5)


def test_wall_peaks_of_a_fluid_compare_with_the_interior():
    # flat profile of 200 per bin with two contact peaks of 400: xi = 1 - 200/400
    counts = np.full(100, 200.0)
    counts[0] = counts[-1] = 400.0
    idx, fmax, fmin = find_layer_peaks(counts, 0.0675, 1.0)
    assert list(idx) == [0, 99]
    assert np.allclose(fmin / fmax, 0.5)


def test_bad_counts():
    with pytest.raises(ValueError):
        find_layer_peaks(np.array([1.0, np.nan]), 0.1, 1.0)


# normalised bin heights read off the demo's pooled y-histogram at H/2a = 6 (95 spheres,
# 10 frames, bins of 0.0675 d from y = 0.47 d): 7 visible peaks, at about 0.5, 1.4, 2.0,
# 2.8, 3.75, 4.6 and 5.5 diameters
DEMO_H6 = [0.67, 0.41, 0.24, 0.10, 0.12, 0.06, 0.04, 0.00, 0.03, 0.13, 0.11, 0.10, 0.25,
           0.26, 0.15, 0.08, 0.04, 0.01, 0.06, 0.06, 0.17, 0.26, 0.17, 0.29, 0.21, 0.15,
           0.05, 0.01, 0.10, 0.04, 0.03, 0.05, 0.08, 0.20, 0.39, 0.39, 0.26, 0.10, 0.03,
           0.00, 0.03, 0.03, 0.02, 0.05, 0.07, 0.04, 0.13, 0.40, 0.50, 0.32, 0.16, 0.05,
           0.02, 0.00, 0.00, 0.00, 0.00, 0.00, 0.02, 0.10, 0.03, 0.40, 0.63, 0.41, 0.10,
           0.04, 0.02, 0.02, 0.00, 0.00, 0.00, 0.00, 0.00, 0.02, 0.19, 0.57, 1.00]  # fmt: skip


def test_pooled_profile_with_seven_visible_peaks_has_seven_layers():
    # issue 15: n_layers = 5 at H/2a = 6 where the histogram shows about 7 peaks; a
    # single-bin significance test passes only 5 (the weak interior ones at 4.4, 4.6 sigma)
    shape = np.zeros(89)
    shape[7 : 7 + len(DEMO_H6)] = DEMO_H6
    counts = np.round(shape * 950 / shape.sum())
    idx, fmax, fmin = find_layer_peaks(counts, 0.0675, 1.0)
    heights = (idx + 0.5) * 0.0675
    assert len(idx) == 7, heights
    assert np.allclose(heights, [0.5, 1.4, 2.0, 2.8, 3.75, 4.6, 5.5], atol=0.2)
    # the single-bin test alone finds the 5 strong ones
    assert len(find_layer_peaks(counts, 0.0675, 1.0, peak_width=0.0675)[0]) == 5
