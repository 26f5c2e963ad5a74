"""The medium study's particle walls against smooth lubricating walls, gap by gap.

    python compare_walls.py --rough results-medium --smooth results-medium-smooth \
        --out results-medium-smooth/walls_vs_gap.png

Reads the ``results.csv`` of the two exported studies (``export_results.py``), keeps the
phi = 0.52 monodisperse rows, and draws against H/2a: |eta*|/eta_bulk with the imposed
strain and with the effective strain (the strain the suspension feels), the effective
strain over the imposed one, and the contact share of |eta*|. Prints the same numbers as a
Markdown table (one column per gap that both series have). Nothing is computed here that
the studies did not store.
"""

from __future__ import annotations

import argparse
import csv
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLUMNS = ("eta_rel", "eta_rel_err", "eta_eff_rel", "eta_eff_rel_err", "gamma_eff",
           "contact_rel", "hydro_rel", "xi", "n_bridges")  # fmt: skip


def _number(text: str) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def read_series(folder: str, phi: float = 0.52, r: float = 0.0) -> dict[float, dict]:
    """Rows of ``folder/results.csv`` at (phi, r), keyed by gap (confined rows only)."""
    path = os.path.join(folder, "results.csv")
    if not os.path.isfile(path):
        raise SystemExit(f"compare_walls: {path} not found; export the study first "
                         "(python export_results.py --project ... --out ...)")  # fmt: skip
    out = {}
    with open(path, newline="", encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            if not row.get("gap"):
                continue
            if _number(row["phi"]) != phi or _number(row["r"]) != r:
                continue
            out[_number(row["gap"])] = {k: _number(row.get(k)) for k in COLUMNS}
    return out


def _fmt(value: float, err: float = math.nan) -> str:
    if not math.isfinite(value):
        return "-"
    return f"{value:.3g}" if not (math.isfinite(err) and err > 0) else f"{value:.3g} +- {err:.2g}"


#: interlayer spacing of close-packed (hcp/fcc) sphere layers, in diameters
CLOSE_PACKED_SPACING = math.sqrt(2.0 / 3.0)


def markdown_table(rough: dict, smooth: dict) -> str:
    gaps = sorted(set(rough) & set(smooth))
    head = "| H/2a | " + " | ".join(f"{g:g}" for g in gaps) + " |"
    lines = [head, "|---" * (len(gaps) + 1) + "|"]
    for label, series, key in (
        ("\\|eta*\\|/eta_bulk, particle walls (imposed strain)", rough, "eta_rel"),
        ("\\|eta*\\|/eta_bulk, smooth walls (imposed strain)", smooth, "eta_rel"),
        ("\\|eta*\\|/eta_bulk, particle walls (effective strain)", rough, "eta_eff_rel"),
        ("\\|eta*\\|/eta_bulk, smooth walls (effective strain)", smooth, "eta_eff_rel"),
        ("gamma_eff/gamma0, particle walls", rough, "gamma_eff"),
        ("gamma_eff/gamma0, smooth walls", smooth, "gamma_eff"),
        ("contact share, particle walls", rough, "contact_share"),
        ("contact share, smooth walls", smooth, "contact_share"),
        ("xi, particle walls", rough, "xi"),
        ("xi, smooth walls", smooth, "xi"),
    ):
        cells = []
        for g in gaps:
            row = series[g]
            if key == "contact_share":
                total = row["hydro_rel"] + row["contact_rel"]
                cells.append(_fmt(row["contact_rel"] / total if total > 0 else math.nan))
            else:
                cells.append(_fmt(row[key], row.get(key + "_err", math.nan)))
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _column(series: dict, key: str) -> list[float]:
    return [series[g][key] for g in sorted(series)]


def draw(rough: dict, smooth: dict, path: str) -> None:
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    styles = (("particle walls (the seed's)", rough, "C0", "o"),
              ("smooth lubricating walls", smooth, "C3", "s"))  # fmt: skip
    for label, series, colour, marker in styles:
        gaps = sorted(series)

        def get(key, series=series):
            return _column(series, key)

        axes[0].errorbar(gaps, get("eta_rel"), yerr=[e if math.isfinite(e) else 0 for e in
                         get("eta_rel_err")], color=colour, marker=marker, label=label)  # fmt: skip
        axes[0].plot(gaps, get("eta_eff_rel"), color=colour, marker=marker, ls="--",
                     mfc="none", label=f"{label}, effective strain")  # fmt: skip
        axes[1].plot(gaps, get("gamma_eff"), color=colour, marker=marker, label=label)
        share = [c / (h + c) if h + c > 0 else math.nan
                 for h, c in zip(get("hydro_rel"), get("contact_rel"), strict=True)]  # fmt: skip
        axes[2].plot(gaps, share, color=colour, marker=marker, label=label)
    axes[0].axhline(1.0, color="0.6", lw=0.8)
    axes[0].set_yscale("log")
    axes[0].set_ylabel("|eta*| / eta_bulk")
    axes[1].set_ylabel("gamma_eff / gamma0")
    top = max([1.0] + [v for series in (rough, smooth) for v in _column(series, "gamma_eff")
                       if math.isfinite(v)])  # fmt: skip
    axes[1].set_ylim(0, 1.1 * top)
    axes[1].axhline(1.0, color="0.6", lw=0.8)
    axes[2].set_ylabel("contact share of |eta*|")
    top_gap = max(max(rough), max(smooth))
    for ax in axes:
        ax.set_xlabel("H / 2a")
        for g in range(2, int(top_gap) + 1):  # n square layers fit (H/2a = n)
            ax.axvline(g, color="0.9", lw=0.8, zorder=0)
    # n close-packed layers (spacing sqrt(2/3) diameters) fit between smooth walls at
    # H/2a = 1 + sqrt(2/3) (n - 1): marked on the viscosity panel
    n_max = int((top_gap - 1) / CLOSE_PACKED_SPACING) + 1
    for n in range(2, n_max + 1):
        axes[0].axvline(
            1 + CLOSE_PACKED_SPACING * (n - 1),
            color="C3",
            lw=0.7,
            ls=":",
            zorder=0,
            label="n close-packed layers fit" if n == 2 else None,
        )
    lo, hi = axes[0].get_ylim()
    axes[0].set_ylim(lo / 6, hi)  # room for the legend under the data
    axes[0].legend(fontsize=6, loc="lower right", ncol=2)
    axes[1].legend(fontsize=7)
    fig.suptitle("phi = 0.52, 16a walls, 10 cycles, last one analysed")
    fig.tight_layout()
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=130)
    plt.close(fig)
    os.replace(tmp, path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    ap.add_argument("--rough", default="results-medium", help="exported particle-wall study")
    ap.add_argument("--smooth", default="results-medium-smooth",
                    help="exported smooth-wall study")  # fmt: skip
    ap.add_argument("--out", default=None, help="figure path (default: SMOOTH/walls_vs_gap.png)")
    args = ap.parse_args(argv)
    rough, smooth = read_series(args.rough), read_series(args.smooth)
    if not smooth:
        raise SystemExit(f"compare_walls: no phi = 0.52 confined rows in {args.smooth}")
    draw(rough, smooth, args.out or os.path.join(args.smooth, "walls_vs_gap.png"))
    print(markdown_table(rough, smooth))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
