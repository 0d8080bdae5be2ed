"""The spec: refused before anything runs, naming the field; the samples it expands into."""

import math

import numpy as np
import pytest

from lugre_study import spec

BASE = {"study": {"samples": 3, "cases": ["IV", 5]}, "scenario": {"t_end": 2.0, "h": 1e-3}}


def parse(pair, **tables):
    return spec.parse({**BASE, **tables}, pair)


REFUSED = [
    ({"plant": {"sigma00": 1e5}}, "plant.sigma00", "did you mean sigma0"),
    ({"plant": {"x": 1.0}}, "plant.x", "causality output"),
    ({"controller": {"case": 3}}, "controller.case", "study.cases"),
    ({"plant": {"sigma0": {"gamma": [1, 2]}}}, "plant.sigma0.gamma", "unknown field"),
    ({"plant": {"sigma0": {"uniform": [2e5, 1e5]}}}, "plant.sigma0.uniform", "must be below"),
    ({"plant": {"sigma0": {"uniform": [1e5]}}}, "plant.sigma0.uniform", "[low, high]"),
    ({"plant": {"sigma0": {"uniform": [1, 2], "grid": [1]}}}, "plant.sigma0", "exactly one"),
    ({"plant": {"sigma0": {"normal": [1e5, 0.0]}}}, "plant.sigma0.normal[1]", "standard deviation"),
    ({"plant": {"sigma0": {"normal": [1e5, 1e4]}}}, "plant.sigma0", "give low"),
    ({"plant": {"sigma0": {"loguniform": [0.0, 1e5]}}}, "plant.sigma0.loguniform[0]", "positive low"),
    ({"plant": {"sigma0": -1.0}}, "plant.sigma0", "below the minimum 0"),
    ({"plant": {"sigma0": {"uniform": [-0.1, 1.2], "relative": True}}}, "plant.sigma0.uniform", "below the minimum"),
    ({"plant": {"rtol": {"grid": [1e-7, 0.5]}}}, "plant.rtol.grid[1]", "above the maximum 0.01"),
    ({"plant": {"max_substeps": {"uniform": [1, 5]}}}, "plant.max_substeps.uniform", "only a Real"),
    ({"controller": {"Kp": True}}, "controller.Kp", "finite number"),
    ({"controller": {"mass_regressor": "w"}}, "controller.mass_regressor", "no item"),
    ({"plant": {"sigma0": math.nan}}, "plant.sigma0", "finite number"),
    ({"study": {"cases": ["VII"]}}, "study.cases[0]", "no case"),
    ({"study": {"samples": 0}}, "study.samples", "at least 1"),
    ({"scenario": {"t_end": 1.0, "h": 0.3}}, "scenario.h", "whole number of steps"),
    ({"merit": {"irms_at": [5.0]}}, "merit.irms_at[0]", "outside the run"),
    ({"merit": {"irms": [1.0]}}, "merit.irms", "unknown field"),
    ({"sweep": {}}, "sweep", "unknown section"),
]


@pytest.mark.parametrize("tables, field, words", REFUSED, ids=[r[1] for r in REFUSED])
def test_a_bad_spec_is_refused_naming_the_field(pair, tables, field, words):
    with pytest.raises(spec.SpecError) as e:
        parse(pair, **tables)
    assert e.value.field == field
    assert words in str(e.value)


def test_samples_are_laid_out_by_case_grid_point_and_draw(pair):
    s = parse(pair, plant={"Fc": {"uniform": [0.8, 1.2], "relative": True}, "M0": 2.0},
              controller={"k": {"grid": [1.0, 10.0]}, "mass_regressor": "control_input"})
    samples = s.samples()
    assert s.size() == len(samples) == 2 * 2 * 3
    assert [x["index"] for x, _ in samples] == list(range(12))
    for sample, place in samples:
        c, rest = divmod(sample["index"], 6)
        g, d = divmod(rest, 3)
        assert (sample["case"], place["point"], place["draw"]) == (["IV", "V"][c], g, d)
        assert sample["controller"]["k"] == [1.0, 10.0][g]
        assert sample["controller"]["mass_regressor"] == 2  # enumeration item "control_input"
        assert sample["plant"]["M0"] == 2.0
        assert 0.8 <= sample["plant"]["Fc"] <= 1.2  # Table 1's Fc = 1 N
    # Common random numbers: a draw is the same plant for every case and grid point.
    by_draw = {}
    for sample, place in samples:
        by_draw.setdefault(place["draw"], set()).add(sample["plant"]["Fc"])
    assert all(len(v) == 1 for v in by_draw.values()) and len(by_draw) == 3


def test_draws_are_per_parameter_and_per_seed(pair):
    one = parse(pair, plant={"Fc": {"uniform": [0.9, 1.1]}})
    two = parse(pair, plant={"Fc": {"uniform": [0.9, 1.1]}, "Fs": {"uniform": [1.4, 1.6]}})
    fc = lambda s: [x["plant"]["Fc"] for x, _ in s.samples()]
    assert fc(one) == fc(two), "adding a parameter must not change the others' draws"
    other_seed = spec.parse({**BASE, "study": {**BASE["study"], "seed": 1}, "plant": {"Fc": {"uniform": [0.9, 1.1]}}}, pair)
    assert fc(one) != fc(other_seed)


def test_distributions_have_their_law():
    rng = np.random.default_rng(3)
    n = 20000
    u = np.array([spec.Draw("uniform", 2.0, 4.0).sample(rng) for _ in range(n)])
    assert u.min() >= 2 and u.max() <= 4 and abs(u.mean() - 3) < 0.02
    lu = np.array([spec.Draw("loguniform", 1.0, 100.0).sample(rng) for _ in range(n)])
    assert abs(np.median(lu) - 10.0) < 0.5  # the geometric midpoint
    # A normal truncated to [mean, +inf): a half-normal, mean sigma sqrt(2/pi) above the mean.
    tn = np.array([spec.Draw("normal", 5.0, 2.0, 5.0, math.inf).sample(rng) for _ in range(n)])
    assert tn.min() >= 5.0 and abs(tn.mean() - 5.0 - 2.0 * math.sqrt(2 / math.pi)) < 0.03
