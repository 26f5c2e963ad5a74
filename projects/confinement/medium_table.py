"""The point-by-point table of results-medium/README.md, from an exported results.csv.

Prints the phi = 0.52 monodisperse series as a Markdown table (one column per gap):
|eta*|/eta_bulk with the imposed and with the effective strain (the standard error of
the replicas where there are two), gamma_eff/gamma0, the hydrodynamic and contact
parts, xi, the bridge count, and the Stokesian-dynamics viscosities where they exist;
then the correlation coefficient R of |eta*|/eta_bulk with xi.

Usage (from this folder):  python medium_table.py [results-medium/results.csv]
"""

from __future__ import annotations

import csv
import math
import sys


def _num(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def _cell(value, err=math.nan, digits=3):
    if not math.isfinite(value):
        return "-"
    text = f"{value:.{digits}g}"
    return f"{text} +- {err:.2g}" if math.isfinite(err) and err > 0 else text


def rows_of(path):
    with open(path, newline="", encoding="utf-8") as fh:
        rows = [r for r in csv.DictReader(fh) if r["phi"] == "0.52" and r["r"] == "0"]
    return sorted((r for r in rows if r["gap"]), key=lambda r: _num(r["gap"]))


def _sd_cell(r) -> str:
    sd, frozen, lr = (_num(r[k]) for k in ("sd_eta", "sd_eta_lr_frozen", "lr_hydro"))
    return "-" if not math.isfinite(sd) else f"{sd:.1f} / {frozen:.1f} / {lr:.1f}"


def table(rows) -> str:
    gaps = [f"{_num(r['gap']):g}" for r in rows]
    out = ["| H/2a | " + " | ".join(gaps) + " |", "|---" * (len(gaps) + 1) + "|"]
    spec = [
        ("\\|eta*\\|/eta_bulk (imposed strain)",
         lambda r: _cell(_num(r["eta_rel"]), _num(r["eta_rel_err"]))),
        ("\\|eta*\\|/eta_bulk (effective strain)",
         lambda r: _cell(_num(r["eta_eff_rel"]), _num(r["eta_eff_rel_err"]))),
        ("gamma_eff / gamma0", lambda r: _cell(_num(r["gamma_eff"]))),
        ("hydrodynamic / contact part (over eta_bulk, imposed)",
         lambda r: f"{_cell(_num(r['hydro_rel']))} / {_cell(_num(r['contact_rel']), digits=2)}"),
        ("xi (pooled, last 10 frames)", lambda r: f"{_num(r['xi']):.2f}"),
        ("bridges per frame", lambda r: f"{_num(r['n_bridges']):.1f}"),
        ("SD / frozen LR / LR hydrodynamic, over eta_f", _sd_cell),
    ]  # fmt: skip
    for label, fn in spec:
        out.append(f"| {label} | " + " | ".join(fn(r) for r in rows) + " |")
    return "\n".join(out)


def correlation(rows, key="eta_rel") -> tuple[float, int]:
    pts = [(_num(r["xi"]), _num(r[key])) for r in rows]
    pts = [(x, y) for x, y in pts if math.isfinite(x) and math.isfinite(y)]
    n = len(pts)
    if n < 3:
        return math.nan, n
    mx, my = sum(x for x, _ in pts) / n, sum(y for _, y in pts) / n
    sxy = sum((x - mx) * (y - my) for x, y in pts)
    sxx = sum((x - mx) ** 2 for x, _ in pts)
    syy = sum((y - my) ** 2 for _, y in pts)
    return (sxy / math.sqrt(sxx * syy) if sxx > 0 and syy > 0 else math.nan), n


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    rows = rows_of(argv[0] if argv else "results-medium/results.csv")
    print(table(rows))
    r_imp, n = correlation(rows)
    r_eff, _ = correlation(rows, "eta_eff_rel")
    print(f"\nR(|eta*|/eta_bulk, xi) = {r_imp:.2f} (imposed strain), {r_eff:.2f} (effective) "
          f"over {n} gaps")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
