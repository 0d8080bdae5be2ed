"""A study spec: read from TOML, checked against the packaged FMUs' descriptions (every error
names the field it is about), and expanded into samples.

Every parameter value a sample gets is decided here, in the driver, before any sample runs: a
random value from a seed of its own, made from the study's seed, the draw number and the
parameter's name. So the samples do not depend on the engine, the number of workers or the order
in which they finish, and adding a parameter to a spec leaves the draws of the others as they were.
"""

from __future__ import annotations

import difflib
import itertools
import math
import tomllib
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.special import ndtr, ndtri

from .fmus import Fmu, Parameter

DISTRIBUTIONS = ("uniform", "loguniform", "normal")
SECTIONS = {
    "study": {"name", "seed", "samples", "cases"},
    "scenario": {"t_end", "h", "noise"},
    "plant": None,  # parameter names, checked against the FMU
    "controller": None,
    "merit": {"irms_at", "settle_tol"},
}
NOISE_KEYS = ("sigma_x", "sigma_v", "sigma_a")


class SpecError(ValueError):
    """A spec that cannot run; the message starts with the field it is about."""

    def __init__(self, field_path: str, message: str):
        super().__init__(f"{field_path}: {message}")
        self.field = field_path


@dataclass(frozen=True)
class Draw:
    """A Real parameter drawn from a distribution (values already in the parameter's unit)."""

    kind: str  # one of DISTRIBUTIONS
    a: float  # uniform/loguniform: low; normal: mean
    b: float  # uniform/loguniform: high; normal: standard deviation
    low: float = -math.inf  # a normal's truncation
    high: float = math.inf

    def sample(self, rng: np.random.Generator) -> float:
        u = rng.random()
        if self.kind == "uniform":
            return self.a + (self.b - self.a) * u
        if self.kind == "loguniform":
            return math.exp(math.log(self.a) + (math.log(self.b) - math.log(self.a)) * u)
        p_low = ndtr((self.low - self.a) / self.b)
        p_high = ndtr((self.high - self.a) / self.b)
        x = self.a + self.b * float(ndtri(p_low + (p_high - p_low) * u))
        return min(max(x, self.low), self.high)  # the last ulp of ndtri's tails

    def support(self) -> tuple[float, float]:
        if self.kind == "normal":
            return self.low, self.high
        return self.a, self.b


@dataclass
class Study:
    name: str
    seed: int
    draws: int
    cases: list[str]
    t_end: float
    h: float
    noise: dict[str, float] | None
    irms_at: list[float]
    settle_tol: list[float]
    fixed: dict[tuple[str, str], object] = field(default_factory=dict)
    grid: dict[tuple[str, str], list] = field(default_factory=dict)
    random: dict[tuple[str, str], Draw] = field(default_factory=dict)

    @property
    def grid_points(self) -> list[dict[tuple[str, str], object]]:
        keys = list(self.grid)
        return [dict(zip(keys, values)) for values in itertools.product(*self.grid.values())]

    def size(self) -> int:
        return len(self.cases) * len(self.grid_points) * self.draws

    def varied(self) -> list[str]:
        """The column names of the parameters that change from sample to sample."""
        return [f"{t}.{n}" for t, n in [*self.grid, *self.random]]

    def samples(self) -> list[dict]:
        """Every sample, by index: index = (case * grid points + point) * draws + draw."""
        points = self.grid_points
        draws = [self._draw(d) for d in range(self.draws)]
        out = []
        for c, case in enumerate(self.cases):
            for g, point in enumerate(points):
                for d, (drawn, noise_seed) in enumerate(draws):
                    values = {**self.fixed, **point, **drawn}
                    sample = {
                        "index": (c * len(points) + g) * self.draws + d,
                        "case": case,
                        "h": self.h,
                        "t_end": self.t_end,
                        "plant": {n: v for (t, n), v in values.items() if t == "plant"},
                        "controller": {n: v for (t, n), v in values.items() if t == "controller"},
                        "irms_at": self.irms_at,
                        "settle_tol": self.settle_tol,
                    }
                    if self.noise is not None:
                        sample["noise"] = {"seed": noise_seed, **self.noise}
                    out.append((sample, {"draw": d, "point": g}))
        return out

    def _draw(self, d: int) -> tuple[dict, int]:
        drawn = {
            key: draw.sample(_rng(self.seed, d, f"{key[0]}.{key[1]}"))
            for key, draw in self.random.items()
        }
        noise_seed = int(_seed_sequence(self.seed, d, "noise").generate_state(1, np.uint64)[0])
        return drawn, noise_seed


def _seed_sequence(seed: int, draw: int, name: str) -> np.random.SeedSequence:
    return np.random.SeedSequence(seed, spawn_key=(draw, zlib.crc32(name.encode())))


def _rng(seed: int, draw: int, name: str) -> np.random.Generator:
    return np.random.default_rng(_seed_sequence(seed, draw, name))


def load(path: Path, fmus: dict[str, Fmu]) -> Study:
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except tomllib.TOMLDecodeError as e:
        raise SpecError(str(path), f"not valid TOML: {e}") from None
    return parse(data, fmus)


def parse(data: dict, fmus: dict[str, Fmu]) -> Study:
    for section in data:
        if section not in SECTIONS:
            raise SpecError(section, f"unknown section (known: {', '.join(SECTIONS)})")
    for section, keys in SECTIONS.items():
        table = data.get(section, {})
        if not isinstance(table, dict):
            raise SpecError(section, "must be a table")
        for key in table:
            if keys is not None and key not in keys:
                raise SpecError(f"{section}.{key}", f"unknown field (known: {', '.join(sorted(keys))})")
    st, sc, merit = data.get("study", {}), data.get("scenario", {}), data.get("merit", {})
    t_end = _positive(sc, "scenario.t_end", 30.0)
    h = _positive(sc, "scenario.h", 1e-3)
    if abs(t_end / h - round(t_end / h)) > 1e-9 * max(1.0, t_end / h):
        raise SpecError("scenario.h", f"{t_end} s is not a whole number of steps of {h} s")
    study = Study(
        name=_typed(st, "study.name", str, "study"),
        seed=_integer(st, "study.seed", 0, 0),
        draws=_integer(st, "study.samples", 1, 1),
        cases=_cases(st.get("cases", ["V"]), fmus["controller"]),
        t_end=t_end,
        h=h,
        noise=_noise(sc.get("noise")),
        irms_at=_times(merit.get("irms_at", [t_end]), "merit.irms_at", t_end),
        settle_tol=_fractions(merit.get("settle_tol", []), "merit.settle_tol"),
    )
    for table in ("plant", "controller"):
        for name, value in data.get(table, {}).items():
            _parameter_entry(study, table, name, value, fmus[table])
    return study


def _typed(table: dict, path: str, kind, default):
    value = table.get(path.rsplit(".", 1)[1], default)
    if not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
        raise SpecError(path, f"must be a {kind.__name__}, not {value!r}")
    return value


def _integer(table: dict, path: str, default: int, least: int) -> int:
    value = _typed(table, path, int, default)
    if value < least:
        raise SpecError(path, f"must be at least {least}, not {value}")
    return value


def _finite(value, path: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SpecError(path, f"must be a finite number, not {value!r}")
    return float(value)


def _positive(table: dict, path: str, default: float) -> float:
    value = _finite(table.get(path.rsplit(".", 1)[1], default), path)
    if value <= 0:
        raise SpecError(path, f"must be positive, not {value}")
    return value


def _list(value, path: str) -> list:
    if not isinstance(value, list):
        raise SpecError(path, f"must be a list, not {value!r}")
    return value


def _times(value, path: str, t_end: float) -> list[float]:
    times = [_finite(t, f"{path}[{k}]") for k, t in enumerate(_list(value, path))]
    for k, t in enumerate(times):
        if not 0 < t <= t_end:
            raise SpecError(f"{path}[{k}]", f"{t} s is outside the run (0, {t_end}] s")
    return times


def _fractions(value, path: str) -> list[float]:
    tols = [_finite(t, f"{path}[{k}]") for k, t in enumerate(_list(value, path))]
    for k, t in enumerate(tols):
        if not 0 < t < 1:
            raise SpecError(f"{path}[{k}]", f"a relative tolerance must be in (0, 1), not {t}")
    return tols


def _cases(value, controller: Fmu) -> list[str]:
    items = controller.parameters["case"].items
    by_value = {v: n for n, v in items}
    names = {n for n, _ in items}
    cases = []
    for k, c in enumerate(_list(value, "study.cases")):
        path = f"study.cases[{k}]"
        name = by_value.get(c) if isinstance(c, int) and not isinstance(c, bool) else c
        if name not in names:
            raise SpecError(path, f"no case {c!r} (cases: {', '.join(n for n, _ in items)})")
        if name in cases:
            raise SpecError(path, f"case {name} is listed twice")
        cases.append(name)
    if not cases:
        raise SpecError("study.cases", "no case to run")
    return cases


def _noise(value) -> dict[str, float] | None:
    if value is None:
        return None
    if not isinstance(value, dict):
        raise SpecError("scenario.noise", "must be a table of sigma_x, sigma_v, sigma_a")
    for key in value:
        if key not in NOISE_KEYS:
            raise SpecError(f"scenario.noise.{key}", f"unknown field (known: {', '.join(NOISE_KEYS)})")
    noise = {k: _finite(value.get(k, 0.0), f"scenario.noise.{k}") for k in NOISE_KEYS}
    for k, s in noise.items():
        if s < 0:
            raise SpecError(f"scenario.noise.{k}", f"a standard deviation cannot be negative ({s})")
    return noise


def _find(fmu: Fmu, table: str, name: str) -> Parameter:
    path = f"{table}.{name}"
    if name == "case" and table == "controller":
        raise SpecError(path, "the cases are chosen by study.cases")
    if name in fmu.parameters:
        return fmu.parameters[name]
    if name in fmu.others:
        raise SpecError(path, f"is a variable of causality {fmu.others[name]} of {fmu.model_name}, not a parameter")
    near = difflib.get_close_matches(name, fmu.parameters, n=1)
    hint = f" (did you mean {near[0]}?)" if near else ""
    raise SpecError(path, f"{fmu.model_name} has no parameter {name!r}{hint}")


def _parameter_entry(study: Study, table: str, name: str, value, fmu: Fmu) -> None:
    p = _find(fmu, table, name)
    path, key = f"{table}.{name}", (table, name)
    if not isinstance(value, dict):
        study.fixed[key] = _fixed(p, value, path, 1.0)
        return
    allowed = {"grid", "relative", *DISTRIBUTIONS, "low", "high"}
    for k in value:
        if k not in allowed:
            raise SpecError(f"{path}.{k}", f"unknown field (known: {', '.join(sorted(allowed))})")
    kinds = [k for k in ("grid", *DISTRIBUTIONS) if k in value]
    if len(kinds) != 1:
        raise SpecError(path, f"give exactly one of grid, {', '.join(DISTRIBUTIONS)} (got {kinds or 'none'})")
    kind = kinds[0]
    relative = value.get("relative", False)
    if not isinstance(relative, bool):
        raise SpecError(f"{path}.relative", f"must be true or false, not {relative!r}")
    if relative and p.type != "Real":
        raise SpecError(f"{path}.relative", f"only a Real parameter can be relative ({name} is {p.type})")
    scale = p.start if relative else 1.0
    if kind != "normal" and ("low" in value or "high" in value):
        raise SpecError(f"{path}.{'low' if 'low' in value else 'high'}", "only a normal distribution is truncated")
    if kind == "grid":
        values = _list(value["grid"], f"{path}.grid")
        if not values:
            raise SpecError(f"{path}.grid", "an empty grid")
        study.grid[key] = [_fixed(p, v, f"{path}.grid[{k}]", scale) for k, v in enumerate(values)]
        return
    if p.type != "Real":
        raise SpecError(f"{path}.{kind}", f"only a Real parameter can be drawn ({name} is {p.type})")
    study.random[key] = _draw(p, kind, value, path, scale)


def _fixed(p: Parameter, value, path: str, scale: float):
    if p.type == "Boolean":
        if not isinstance(value, bool):
            raise SpecError(path, f"{p.name} is Boolean: true or false, not {value!r}")
        return value
    if p.type == "Enumeration" and isinstance(value, str):
        items = dict(p.items)
        if value not in items:
            raise SpecError(path, f"no item {value!r} of {p.name} (items: {', '.join(items)})")
        value = items[value]
    if p.type in ("Integer", "Enumeration"):
        if isinstance(value, bool) or not isinstance(value, int):
            raise SpecError(path, f"{p.name} is {p.type}: an integer, not {value!r}")
        if p.type == "Enumeration" and value not in dict(map(reversed, p.items)):
            raise SpecError(path, f"{value} is no item of {p.name} ({p.items})")
    else:
        value = _finite(value, path) * scale
    _within(p, value, value, path)
    return value


def _within(p: Parameter, low: float, high: float, path: str) -> None:
    if low < p.min:
        raise SpecError(path, f"can give {low:g}, below the minimum {p.min:g} of {p.name} {p.bounds_text()}")
    if high > p.max:
        raise SpecError(path, f"can give {high:g}, above the maximum {p.max:g} of {p.name} {p.bounds_text()}")


def _draw(p: Parameter, kind: str, value: dict, path: str, scale: float) -> Draw:
    arg = value[kind]
    arg_path = f"{path}.{kind}"
    if not isinstance(arg, list) or len(arg) != 2:
        what = "[mean, std]" if kind == "normal" else "[low, high]"
        raise SpecError(arg_path, f"must be {what}, not {arg!r}")
    a, b = (_finite(x, f"{arg_path}[{k}]") * scale for k, x in enumerate(arg))
    if kind == "normal":
        if b <= 0:
            raise SpecError(f"{arg_path}[1]", f"the standard deviation must be positive, not {b:g}")
        low = _finite(value["low"], f"{path}.low") * scale if "low" in value else -math.inf
        high = _finite(value["high"], f"{path}.high") * scale if "high" in value else math.inf
        if low >= high:
            raise SpecError(f"{path}.low", f"low {low:g} must be below high {high:g}")
        if ndtr((high - a) / b) - ndtr((low - a) / b) < 1e-6:
            raise SpecError(path, f"almost no probability between low {low:g} and high {high:g}")
        draw = Draw(kind, a, b, low, high)
        if low < p.min or high > p.max:
            side = "low" if low < p.min else "high"
            bound = p.min if side == "low" else p.max
            raise SpecError(path, f"a normal draw can fall beyond {p.name}'s bound {bound:g}: give {side} within {p.bounds_text()}")
        return draw
    if a >= b:
        raise SpecError(arg_path, f"low {a:g} must be below high {b:g}")
    if kind == "loguniform" and a <= 0:
        raise SpecError(f"{arg_path}[0]", f"a log-uniform draw needs a positive low, not {a:g}")
    _within(p, a, b, arg_path)
    return Draw(kind, a, b)
