"""Load and validate a case (TOML file, or the `case.data` block of a results JSON) into a `Case`.

Two kinds of case: a 3-RRS mechanism (explicit geometry or the symmetric shorthand, expanded to
the explicit form on load) and a generic polynomial system (`[system]`). Every problem is reported
as an `InputError` naming the file and the dotted field, so the CLI can print one line and exit 2.
"""

from __future__ import annotations

import difflib
import hashlib
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InputError

#: Repository folder of the shipped cases (CASE arguments that are not paths are looked up here).
CASES_DIR = Path(__file__).resolve().parent.parent / "cases"

TOP_KEYS = ("name", "description", "source", "length_unit", "geometry", "inputs", "published",
            "expected", "system")
EXPLICIT_KEYS = ("base_points", "joint_axes", "lower_links", "upper_links", "platform_sides")
SYMMETRIC_KEYS = ("base_circumradius", "base_side", "platform_side", "platform_circumradius",
                  "lower_link", "upper_link", "leg_azimuths_deg")
INPUT_KEYS = ("q_deg", "q_rad")
EXPECTED_KEYS = ("solutions", "real", "source")
SYSTEM_KEYS = ("variables", "equations", "report_variable")
MECHANISM_VARIABLES = tuple(f"w{i}" for i in range(1, 10))
K = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class Mechanism:
    """A 3-RRS geometry in explicit form plus its inputs; arrays are float64, axes unit length."""

    base_points: np.ndarray      # (3, 3): A1, A2, A3
    joint_axes: np.ndarray       # (3, 3): u1..u3, unit
    lower_links: np.ndarray      # (3,): l1_i
    upper_links: np.ndarray      # (3,): l2_i
    platform_sides: np.ndarray   # (3,): s12, s23, s31
    q_rad: np.ndarray            # (3,)

    @property
    def scale(self) -> float:
        """The case's length scale: the largest link, platform side or base side."""
        a = self.base_points
        base_sides = [np.linalg.norm(a[i] - a[(i + 1) % 3]) for i in range(3)]
        return float(max(*self.lower_links, *self.upper_links, *self.platform_sides, *base_sides))

    def with_inputs(self, q_rad: Any) -> Mechanism:
        """The same geometry at other inputs (for sweeps and round trips)."""
        q = np.asarray(q_rad, dtype=float).reshape(3)
        return Mechanism(self.base_points, self.joint_axes, self.lower_links, self.upper_links,
                         self.platform_sides, q)


@dataclass(frozen=True)
class GenericSystem:
    """A polynomial system given as text: variable names and equations (SymPy syntax, ^ allowed)."""

    variables: tuple[str, ...]
    equations: tuple[str, ...]
    report_variable: str | None = None     # the coordinate of the report's Table 3 and figure


@dataclass(frozen=True)
class Case:
    """One validated case. `data` is its canonical JSON form (explicit geometry, q in radians)."""

    name: str
    description: str
    source: str | None
    length_unit: str
    file: str
    sha256: str | None
    mechanism: Mechanism | None = None
    system: GenericSystem | None = None
    published: dict[str, Any] | None = None
    expected: dict[str, Any] | None = None
    data: dict[str, Any] = field(default_factory=dict, compare=False)

    @property
    def is_mechanism(self) -> bool:
        return self.mechanism is not None

    @property
    def variables(self) -> tuple[str, ...]:
        return MECHANISM_VARIABLES if self.mechanism is not None else self.system.variables

    @property
    def report_variable(self) -> str:
        """The coordinate the report tabulates and plots: w9 (the source paper's Table 4), or
        the generic system's `report_variable` (default: its last variable)."""
        if self.mechanism is not None:
            return MECHANISM_VARIABLES[-1]
        return self.system.report_variable or self.system.variables[-1]

    @property
    def scale(self) -> float:
        """Length scale for residuals and distances (1 for a generic system)."""
        return self.mechanism.scale if self.mechanism is not None else 1.0


# ----------------------------------------------------------------------------- locating files

def resolve_case_path(arg: str | Path) -> Path:
    """CASE on the command line: an existing path, or the name of a file under cases/."""
    p = Path(arg)
    if p.is_file():
        return p
    if p.is_dir():
        raise InputError(str(arg), None, "is a folder, not a case file (give a .toml file "
                         "or the name of a shipped case)")
    for base in (CASES_DIR, Path.cwd() / "cases"):
        for cand in (base / f"{arg}.toml", base / str(arg)):
            if cand.is_file():
                return _short(cand)
        hits = sorted(base.glob(f"**/{arg}.toml")) if base.is_dir() else []
        if hits:
            return _short(hits[0])
    known = sorted(q.stem for q in CASES_DIR.glob("**/*.toml")) if CASES_DIR.is_dir() else []
    hint = difflib.get_close_matches(str(arg), known, n=1)
    extra = f" (did you mean '{hint[0]}'?)" if hint else ""
    raise InputError(str(arg), None, f"no such case file or shipped case name{extra}")


def _short(p: Path) -> Path:
    """A shipped case's path relative to the working directory when it lies below it (so that
    result files and reports do not carry this machine's absolute paths)."""
    try:
        return p.resolve().relative_to(Path.cwd().resolve())
    except ValueError:
        return p


def load_case(arg: str | Path) -> Case:
    """Read a case file (a path or a shipped name) and validate it: TOML, or a PHCpack file
    (any other file whose first non-blank line is one or two integers; rrs3bench.phcfile)."""
    path = resolve_case_path(arg)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise InputError(str(path), None, f"cannot read file: {exc.strerror or exc}") from None
    from .phcfile import looks_like_phc
    if looks_like_phc(path):
        return load_phc_case(path, raw)
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise InputError(str(path), None, "not a UTF-8 text file") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(str(path), None, f"not valid TOML: {exc}") from None
    if not data:
        raise InputError(str(path), None, "the file is empty: a case needs `name` and "
                         "[geometry] + [inputs] (a mechanism) or [system] (see README, Case files)")
    return case_from_data(data, file=str(path), sha256=hashlib.sha256(raw).hexdigest())


def load_phc_case(path: Path, raw: bytes | None = None) -> Case:
    """A PHCpack file as a case named after the file (rrs3bench.phccase)."""
    from .phccase import case_data
    from .phcfile import read_phc

    raw = path.read_bytes() if raw is None else raw
    pf = read_phc(path, str(path))
    data = case_data(pf, path.name, f"PHCpack file {path.name}")
    return case_from_data(data, file=str(path), sha256=hashlib.sha256(raw).hexdigest())


def list_cases() -> list[Path]:
    """Every shipped case file."""
    return sorted(CASES_DIR.glob("**/*.toml"))


# ----------------------------------------------------------------------------- validation helpers

class _V:
    """Validation context: the file label, so every error names it."""

    def __init__(self, file: str) -> None:
        self.file = file

    def fail(self, fld: str | None, msg: str) -> InputError:
        return InputError(self.file, fld, msg)

    def table(self, d: Any, fld: str) -> dict[str, Any]:
        if not isinstance(d, dict):
            raise self.fail(fld, f"must be a table, got {_typename(d)}")
        return d

    def known_keys(self, d: dict[str, Any], allowed: tuple[str, ...], prefix: str) -> None:
        for key in d:
            if key not in allowed:
                near = difflib.get_close_matches(key, allowed, n=1, cutoff=0.5)
                hint = f" (did you mean '{near[0]}'?)" if near else ""
                raise self.fail(_join(prefix, key), f"unknown key{hint}")

    def require(self, d: dict[str, Any], key: str, prefix: str) -> Any:
        if key not in d:
            raise self.fail(_join(prefix, key), "missing key")
        return d[key]

    def string(self, v: Any, fld: str) -> str:
        if not isinstance(v, str):
            raise self.fail(fld, f"must be a string, got {_typename(v)}")
        return v

    def number(self, v: Any, fld: str, positive: bool = False) -> float:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise self.fail(fld, f"must be a number, got {_typename(v)}")
        x = float(v)
        if not math.isfinite(x):
            raise self.fail(fld, f"must be finite, got {v}")
        if positive and x <= 0:
            raise self.fail(fld, f"must be positive, got {v}")
        return x

    def integer(self, v: Any, fld: str) -> int:
        if isinstance(v, bool) or not isinstance(v, int) or v < 0:
            raise self.fail(fld, f"must be a non-negative integer, got {v!r}")
        return int(v)

    def vector(self, v: Any, fld: str, n: int, positive: bool = False) -> np.ndarray:
        if not isinstance(v, list) or len(v) != n:
            got = f"{len(v)} entries" if isinstance(v, list) else _typename(v)
            raise self.fail(fld, f"must be a list of {n} numbers, got {got}")
        return np.array([self.number(x, f"{fld}[{i}]", positive) for i, x in enumerate(v)])

    def matrix3(self, v: Any, fld: str) -> np.ndarray:
        if not isinstance(v, list) or len(v) != 3:
            got = f"{len(v)} entries" if isinstance(v, list) else _typename(v)
            raise self.fail(fld, f"must be a list of 3 points [x, y, z], got {got}")
        return np.array([self.vector(row, f"{fld}[{i}]", 3) for i, row in enumerate(v)])


def _join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


def _typename(v: Any) -> str:
    return {dict: "a table", list: "a list", str: "a string", bool: "a boolean"}.get(
        type(v), type(v).__name__)


# ----------------------------------------------------------------------------- the case itself

def case_from_data(data: Any, file: str, sha256: str | None = None) -> Case:
    """Validate a parsed case (TOML or the JSON `case.data`) and build the `Case`."""
    v = _V(file)
    d = v.table(data, "")
    v.known_keys(d, TOP_KEYS, "")
    name = v.string(v.require(d, "name", ""), "name")
    if not name.strip():
        raise v.fail("name", "must not be empty")
    description = v.string(d.get("description", ""), "description")
    source = v.string(d["source"], "source") if "source" in d else None
    unit = v.string(d.get("length_unit", "m"), "length_unit")
    expected = _expected(v, d["expected"]) if "expected" in d else None

    if "system" in d:
        for key in ("geometry", "inputs"):
            if key in d:
                raise v.fail(key, "a [system] case takes no mechanism keys")
        system = _system(v, d["system"])
        published = (published_generic(v, d["published"], len(system.variables))
                     if "published" in d else None)
        canon = {"name": name, "description": description, "length_unit": unit,
                 "system": {"variables": list(system.variables),
                            "equations": list(system.equations)}}
        if system.report_variable is not None:
            canon["system"]["report_variable"] = system.report_variable
        if source is not None:
            canon["source"] = source
        if published is not None:
            canon["published"] = published
        if expected is not None:
            canon["expected"] = expected
        return Case(name, description, source, unit, file, sha256, system=system,
                    published=published, expected=expected, data=canon)

    geometry = v.table(v.require(d, "geometry", ""), "geometry")
    inputs = v.table(v.require(d, "inputs", ""), "inputs")
    mech = _mechanism(v, geometry, inputs)
    published = _published(v, d["published"]) if "published" in d else None
    canon = {"name": name, "description": description, "length_unit": unit,
             "geometry": {"base_points": mech.base_points.tolist(),
                          "joint_axes": mech.joint_axes.tolist(),
                          "lower_links": mech.lower_links.tolist(),
                          "upper_links": mech.upper_links.tolist(),
                          "platform_sides": mech.platform_sides.tolist()},
             "inputs": {"q_rad": mech.q_rad.tolist()}}
    if source is not None:
        canon["source"] = source
    if published is not None:
        canon["published"] = published
    if expected is not None:
        canon["expected"] = expected
    return Case(name, description, source, unit, file, sha256, mechanism=mech,
                published=published, expected=expected, data=canon)


def mechanism_case(mech: Mechanism, name: str, description: str = "",
                   expected: dict[str, Any] | None = None) -> Case:
    """A Case built in code (random geometries in tests and benchmarks), validated like a file."""
    data: dict[str, Any] = {
        "name": name, "description": description,
        "geometry": {"base_points": np.asarray(mech.base_points).tolist(),
                     "joint_axes": np.asarray(mech.joint_axes).tolist(),
                     "lower_links": np.asarray(mech.lower_links).tolist(),
                     "upper_links": np.asarray(mech.upper_links).tolist(),
                     "platform_sides": np.asarray(mech.platform_sides).tolist()},
        "inputs": {"q_rad": np.asarray(mech.q_rad).tolist()}}
    if expected:
        data["expected"] = expected
    return case_from_data(data, file=f"<{name}>")


def _mechanism(v: _V, g: dict[str, Any], inputs: dict[str, Any]) -> Mechanism:
    explicit = [k for k in g if k in EXPLICIT_KEYS]
    symmetric = [k for k in g if k in SYMMETRIC_KEYS]
    v.known_keys(g, EXPLICIT_KEYS + SYMMETRIC_KEYS, "geometry")
    if explicit and symmetric:
        raise v.fail(f"geometry.{symmetric[0]}",
                     f"symmetric shorthand mixed with the explicit form (geometry.{explicit[0]})")
    if symmetric:
        a, u, l1, l2, s = _symmetric(v, g)
    else:
        a = v.matrix3(v.require(g, "base_points", "geometry"), "geometry.base_points")
        u = v.matrix3(v.require(g, "joint_axes", "geometry"), "geometry.joint_axes")
        l1 = v.vector(v.require(g, "lower_links", "geometry"), "geometry.lower_links", 3, True)
        l2 = v.vector(v.require(g, "upper_links", "geometry"), "geometry.upper_links", 3, True)
        s = v.vector(v.require(g, "platform_sides", "geometry"), "geometry.platform_sides", 3, True)
    for i in range(3):
        n = np.linalg.norm(u[i])
        fld = f"geometry.joint_axes[{i}]"
        if n == 0 or not np.isfinite(n):
            raise v.fail(fld, "axis has zero length")
        u[i] = u[i] / n
        if np.linalg.norm(np.cross(u[i], K)) < 1e-9:
            raise v.fail(fld, "axis is parallel to k = (0, 0, 1); the limb plane would be level")
    for x, y, z in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        if s[x] >= s[y] + s[z]:
            raise v.fail("geometry.platform_sides",
                         f"sides {s.tolist()} break the triangle inequality "
                         f"(side {x + 1} >= sum of the other two)")
    v.known_keys(inputs, INPUT_KEYS, "inputs")
    has = [k for k in INPUT_KEYS if k in inputs]
    if len(has) != 1:
        raise v.fail("inputs", "give exactly one of q_deg or q_rad"
                     + (" (both given)" if has else " (neither given)"))
    q = v.vector(inputs[has[0]], f"inputs.{has[0]}", 3)
    if has[0] == "q_deg":
        q = np.deg2rad(q)
    return Mechanism(a, u, l1, l2, s, q)


def _symmetric(v: _V, g: dict[str, Any]):
    def one_of(a: str, b: str) -> tuple[str, float]:
        if a in g and b in g:
            raise v.fail(f"geometry.{b}", f"give only one of {a} and {b}")
        if a not in g and b not in g:
            raise v.fail(f"geometry.{a}", f"missing key (or give {b})")
        key = a if a in g else b
        return key, v.number(g[key], f"geometry.{key}", positive=True)

    kb, rb = one_of("base_circumradius", "base_side")
    kp, sp_ = one_of("platform_side", "platform_circumradius")
    radius = rb if kb == "base_circumradius" else rb / math.sqrt(3.0)
    side = sp_ if kp == "platform_side" else sp_ * math.sqrt(3.0)
    l1 = v.number(v.require(g, "lower_link", "geometry"), "geometry.lower_link", positive=True)
    l2 = v.number(v.require(g, "upper_link", "geometry"), "geometry.upper_link", positive=True)
    phis = v.vector(g.get("leg_azimuths_deg", [90.0, 210.0, 330.0]), "geometry.leg_azimuths_deg", 3)
    ph = np.deg2rad(phis)
    cos, sin = _snap(np.cos(ph)), _snap(np.sin(ph))
    a = np.stack([radius * cos, radius * sin, np.zeros(3)], axis=1)
    u = np.stack([-sin, cos, np.zeros(3)], axis=1)
    return a, u, np.full(3, l1), np.full(3, l2), np.full(3, side)


def _snap(x: np.ndarray) -> np.ndarray:
    """Round-off of cos/sin at multiples of 90° (6e-17 for cos 90°) set to exact 0."""
    return np.where(np.abs(x) < 1e-15, 0.0, x)


def _expected(v: _V, e: Any) -> dict[str, Any]:
    e = v.table(e, "expected")
    v.known_keys(e, EXPECTED_KEYS, "expected")
    out: dict[str, Any] = {}
    if "solutions" in e:
        out["solutions"] = v.integer(e["solutions"], "expected.solutions")
    if "real" in e:
        out["real"] = v.integer(e["real"], "expected.real")
        if "solutions" in out and out["real"] > out["solutions"]:
            raise v.fail("expected.real", "more real solutions than solutions")
    if "source" in e:
        out["source"] = v.string(e["source"], "expected.source")
    return out


def _published(v: _V, p: Any) -> dict[str, Any]:
    p = v.table(p, "published")
    out: dict[str, Any] = {}
    for key, val in p.items():
        fld = f"published.{key}"
        if key == "source":
            out["source"] = v.string(val, fld)
        elif key == "solutions":
            if not isinstance(val, list):
                raise v.fail(fld, "must be a list of [w1, ..., w9] lists")
            out["solutions"] = [v.vector(r, f"{fld}[{i}]", 9).tolist() for i, r in enumerate(val)]
        elif key == "poses":
            if not isinstance(val, list):
                raise v.fail(fld, "must be a list of [Cx, Cy, Cz, angle1, angle2] lists")
            out["poses"] = [v.vector(r, f"{fld}[{i}]", 5).tolist() for i, r in enumerate(val)]
        elif key in MECHANISM_VARIABLES:
            cols = v.table(val, fld)
            out[key] = {}
            for tool, col in cols.items():
                if not isinstance(col, list):
                    raise v.fail(f"{fld}.{tool}", "must be a list of numbers")
                out[key][tool] = [v.number(x, f"{fld}.{tool}[{i}]") for i, x in enumerate(col)]
        else:
            allowed = ("source", "solutions", "poses") + MECHANISM_VARIABLES
            near = difflib.get_close_matches(key, allowed, n=1, cutoff=0.5)
            hint = f" (did you mean '{near[0]}'?)" if near else ""
            raise v.fail(fld, f"unknown key{hint}")
    return out


GENERIC_PUBLISHED_KEYS = ("source", "note", "generating", "solutions", "rco", "counts")
COUNT_KEYS = ("n", "D", "bz", "bs", "mv", "sols", "note")


def published_generic(v: _V, p: Any, n: int) -> dict[str, Any]:
    """`[published]` of a generic system: `solutions = [[[re, im], ...], ...]` (n pairs each, in
    the case's variable order), optional `rco` (one inverse condition number per solution, as
    the source prints it), `generating = true` when the listed solutions are only generators
    (the rest follow by a symmetry), `source`, `note`, and `[published.counts]` with n, D, bz,
    bs, mv, sols (integers as the source prints them) and a `note`."""
    p = v.table(p, "published")
    v.known_keys(p, GENERIC_PUBLISHED_KEYS, "published")
    out: dict[str, Any] = {}
    for key in ("source", "note"):
        if key in p:
            out[key] = v.string(p[key], f"published.{key}")
    if "generating" in p:
        if not isinstance(p["generating"], bool):
            raise v.fail("published.generating", f"must be true or false, got "
                                                 f"{_typename(p['generating'])}")
        out["generating"] = p["generating"]
    if "solutions" in p:
        sols = p["solutions"]
        if not isinstance(sols, list):
            raise v.fail("published.solutions", "must be a list of solutions, each a list of "
                                                f"{n} [re, im] pairs")
        out["solutions"] = []
        for i, sol in enumerate(sols):
            fld = f"published.solutions[{i}]"
            if not isinstance(sol, list) or len(sol) != n:
                got = f"{len(sol)} entries" if isinstance(sol, list) else _typename(sol)
                raise v.fail(fld, f"must be a list of {n} [re, im] pairs (one per variable), "
                                  f"got {got}")
            out["solutions"].append([v.vector(c, f"{fld}[{j}]", 2).tolist()
                                     for j, c in enumerate(sol)])
    if "rco" in p:
        rco = p["rco"]
        m = len(out.get("solutions", []))
        if not isinstance(rco, list) or len(rco) != m:
            raise v.fail("published.rco", f"must be a list of {m} numbers (one per published "
                                          f"solution)")
        out["rco"] = [v.number(x, f"published.rco[{i}]") for i, x in enumerate(rco)]
    if "counts" in p:
        c = v.table(p["counts"], "published.counts")
        v.known_keys(c, COUNT_KEYS, "published.counts")
        out["counts"] = {k: (v.string(c[k], f"published.counts.{k}") if k == "note"
                             else v.integer(c[k], f"published.counts.{k}"))
                         for k in COUNT_KEYS if k in c}
        if "n" in out["counts"] and out["counts"]["n"] != n:
            raise v.fail("published.counts.n", f"is {out['counts']['n']}, the system has {n} "
                                               f"variables")
    return out




def _n(k: int, noun: str) -> str:
    return f"{k} {noun}" + ("" if k == 1 else "s")


def _system(v: _V, s: Any) -> GenericSystem:
    s = v.table(s, "system")
    v.known_keys(s, SYSTEM_KEYS, "system")
    names = v.require(s, "variables", "system")
    eqs = v.require(s, "equations", "system")
    if not isinstance(names, list) or not names:
        raise v.fail("system.variables", "must be a non-empty list of names")
    for i, n in enumerate(names):
        if not isinstance(n, str) or not n.isidentifier():
            raise v.fail(f"system.variables[{i}]", f"not a valid variable name: {n!r}")
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise v.fail("system.variables", f"variable {dup!r} listed twice")
    if not isinstance(eqs, list) or not eqs:
        raise v.fail("system.equations", "must be a non-empty list of strings")
    for i, e in enumerate(eqs):
        v.string(e, f"system.equations[{i}]")
    if len(eqs) != len(names):
        raise v.fail("system.equations",
                     f"{_n(len(eqs), 'equation')} in {_n(len(names), 'variable')}: "
                     "only square systems")
    # Parse now, so that bad equations fail at load time with the field named.
    from .problem import parse_equations
    parse_equations(names, eqs, v.file)
    shown = s.get("report_variable")
    if shown is not None and shown not in names:
        raise v.fail("system.report_variable", f"{shown!r} is not one of system.variables")
    return GenericSystem(tuple(names), tuple(eqs), shown)
