import json
import math
import os

import pytest

from hoomd_confsusp.models import ShearCellSpec
from hoomd_confsusp.workflow import aggregate as A
from hoomd_confsusp.workflow import figures as F
from hoomd_confsusp.workflow import synthetic


def rec(series, gap, eta, rep=0, spread=0.1, xi=None, phi=0.52, r=0.0, bridges=None):
    return {
        "job": f"{series}-{gap}-{rep}",
        "series": series,
        "gap": gap,
        "phi": phi,
        "r": r,
        "replica": rep,
        "bulk": gap is None,
        "synthetic": False,
        "eta_star": eta,
        "eta_star_spread": spread,
        "eta_star_hydro": 0.6 * eta,
        "eta_star_contact": 0.4 * eta,
        "eta_prime_hydro": 0.5 * eta,
        "sd_eta": None if gap is None else 3.0 + 0.1 * gap,
        "sd_eta_err": 0.05,
        "sd_eta_lr_frozen": None if gap is None else 1.5,
        "sd_eta_lr_frozen_err": 0.02,
        "xi": xi,
        "xi_std": 0.01,
        "n_bridges": bridges,
        "n_bridges_std": 0.5,
        "profile": None
        if gap is None
        else {
            "centers": [0.5, 1.5, 2.5, 3.5],
            "bin_width": 1.0,
            "density": {"A": [1.0, 0.2, 0.2, 1.0]},
        },
        "reference_diameter": 2.0,
    }


def test_replica_mean_standard_error_and_bulk_normalisation():
    rows = A.summarize(
        [
            rec("s", None, 10.0, 0),
            rec("s", None, 12.0, 1),
            rec("s", 4.0, 5.0, 0),
            rec("s", 4.0, 7.0, 1),
        ]
    )
    bulk = next(r for r in rows if r["bulk"])
    conf = next(r for r in rows if not r["bulk"])
    assert bulk["eta_star"] == pytest.approx(11.0)
    assert bulk["eta_star_err"] == pytest.approx(math.sqrt(2.0) / math.sqrt(2.0))
    assert conf["eta_rel"] == pytest.approx(6.0 / 11.0)
    rel = math.sqrt((1.0 / 6.0) ** 2 + (1.0 / 11.0) ** 2)
    assert conf["eta_rel_err"] == pytest.approx(6.0 / 11.0 * rel)
    assert conf["hydro_rel"] == pytest.approx(0.6 * 6.0 / 11.0)
    assert conf["n_replicas"] == 2


def test_single_replica_uses_cycle_spread():
    rows = A.summarize([rec("s", None, 10.0, spread=0.5), rec("s", 3.0, 8.0, spread=0.4)])
    conf = next(r for r in rows if not r["bulk"])
    assert conf["eta_star_err"] == pytest.approx(0.4)
    assert conf["eta_star_contact_err"] == pytest.approx(0.4 * 0.4)


def test_series_without_bulk_has_no_ratio():
    rows = A.summarize([rec("s", 3.0, 8.0)])
    assert rows[0]["eta_rel"] is None


def test_linear_fit_recovers_a_line():
    fit = A.linear_fit([0, 0.2, 0.5, 1.0], [2.0, 1.6, 1.0, 0.0])
    assert fit["slope"] == pytest.approx(-2.0)
    assert fit["R"] == pytest.approx(-1.0)
    assert A.linear_fit([0, 1], [1, 2]) is None


def test_make_figures_writes_png_and_pdf_for_every_figure(tmp_path):
    recs = [rec("m", None, 10.0)]
    for g, eta, xi in ((2.0, 14.0, 0.9), (3.0, 7.0, 0.7), (4.0, 8.0, 0.5), (8.0, 9.0, 0.2)):
        recs.append(rec("m", g, eta, xi=xi, bridges=3.0 / g))
        recs[-1].update(eta_star_effective=5 * eta, gamma_eff=0.2, slip_bottom_fraction=0.4,
                        slip_top_fraction=0.4)  # fmt: skip
    recs += [
        rec("low", None, 5.0, phi=0.38),
        rec("low", 2.0, 5.5, phi=0.38),
        rec("low", 4.0, 4.9, phi=0.38),
    ]
    for r_ in (1.0, 3.0):
        recs += [
            rec(f"b{r_}", None, 9.0, r=r_),
            rec(f"b{r_}", 2.0, 10.0, r=r_),
            rec(f"b{r_}", 4.0, 8.5, r=r_),
        ]
    recs.append(rec("m", 3.5, 9.5, xi=0.6, bridges=1.0))
    for r_ in recs:  # small synthetic trajectories for the cross-section figure
        if r_["series"] == "m" and r_["gap"] in (3.0, 3.5):
            out = tmp_path / "runs" / str(r_["gap"])
            synthetic.run_shear(ShearCellSpec(gap=r_["gap"], Lx=6.0, Lz=6.0), out)
            r_["trajectory"] = str(out / "trajectory.gsd")
    rows = A.summarize(recs)
    m = F.make_figures(rows, str(tmp_path), fingerprint="abc")
    assert set(m["figures"]) == set(F.FIGURES), m["skipped"]
    for name in F.FIGURES:
        assert (tmp_path / f"{name}.png").stat().st_size > 1000
        assert (tmp_path / f"{name}.pdf").is_file()
    assert m["fit_viscosity_xi"]["n"] == 5
    assert json.loads((tmp_path / "manifest.json").read_text())["fingerprint"] == "abc"
    assert (tmp_path / "results.csv").read_text().startswith("phi,r,gap")


def test_make_figures_without_data_skips_and_says_why(tmp_path):
    m = F.make_figures([], str(tmp_path))
    assert m["figures"] == {}
    assert set(m["skipped"]) == set(F.FIGURES)
    assert not any(p.endswith(".png") for p in os.listdir(tmp_path))


def test_hydrodynamic_rows_add_the_solvent_to_the_lr_part():
    rows = A.summarize([rec("s", None, 10.0, spread=0.5), rec("s", 3.0, 8.0, spread=0.4)])
    conf = next(r for r in rows if not r["bulk"])
    assert conf["lr_hydro"] == pytest.approx(1.0 + 4.0)
    assert conf["lr_hydro_err"] == pytest.approx(0.4 * 0.5)
    assert conf["sd_eta"] == pytest.approx(3.3) and conf["sd_eta_err"] == pytest.approx(0.05)


def test_cross_section_gaps_are_commensurate_and_incommensurate():
    gaps = [2.0, 2.25, 2.5, 2.75, 3.0, 3.25, 3.5, 3.75, 4.0, 4.5, 5.0, 6.0, 8.0]
    com, inc = F.pick_cross_section_gaps(gaps)
    assert com == [3.0, 4.0]
    assert inc == [2.5, 3.5]
    assert F.pick_cross_section_gaps([2.0, 6.0]) == ([], [])
    assert F.pick_cross_section_gaps([3.0, 3.9]) == ([3.0, 3.9], [])  # 3.9 is near 4


@pytest.fixture
def drawn(monkeypatch):
    """Keep the figures that F draws open: {name: figure}."""
    figs = {}

    def keep(fig, out_dir, name, synthetic):
        figs[name] = fig
        return name + ".png"

    monkeypatch.setattr(F, "_save", keep)
    yield figs
    import matplotlib.pyplot as plt

    for fig in figs.values():
        plt.close(fig)


def study_rows(gaps=(2.0, 3.0, 4.0, 6.0)):
    recs = [rec("m", None, 10.0)]
    recs += [rec("m", g, 6.0 + g, xi=0.5, bridges=1.0) for g in gaps]
    for r_ in (1.0, 3.0):
        recs += [rec(f"b{r_}", None, 9.0, r=r_), rec(f"b{r_}", 2.0, 10.0, r=r_)]
    return A.summarize(recs)


GAP_FIGURES = ("viscosity_vs_gap", "xi_vs_gap", "hydro_contact_vs_gap", "bridges_vs_gap",
               "phi_comparison", "bidisperse", "hydrodynamic_viscosity_vs_gap")  # fmt: skip


def legend_texts(fig):
    return [t.get_text() for t in fig.axes[0].get_legend().get_texts()]


def test_gap_figures_share_one_x_range_and_name_the_regimes(tmp_path, drawn):
    # issue 15: data ending at H/2a = 6 leave no empty 6-15 range, every figure the same
    rows = study_rows()
    for name in GAP_FIGURES:
        getattr(F, "fig_" + name)(rows, str(tmp_path))
    ranges = {name: drawn[name].axes[0].get_xlim() for name in GAP_FIGURES}
    assert len(set(ranges.values())) == 1, ranges
    lo, hi = ranges["xi_vs_gap"]
    assert lo == 0 and 6.0 < hi < 7.0
    for name in GAP_FIGURES:
        texts = legend_texts(drawn[name])
        assert any("oscillations" in t for t in texts), (name, texts)


def test_figure_labels_say_what_is_drawn(tmp_path, drawn):
    rows = study_rows()
    F.fig_bidisperse(rows, str(tmp_path))
    assert legend_texts(drawn["bidisperse"])[-3:] == ["r = 0 (monodisperse)", "r = 1", "r = 3"]
    F.fig_hydro_contact_vs_gap(rows, str(tmp_path))
    assert "magnitudes" in drawn["hydro_contact_vs_gap"].axes[0].get_title()


def test_hydrodynamic_viscosity_y_range_fits_the_data(tmp_path, drawn):
    rows = study_rows()
    F.fig_hydrodynamic_viscosity_vs_gap(rows, str(tmp_path))
    keys = ("lr_hydro", "sd_eta", "sd_eta_lr_frozen")
    rows_m = [r for r in rows if r["series"] == "m"]
    values = [r[k] + (r.get(k + "_err") or 0.0) for r in rows_m
              for k in keys if r.get(k) is not None]  # fmt: skip
    low = [r[k] - (r.get(k + "_err") or 0.0) for r in rows_m
           for k in keys if r.get(k) is not None]  # fmt: skip
    y0, y1 = drawn["hydrodynamic_viscosity_vs_gap"].axes[0].get_ylim()
    span = max(values) - min(low)
    assert max(values) < y1 <= max(values) + 0.15 * span
    assert min(low) - 0.15 * span <= y0 < min(low)


def test_effective_strain_viscosity_over_the_bulk(tmp_path):
    bulk = rec("s", None, 10.0, spread=0.5)
    conf = [dict(rec("s", 3.0, 2.0, rep=k, spread=0.2), eta_star_effective=e, gamma_eff=g,
                 gamma_eff_err=0.01, slip_bottom_fraction=0.4, slip_top_fraction=0.45)
            for k, (e, g) in enumerate([(16.0, 0.125), (20.0, 0.1)])]  # fmt: skip
    rows = A.summarize([bulk, *conf])
    row = next(r for r in rows if not r["bulk"])
    # replica means, then the ratio to the bulk's |eta*| (imposed = felt strain there)
    assert row["eta_star_effective"] == pytest.approx(18.0)
    assert row["eta_eff_rel"] == pytest.approx(1.8)
    assert row["eta_eff_rel_err"] == pytest.approx(
        1.8 * math.hypot(2.0 / 18.0, 0.5 / 10.0))  # fmt: skip
    assert row["gamma_eff"] == pytest.approx(0.1125)
    png = F.fig_effective_strain_vs_gap(rows, str(tmp_path))
    assert png and os.path.getsize(png) > 0
