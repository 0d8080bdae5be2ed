"""What a study may set: the parameters of the two packaged FMUs, read from their own
modelDescription.xml (names, types, start values, bounds, enumeration items)."""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

from fmpy import read_model_description

# The archives a study runs, by the table name a spec uses for their parameters.
ARCHIVES = {"plant": "LuGreMover.fmu", "controller": "AdaptiveController.fmu"}


@dataclass(frozen=True)
class Parameter:
    name: str
    type: str  # "Real", "Integer", "Boolean" or "Enumeration"
    start: float | int | bool
    min: float
    max: float
    items: tuple[tuple[str, int], ...] = ()  # an enumeration's (name, value) pairs

    def bounds_text(self) -> str:
        return f"[{self.min:g}, {self.max:g}]"


def _number(text: str | None, default: float) -> float:
    return default if text is None else float(text)


def _parameter(v) -> Parameter:
    if v.type == "Boolean":
        start = str(v.start).lower() in ("true", "1")
        return Parameter(v.name, v.type, start, 0, 1)
    items = ()
    if v.type == "Enumeration":
        items = tuple((i.name, int(i.value)) for i in v.declaredType.items)
    if v.type in ("Integer", "Enumeration"):
        lo = _number(v.min, min((val for _, val in items), default=-(2**31)))
        hi = _number(v.max, max((val for _, val in items), default=2**31 - 1))
        return Parameter(v.name, v.type, int(v.start), lo, hi, items)
    return Parameter(v.name, v.type, float(v.start), _number(v.min, -math.inf), _number(v.max, math.inf))


@dataclass(frozen=True)
class Fmu:
    """One packaged FMU: its parameters and the other variables (to say why they can't be set)."""

    path: Path
    model_name: str
    parameters: dict[str, Parameter]
    others: dict[str, str]  # name -> causality, for variables that are not parameters
    sha256: str


def load(path: Path) -> Fmu:
    md = read_model_description(str(path))
    parameters, others = {}, {}
    for v in md.modelVariables:
        if v.causality == "parameter" and v.variability in ("fixed", "tunable"):
            parameters[v.name] = _parameter(v)
        else:
            others[v.name] = v.causality
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    return Fmu(path, md.modelName, parameters, others, digest)


def load_pair(fmu_dir: Path) -> dict[str, Fmu]:
    """Both FMUs of the loop from `fmu_dir`, by their table name in a spec."""
    fmus = {}
    for table, archive in ARCHIVES.items():
        path = fmu_dir / archive
        if not path.is_file():
            raise FileNotFoundError(f"{path}: no such FMU (package them first: lugre-servo package)")
        fmus[table] = load(path)
    return fmus
