"""Runs and solutions, and the result JSON (design.md § Results): written whole or not at all,
read back with schema validation so that `report` and `compare` need no TOML.
"""

from __future__ import annotations

import json
import math
import platform
import sys
from dataclasses import dataclass, field
from datetime import UTC, datetime
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from .atomic import write_text_atomic
from .status import RunStatus

SCHEMA_VERSION = 1


def _clean(x: Any) -> Any:
    """JSON-safe: numpy scalars to Python, non-finite floats to None (never Infinity or NaN)."""
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_clean(v) for v in x]
    if isinstance(x, np.ndarray):
        return _clean(x.tolist())
    if isinstance(x, np.bool_):
        return bool(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, float | np.floating):
        x = float(x)
        return x if math.isfinite(x) else None
    if isinstance(x, complex | np.complexfloating):
        return [_clean(float(x.real)), _clean(float(x.imag))]
    return x


@dataclass
class Solution:
    w: np.ndarray                    # complex, in case.variables order
    real: bool
    residual: float | None
    condition: float | None
    multiplicity: int = 1
    pose: dict[str, Any] | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        d = {"w": [[float(z.real), float(z.imag)] for z in self.w], "real": self.real,
             "residual": self.residual, "condition": self.condition,
             "multiplicity": self.multiplicity, "pose": self.pose}
        if self.extra:
            d["extra"] = self.extra
        return _clean(d)

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> Solution:
        w = np.array([complex(re, im) for re, im in d["w"]])
        return cls(w, bool(d["real"]), d.get("residual"), d.get("condition"),
                   int(d.get("multiplicity", 1)), d.get("pose"), d.get("extra", {}))


@dataclass
class Run:
    solver: str
    label: str
    status: RunStatus            # a plain word is made a RunStatus (ValueError if unknown)
    message: str | None = None
    seed: int | None = None
    options: dict[str, Any] = field(default_factory=dict)
    version: str | None = None
    time_s: float | None = None
    wall_s: float | None = None
    paths: dict[str, int | None] | None = None
    solutions: list[Solution] = field(default_factory=list)
    seed_note: str | None = None
    duplicates: int = 0
    removed: list[dict[str, Any]] = field(default_factory=list)
    info: dict[str, Any] = field(default_factory=dict)
    univariate_degree: int | None = None    # SolveOutput.univariate_degree

    def __post_init__(self) -> None:
        self.status = RunStatus(self.status)

    @property
    def real(self) -> list[Solution]:
        return [s for s in self.solutions if s.real]

    def to_json(self) -> dict[str, Any]:
        d = {"solver": self.solver, "label": self.label, "status": self.status,
             "message": self.message, "seed": self.seed, "seed_note": self.seed_note,
             "options": self.options, "version": self.version, "time_s": self.time_s,
             "wall_s": self.wall_s, "paths": self.paths,
             "solutions": [s.to_json() for s in self.solutions],
             "duplicates": self.duplicates, "removed": self.removed, "info": self.info}
        if self.univariate_degree is not None:
            d["univariate_degree"] = self.univariate_degree
        return _clean(d)

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> Run:
        return cls(d["solver"], d["label"], d["status"], d.get("message"), d.get("seed"),
                   d.get("options", {}), d.get("version"), d.get("time_s"), d.get("wall_s"),
                   d.get("paths"), [Solution.from_json(s) for s in d.get("solutions", [])],
                   d.get("seed_note"), d.get("duplicates", 0), d.get("removed", []),
                   d.get("info", {}), d.get("univariate_degree"))


@dataclass
class ResultFile:
    """One `solve` invocation: the case (with its parsed data) and every run."""

    case: dict[str, Any]
    runs: list[Run]
    meta: dict[str, Any] = field(default_factory=dict)
    verdict: dict[str, Any] | None = None    # rrs3bench.check.verdict.Verdict.to_json(), if judged

    def to_json(self) -> dict[str, Any]:
        d = {"schema": SCHEMA_VERSION, "case": self.case,
             "runs": [r.to_json() for r in self.runs], "meta": self.meta}
        if self.verdict is not None:
            d["verdict"] = self.verdict
        return _clean(d)

    def write(self, path: str | Path) -> None:
        """Write atomically: a temporary file in the same folder, then rename."""
        write_json_atomic(path, self.to_json())

    @classmethod
    def read(cls, path: str | Path) -> ResultFile:
        p = Path(path)
        try:
            data = json.loads(p.read_text(encoding="utf-8"))
        except OSError as exc:
            raise InputError(str(p), None, f"cannot read file: {exc.strerror or exc}") from None
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise InputError(str(p), None, f"not valid JSON: {exc}") from None
        validate(data, str(p))
        return cls(data["case"], [Run.from_json(r) for r in data["runs"]], data.get("meta", {}),
                   data.get("verdict"))

    def run(self, label: str) -> Run | None:
        return next((r for r in self.runs if r.label == label), None)


def case_block(case: Any) -> dict[str, Any]:
    """The `case` block of a result file."""
    return {"name": case.name, "file": case.file, "sha256": case.sha256,
            "variables": list(case.variables), "scale": case.scale, "data": case.data}


def provenance() -> dict[str, Any]:
    from .. import __version__
    return {"created": datetime.now(UTC).isoformat(timespec="seconds"),
            "rrs3bench": __version__, "python": sys.version.split()[0],
            "platform": platform.platform(), "argv": sys.argv[1:]}


def write_json_atomic(path: str | Path, data: Any) -> None:
    """Write JSON whole or not at all (rrs3bench.store.atomic)."""
    write_text_atomic(path, json.dumps(data, indent=1, allow_nan=False) + "\n")


def schema() -> dict[str, Any]:
    text = resources.files("rrs3bench.store.schema").joinpath("result.schema.json").read_text()
    return json.loads(text)


def validate(data: Any, file: str) -> None:
    """Check a result document against the shipped JSON Schema; InputError names the field."""
    import jsonschema

    v = jsonschema.Draft202012Validator(schema())
    err = jsonschema.exceptions.best_match(v.iter_errors(data))
    if err is not None:
        where = ".".join(str(x) for x in err.absolute_path) or "(top level)"
        raise InputError(file, where, f"does not match the result schema: {err.message[:200]}")
