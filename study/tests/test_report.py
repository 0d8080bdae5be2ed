"""The summary of a study's table: counts, means and quantiles per case and figure."""

import math

import numpy as np

from lugre_study import report, spec


def test_summary_counts_failures_and_takes_quantiles_of_the_ok_runs():
    columns = ["index", "case", "draw", "point", "outcome", "message", "irms@30", "max_abs_e"]
    rng = np.random.default_rng(5)
    x = rng.lognormal(size=101)
    rows = [[k, "V", k, 0, "ok", "", float(v), 1.0] for k, v in enumerate(x)]
    rows += [[101, "V", 101, 0, "discard", "controller: doStep at t = 3: Discard", math.nan, math.nan]]
    rows += [[102, "IV", 0, 0, "error", "plant: ...: Error", math.nan, math.nan]]
    rows += [[103, "IV", 1, 0, "ok", "", 0.5, math.nan]]
    entries = {(e["case"], e["figure"]): e for e in report.summary(columns, rows, ["IV", "V"])}
    v = entries[("V", "irms@30")]
    assert (v["runs"], v["discard"], v["error"], v["n"]) == (102, 1, 0, 101)
    assert v["q50"] == float(np.median(x)) and v["mean"] == float(x.mean())
    assert v["q05"] == float(np.quantile(x, 0.05)) and v["max"] == float(x.max())
    iv = entries[("IV", "irms@30")]
    assert (iv["runs"], iv["error"], iv["n"], iv["q50"]) == (2, 1, 1, 0.5)
    assert entries[("IV", "max_abs_e")]["n"] == 0 and "mean" not in entries[("IV", "max_abs_e")]
    study = spec.Study("t", 0, 1, ["V", "IV"], 30.0, 1e-3, None, [30.0], [])
    md = report.markdown(study, list(entries.values()), "irms@30")
    assert md.index("| IV |") < md.index("| V |"), "ranked by the median IRMS"
