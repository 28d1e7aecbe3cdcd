"""Campaign files (`campaigns/*.toml`): parse and validate into a `Campaign`.

Every problem is an InputError naming the file and the dotted field (exit 2 at the CLI), the
same as for case files.
"""

from __future__ import annotations

import difflib
import hashlib
import tomllib
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import InputError
from ..mechanisms import DEFAULT_KIND
from ..model.case import case_from_data, resolve_case_path
from ..solve import registry
from ..solve.runner import SolverSpec, parse_specs
from .fields import Field, base_form, current, kinds_with, parse_field, rules_of

if TYPE_CHECKING:
    import numpy as np

TOP_KEYS = ("name", "description", "case", "solvers", "options", "seeds", "timeout", "chunk",
            "in_process", "grid", "sample", "subset")
SAMPLE_KEYS = ("count", "seed")
DISTRIBUTIONS = ("uniform", "relative", "normal")
SUBSET_KEYS = ("every", "first")
DEFAULT_CHUNK = 500
MAX_POINTS = 10_000_000


@dataclass(frozen=True)
class GridAxis:
    field: Field
    values: tuple[float, ...]


@dataclass(frozen=True)
class Sampled:
    field: Field
    kind: str                    # uniform | relative | normal
    params: tuple[float, ...]    # (low, high) | (fraction,) | (mean, sd)


@dataclass
class Campaign:
    """A validated campaign: the base case, runs to make, and how the points are built."""

    name: str
    description: str
    file: str
    sha256: str
    text: str
    case_file: str
    base: dict[str, Any]           # base-form dict the fields are applied to
    specs: list[SolverSpec]
    seeds: tuple[int, ...]
    timeout: float
    chunk: int
    in_process: tuple[str, ...]
    grid: list[GridAxis] = field(default_factory=list)
    sample: list[Sampled] = field(default_factory=list)
    sample_count: int = 0
    sample_seed: int = 0
    subset: dict[str, tuple[str, int]] = field(default_factory=dict)
    kind: str = DEFAULT_KIND       # the base case's mechanism kind (its field rules)

    @property
    def n_grid(self) -> int:
        n = 1
        for ax in self.grid:
            n *= len(ax.values)
        return n

    @property
    def n_points(self) -> int:
        return self.n_grid * (self.sample_count if self.sample else 1)

    @cached_property
    def fields(self) -> list[Field]:
        return [s.field for s in self.sample] + [a.field for a in self.grid]

    @cached_property
    def field_columns(self) -> list[str]:
        return [c for f in self.fields for c in f.columns]

    def runs_point(self, label: str, point: int) -> bool:
        """Whether label runs on this point ([subset])."""
        rule = self.subset.get(label)
        if rule is None:
            return True
        kind, n = rule
        return point % n == 0 if kind == "every" else point < n

    def runs_points(self, label: str, points: np.ndarray) -> np.ndarray:
        """runs_point of an array of points, as a bool array."""
        import numpy as np

        rule = self.subset.get(label)
        if rule is None:
            return np.ones(len(points), dtype=bool)
        kind, n = rule
        return points % n == 0 if kind == "every" else points < n


def load_campaign(path: str | Path) -> Campaign:
    """Read and validate a campaign file."""
    p = Path(path)
    f = str(p)
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise InputError(f, None, f"cannot read file: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8")
        data = tomllib.loads(text)
    except UnicodeDecodeError:
        raise InputError(f, None, "not a UTF-8 text file") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f, None, f"not valid TOML: {exc}") from None
    return campaign_from_data(data, f, text, hashlib.sha256(raw).hexdigest(), p.parent)


def campaign_from_data(d: Any, f: str, text: str = "", sha256: str = "",
                       where: Path | None = None) -> Campaign:
    def fail(fld: str | None, msg: str) -> InputError:
        return InputError(f, fld, msg)

    if not isinstance(d, dict):
        raise fail(None, "must be a table")
    _known(d, TOP_KEYS, "", fail)
    name = _string(d, "name", fail, required=True)
    description = _string(d, "description", fail) or ""
    case_arg = _string(d, "case", fail, required=True)
    case_path = _case_path(case_arg, where, fail)
    try:
        raw_case = tomllib.loads(Path(case_path).read_text("utf-8"))
        base_case = case_from_data(raw_case, file=str(case_path))
    except InputError as exc:
        raise fail("case", f"base case {case_arg!r} is invalid: {exc}") from None
    except (OSError, tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise fail("case", f"cannot read base case {case_arg!r}: {exc}") from None
    if not base_case.is_mechanism:
        raise fail("case", f"base case {case_arg!r} is not a mechanism case")
    mech = base_case.kind

    solvers = _str_list(d.get("solvers"), "solvers", fail)
    if not solvers:
        raise fail("solvers", "missing or empty: name at least one solver")
    options = _str_list(d.get("options", []), "options", fail)
    known = registry.entries()
    for i, item in enumerate(solvers):
        solver = item.partition("=")[2] if "=" in item else item
        if solver not in known:
            raise fail(f"solvers[{i}]", registry.unknown_solver_message(solver, known))
    try:
        specs = parse_specs(solvers, options, where=f)
    except InputError as exc:
        fld = "options" if exc.field == "--option" else "solvers"
        raise fail(fld, exc.message) from None
    labels = [s.label for s in specs]

    seeds = d.get("seeds", [1])
    if (not isinstance(seeds, list) or not seeds
            or any(isinstance(s, bool) or not isinstance(s, int) or s < 0 for s in seeds)):
        raise fail("seeds", f"must be a non-empty list of non-negative integers, got {seeds!r}")
    if len(set(seeds)) != len(seeds):
        raise fail("seeds", "a seed is listed twice")
    timeout = _number(d.get("timeout", 60), "timeout", fail, positive=True)
    chunk = d.get("chunk", DEFAULT_CHUNK)
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
        raise fail("chunk", f"must be a positive integer (FKPs per task), got {chunk!r}")
    in_process = tuple(_str_list(d.get("in_process", []), "in_process", fail))
    for i, lab in enumerate(in_process):
        if lab not in labels:
            raise fail(f"in_process[{i}]", f"no solver labelled {lab!r} (labels: "
                                           f"{', '.join(labels)})")

    grid_t = _table(d.get("grid", {}), "grid", fail)
    sample_t = _table(d.get("sample", {}), "sample", fail)
    explicit = any((parse_field(k, mech) or _bad_field(k, f"grid.{k}", mech, fail)).explicit
                   for k in grid_t) or any(
        (parse_field(k, mech) or _bad_field(k, f"sample.{k}", mech, fail)).explicit
        for k in sample_t if k not in SAMPLE_KEYS)
    base = base_form(raw_case, base_case.data, explicit)

    grid: list[GridAxis] = []
    for key, spec in grid_t.items():
        fld = parse_field(key, mech)
        if fld.kind == "vector":
            many = fld.rules.shorthand_vectors.get(key, (None,))[0]
            entry = f"{many}_1_x" if many else fld.columns[0]
            raise fail(f"grid.{key}", "a grid takes one value per field: name an entry "
                                      f"such as {entry}")
        _check_present(base, fld, f"grid.{key}", fail)
        grid.append(GridAxis(fld, _grid_values(spec, f"grid.{key}", fail)))

    sample: list[Sampled] = []
    count, sseed = 0, 0
    if sample_t:
        if "count" not in sample_t:
            raise fail("sample.count", "missing key")
        count = sample_t["count"]
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise fail("sample.count", f"must be a positive integer, got {count!r}")
        if "seed" not in sample_t:
            raise fail("sample.seed", "missing key (every random choice is seeded)")
        sseed = sample_t["seed"]
        if isinstance(sseed, bool) or not isinstance(sseed, int) or sseed < 0:
            raise fail("sample.seed", f"must be a non-negative integer, got {sseed!r}")
        for key, spec in sample_t.items():
            if key in SAMPLE_KEYS:
                continue
            fld = parse_field(key, mech)
            if any(a.field.name == key for a in grid):
                raise fail(f"sample.{key}", "also in [grid]")
            _check_present(base, fld, f"sample.{key}", fail)
            sample.append(_distribution(fld, spec, f"sample.{key}", fail))
        if not sample:
            raise fail("sample", "names no field to sample")
    cols = [c for s in sample for c in s.field.columns] + [a.field.name for a in grid]
    if len(set(cols)) != len(cols):
        dup = next(c for c in cols if cols.count(c) > 1)
        raise fail("grid" if dup in grid_t else "sample", f"field {dup!r} is set twice")
    q_units = {c[:2]: c for c in cols if c[:1] == "q" and c[-4:] in ("_deg", "_rad")}
    if len(q_units) != sum(1 for c in cols if c[:1] == "q" and c[-4:] in ("_deg", "_rad")):
        raise fail("grid", "an input is given both in degrees and in radians")

    subset: dict[str, tuple[str, int]] = {}
    for lab, rule in _table(d.get("subset", {}), "subset", fail).items():
        if lab not in labels:
            raise fail(f"subset.{lab}", f"no solver labelled {lab!r} (labels: "
                                        f"{', '.join(labels)})")
        rule = _table(rule, f"subset.{lab}", fail)
        _known(rule, SUBSET_KEYS, f"subset.{lab}", fail)
        if len(rule) != 1:
            raise fail(f"subset.{lab}", "give exactly one of every or first")
        (kind, n), = rule.items()
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise fail(f"subset.{lab}.{kind}", f"must be a positive integer, got {n!r}")
        subset[lab] = (kind, n)

    camp = Campaign(name, description, f, sha256, text, str(case_path), base, specs,
                    tuple(int(s) for s in seeds), timeout, int(chunk), in_process, grid, sample,
                    int(count), int(sseed), subset, mech)
    if camp.n_points > MAX_POINTS:
        raise fail("grid", f"{camp.n_points} points: more than {MAX_POINTS}")
    return camp


# ----------------------------------------------------------------------------- helpers

#: Options of `campaign run` that a campaign file might name as keys by mistake.
RUN_OPTIONS = ("workers", "scheduler", "store")


def _known(d: dict, allowed: tuple[str, ...], prefix: str, fail) -> None:
    """Every key of `d` in `allowed`, else one line: did you mean (when one is close), the
    command-line option it is (workers, scheduler, store) and the valid keys."""
    for key in d:
        if key not in allowed:
            near = difflib.get_close_matches(key, allowed, n=1, cutoff=0.5)
            option = [] if prefix else difflib.get_close_matches(key, RUN_OPTIONS, n=1,
                                                                 cutoff=0.6)
            if near:
                hint = f" (did you mean '{near[0]}'?)"
            elif option:
                hint = (f" ({option[0]!r} is not a key of the file but an option of "
                        f"`rrs3bench campaign run --{option[0]} ...`)")
            else:
                hint = ""
            raise fail(f"{prefix}.{key}" if prefix else key,
                       f"unknown key{hint}; valid keys: {', '.join(allowed)}")


def _string(d: dict, key: str, fail, required: bool = False) -> str | None:
    if key not in d:
        if required:
            raise fail(key, "missing key")
        return None
    v = d[key]
    if not isinstance(v, str) or (required and not v.strip()):
        raise fail(key, f"must be a non-empty string, got {v!r}")
    return v


def _str_list(v: Any, fld: str, fail) -> list[str]:
    if v is None:
        return []
    if not isinstance(v, list) or any(not isinstance(x, str) for x in v):
        raise fail(fld, f"must be a list of strings, got {v!r}")
    return list(v)


def _table(v: Any, fld: str, fail) -> dict:
    if not isinstance(v, dict):
        raise fail(fld, f"must be a table, got {type(v).__name__}")
    return v


def _number(v: Any, fld: str, fail, positive: bool = False) -> float:
    import math

    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise fail(fld, f"must be a finite number, got {v!r}")
    if positive and v <= 0:
        raise fail(fld, f"must be positive, got {v!r}")
    return float(v)


def _case_path(arg: str, where: Path | None, fail) -> Path:
    if where is not None and (where / arg).is_file():
        return where / arg
    try:
        return resolve_case_path(arg)
    except InputError as exc:
        raise fail("case", exc.message) from None


def _bad_field(key: str, fld: str, kind: str, fail):
    fields = rules_of(kind).help
    others = kinds_with(key)
    if others:
        raise fail(fld, f"{key!r} is a field of {' and '.join(others)} campaigns, not of this "
                        f"{kind} base case (a {kind} has: {fields})")
    raise fail(fld, f"unknown field ({fields})")


def _check_present(base: dict, fld: Field, where: str, fail) -> None:
    try:
        if current(base, fld) is None:
            raise KeyError
    except (KeyError, IndexError, TypeError):
        raise fail(where, f"the base case has no {fld.name!r} (symmetric scalars need a base "
                          f"case in symmetric form)") from None


def _grid_values(spec: Any, fld: str, fail) -> tuple[float, ...]:
    import numpy as np

    if isinstance(spec, dict):
        _known(spec, ("values",), fld, fail)
        vals = spec.get("values")
        if not isinstance(vals, list) or not vals:
            raise fail(f"{fld}.values", "must be a non-empty list of numbers")
        return tuple(_number(x, f"{fld}.values[{i}]", fail) for i, x in enumerate(vals))
    if not isinstance(spec, list) or len(spec) != 3:
        raise fail(fld, f"must be [start, stop, count] or {{values = [...]}}, got {spec!r}")
    start = _number(spec[0], f"{fld}[0]", fail)
    stop = _number(spec[1], f"{fld}[1]", fail)
    n = spec[2]
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise fail(f"{fld}[2]", f"count must be a positive integer, got {n!r}")
    if n == 1 and start != stop:
        raise fail(f"{fld}[2]", "count 1 needs start == stop")
    return tuple(float(x) for x in np.linspace(start, stop, n))


def _distribution(fld: Field, spec: Any, where: str, fail) -> Sampled:
    spec = _table(spec, where, fail)
    _known(spec, DISTRIBUTIONS, where, fail)
    if len(spec) != 1:
        raise fail(where, f"give exactly one of {', '.join(DISTRIBUTIONS)}")
    (kind, p), = spec.items()
    if kind == "relative":
        x = _number(p, f"{where}.relative", fail, positive=True)
        if x >= 1:
            raise fail(f"{where}.relative", f"must be below 1, got {x}")
        return Sampled(fld, kind, (x,))
    if not isinstance(p, list) or len(p) != 2:
        raise fail(f"{where}.{kind}", f"must be a list of two numbers, got {p!r}")
    a = _number(p[0], f"{where}.{kind}[0]", fail)
    b = _number(p[1], f"{where}.{kind}[1]", fail)
    if kind == "uniform" and not a < b:
        raise fail(f"{where}.uniform", f"needs low < high, got {p!r}")
    if kind == "normal" and b <= 0:
        raise fail(f"{where}.normal[1]", f"standard deviation must be positive, got {b}")
    return Sampled(fld, kind, (a, b))
