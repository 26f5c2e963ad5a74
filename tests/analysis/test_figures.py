from hoomd_confsusp.analysis import figures, synthetic
from hoomd_confsusp.analysis.trajectory import analyze_frame


def test_every_figure_writes_a_png(tmp_path):
    c, _ = synthetic.buckled_layer(nx=16, nz=16, mode=(0, 2), amplitude=0.3)
    fa = analyze_frame(c)
    paths = [
        figures.plot_profile(fa.profile, fa.layering, tmp_path / "p.png"),
        figures.plot_layer_maps(c, fa.labels, fa.stripes, tmp_path / "l.png"),
        figures.plot_bridges(c, fa.bridges, tmp_path / "b.png"),
        figures.plot_rdf(fa.rdf, fa.reference_diameter, tmp_path / "r.png"),
        figures.plot_series({"xi": [0.1, 0.2], "n_bridges": [0, 1]}, [0, 1], tmp_path / "s.png"),
    ]
    for p in paths:
        with open(p, "rb") as fh:
            assert fh.read(8) == b"\x89PNG\r\n\x1a\n"


def test_bridges_figure_with_spanning_cluster(tmp_path):
    c = synthetic.layered_crystal(2, nx=6, nz=6)
    fa = analyze_frame(c)
    assert fa.bridges.n_bridges > 0
    figures.plot_bridges(c, fa.bridges, tmp_path / "b.png")
    assert (tmp_path / "b.png").stat().st_size > 1000


def test_bridges_title_counts_in_the_right_number(tmp_path, monkeypatch):
    # issue 15: "1 spanning clusters"
    import matplotlib.pyplot as plt

    c = synthetic.layered_crystal(2, nx=6, nz=6)
    fa = analyze_frame(c)
    assert fa.bridges.n_spanning_clusters == 1 and fa.bridges.n_bridges > 1
    monkeypatch.setattr(plt, "close", lambda fig=None: None)  # keep the figure to read it
    figures.plot_bridges(c, fa.bridges, tmp_path / "b.png")
    fig = plt.gcf()
    title = fig.axes[0].get_title()
    monkeypatch.undo()
    plt.close(fig)
    assert title == f"bridges: {fa.bridges.n_bridges} chains, 1 spanning cluster"
