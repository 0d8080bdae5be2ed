"""A finished study's results: samples.csv and samples.parquet (one row per sample), summary.csv
(per case and figure: count, mean, quantiles), summary.md, and the figures."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from .spec import Study

QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)
META = ("index", "case", "draw", "point")


def table(study: Study, samples: list[tuple[dict, dict]], rows: dict[int, dict]) -> tuple[list[str], list[list]]:
    """Columns and rows, by sample index: the sample's place, the varied parameters' values,
    the outcome and every figure (NaN where a run has none)."""
    varied = study.varied()
    figures = sorted({f for r in rows.values() for f in r["figures"]})
    columns = [*META, *varied, "outcome", "message", *figures]
    out = []
    for sample, place in samples:
        row = rows[sample["index"]]
        values = [sample["index"], sample["case"], place["draw"], place["point"]]
        for name in varied:
            table_name, param = name.split(".", 1)
            values.append(sample[table_name][param])
        values += [row["outcome"], row["message"]]
        values += [_number(row["figures"].get(f)) for f in figures]
        out.append(values)
    return columns, out


def _number(x) -> float:
    return math.nan if x is None else float(x)


def write_csv(path: Path, columns: list[str], rows: list[list]) -> None:
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(columns)
        # repr: the shortest text that reads back to the same float.
        w.writerows([[repr(v) if isinstance(v, float) else v for v in r] for r in rows])


def write_parquet(path: Path, columns: list[str], rows: list[list]) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    data = {c: [r[k] for r in rows] for k, c in enumerate(columns)}
    pq.write_table(pa.table(data), path)


def summary(columns: list[str], rows: list[list], cases: list[str]) -> list[dict]:
    """Per case and figure of the runs that ended Ok, and per case the count of the others."""
    case_col, outcome_col = columns.index("case"), columns.index("outcome")
    figures = columns[columns.index("message") + 1 :]
    out = []
    for case in cases:
        mine = [r for r in rows if r[case_col] == case]
        ok = [r for r in mine if r[outcome_col] == "ok"]
        failed = {o: sum(r[outcome_col] == o for r in mine) for o in ("discard", "error")}
        for f in figures:
            f_col = columns.index(f)
            x = np.array([r[f_col] for r in ok], dtype=float)
            x = x[np.isfinite(x)]
            entry = {"case": case, "figure": f, "runs": len(mine), **failed, "n": len(x)}
            if len(x):
                entry |= {"mean": float(x.mean()), "std": float(x.std()), "min": float(x.min()), "max": float(x.max())}
                entry |= {f"q{round(q * 100):02d}": float(np.quantile(x, q)) for q in QUANTILES}
            out.append(entry)
    return out


def write_summary(path: Path, entries: list[dict]) -> None:
    keys = ["case", "figure", "runs", "discard", "error", "n", "mean", "std", "min", *(f"q{round(q * 100):02d}" for q in QUANTILES), "max"]
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, keys, restval="")
        w.writeheader()
        w.writerows([{k: repr(v) if isinstance(v, float) else v for k, v in e.items()} for e in entries])


def markdown(study: Study, entries: list[dict], headline: str) -> str:
    """The per-case table of the study's main figures, ranked by the median of `headline`; the
    mass estimate's settling as the share of runs in which it settled and their median time."""
    shown = [headline, "max_abs_e", "M_hat_rel_error_final"]
    settles = sorted({e["figure"] for e in entries if e["figure"].startswith("M_hat_settle@")})
    by = {(e["case"], e["figure"]): e for e in entries}
    ranked = sorted(study.cases, key=lambda c: by.get((c, headline), {}).get("q50", math.inf))
    lines = [
        f"# Study `{study.name}`: {study.size()} samples ({study.draws} draws x {len(study.grid_points)} grid points x {len(study.cases)} cases)",
        "",
        f"Varied: {', '.join(study.varied()) or 'nothing'}; {study.t_end:g} s at h = {study.h:g} s; seed {study.seed}.",
        "",
        "| case | runs | discard | error | "
        + " | ".join([*(f"{f} median [q05, q95]" for f in shown), *(f"{f}: settled, median [s]" for f in settles)])
        + " |",
        "|---|---|---|---|" + "---|" * (len(shown) + len(settles)),
    ]
    for case in ranked:
        first = by.get((case, headline), {"runs": 0, "discard": 0, "error": 0})
        cells = []
        for f in shown:
            e = by.get((case, f), {})
            cells.append(f"{e['q50']:.4g} [{e['q05']:.4g}, {e['q95']:.4g}]" if "q50" in e else "-")
        for f in settles:
            e = by.get((case, f), {"n": 0})
            median = f", {e['q50']:.3g}" if "q50" in e else ""
            cells.append(f"{e['n']}/{first['runs']}{median}")
        lines.append(f"| {case} | {first['runs']} | {first['discard']} | {first['error']} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def plots(out: Path, study: Study, columns: list[str], rows: list[list], headline: str) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    case_col, outcome_col, y_col = columns.index("case"), columns.index("outcome"), columns.index(headline)
    ok = [r for r in rows if r[outcome_col] == "ok" and math.isfinite(r[y_col])]
    written = []

    fig, ax = plt.subplots(figsize=(7, 4))
    data = [[r[y_col] for r in ok if r[case_col] == c] for c in study.cases]
    present = [(c, d) for c, d in zip(study.cases, data) if d]
    if present:
        ax.boxplot([d for _, d in present], tick_labels=[c for c, _ in present], whis=(5, 95), showfliers=True)
        ax.set_yscale("log")
    ax.set_xlabel("case")
    ax.set_ylabel(f"{headline} [m]")
    ax.set_title(f"{study.name}: distribution of {headline} per case (whiskers 5-95 %)")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    written.append(out / "irms_distribution.png")
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)

    varied = study.varied()
    if varied:
        n = len(varied)
        cols = min(n, 3)
        fig, axes = plt.subplots((n + cols - 1) // cols, cols, figsize=(4.5 * cols, 3.4 * ((n + cols - 1) // cols)), squeeze=False)
        for ax, name in zip(axes.flat, varied):
            x_col = columns.index(name)
            for case in study.cases:
                pts = [(r[x_col], r[y_col]) for r in ok if r[case_col] == case]
                if pts:
                    ax.scatter(*zip(*pts), s=6, alpha=0.6, label=case)
            ax.set_yscale("log")
            ax.set_xlabel(name)
            ax.set_ylabel(headline)
            ax.grid(True, which="both", alpha=0.3)
        for ax in list(axes.flat)[n:]:
            ax.set_visible(False)
        axes.flat[0].legend(title="case", markerscale=2)
        fig.suptitle(f"{study.name}: {headline} against each varied parameter")
        fig.tight_layout()
        written.append(out / "irms_vs_parameters.png")
        fig.savefig(written[-1], dpi=110)
        plt.close(fig)
    return written
