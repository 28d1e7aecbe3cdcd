"""Load and validate a case (TOML file, or the `case.data` block of a results JSON) into a `Case`.

Two kinds of case: a mechanism of the 2R1T family (`kind`, default 3-RRS; explicit geometry or
the symmetric shorthand, expanded to the explicit form on load by rrs3bench.mechanisms) and a
generic polynomial system (`[system]`). Every problem is reported
as an `InputError` naming the file and the dotted field, so the CLI can print one line and exit 2.
"""

from __future__ import annotations

import difflib
import hashlib
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..mechanisms import DEFAULT_KIND, KINDS, Mechanism, kind_named
from .validate import Validator, typename

#: Repository folder of the shipped cases (CASE arguments that are not paths are looked up here).
CASES_DIR = Path(__file__).resolve().parents[2] / "cases"

TOP_KEYS = ("name", "description", "source", "length_unit", "kind", "geometry", "inputs",
            "published", "expected", "system", "start")
EXPECTED_KEYS = ("solutions", "real", "source")
SYSTEM_KEYS = ("variables", "equations", "report_variable")
MECHANISM_VARIABLES = tuple(f"w{i}" for i in range(1, 10))
#: Case.kind of a generic polynomial system.
SYSTEM_KIND = "system"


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
    #: The case's own start system for the homotopy (rrs3bench.model.startsystem): equations,
    #: solutions, source; None when it names none.
    start: dict[str, Any] | None = None

    @classmethod
    def from_canonical(cls, data: dict[str, Any], file: str) -> Case:
        """The Case of canonical mechanism data that was validated when it was made (a
        campaign's point: rrs3bench.campaign.points): the kind's Mechanism straight from the
        explicit geometry and inputs, without a second validation (case_from_data validates)."""
        kind = kind_named(data.get("kind", DEFAULT_KIND))
        mech = kind.from_canonical(data["geometry"], data["inputs"])
        return cls(data.get("name", file), data.get("description", ""), data.get("source"),
                   data.get("length_unit", "m"), file, None, mechanism=mech, data=data)

    @property
    def is_mechanism(self) -> bool:
        return self.mechanism is not None

    @property
    def kind(self) -> str:
        """The mechanism's kind ("3-RRS", "3-RPS", "3-PRS"), or "system" for a generic one."""
        return self.mechanism.kind if self.mechanism is not None else SYSTEM_KIND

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
    (any other file whose first non-blank line is one or two integers; rrs3bench.model.phcfile)."""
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
    """A PHCpack file as a case named after the file (rrs3bench.model.phccase)."""
    from .phccase import case_data
    from .phcfile import read_phc

    raw = path.read_bytes() if raw is None else raw
    pf = read_phc(path, str(path))
    data = case_data(pf, path.name, f"PHCpack file {path.name}")
    return case_from_data(data, file=str(path), sha256=hashlib.sha256(raw).hexdigest())


def list_cases() -> list[Path]:
    """Every shipped case file."""
    return sorted(CASES_DIR.glob("**/*.toml"))


# ----------------------------------------------------------------------------- the case itself

def case_from_data(data: Any, file: str, sha256: str | None = None) -> Case:
    """Validate a parsed case (TOML or the JSON `case.data`) and build the `Case`."""
    v = Validator(file)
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
        for key in ("kind", "geometry", "inputs"):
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
        start = None
        if "start" in d:
            from .startsystem import parse_start
            start = parse_start(v, d["start"], system.variables)
        _optional(canon, source=source, published=published, expected=expected, start=start)
        return Case(name, description, source, unit, file, sha256, system=system,
                    published=published, expected=expected, data=canon, start=start)

    if "start" in d:
        raise v.fail("start", "a start system is for [system] cases (a mechanism's homotopy "
                              "starts from its own generic instance: start = structured)")

    mech = _mechanism(v, d)
    published = _published(v, d["published"]) if "published" in d else None
    canon = {"name": name, "description": description, "length_unit": unit,
             **mechanism_data(mech)}
    _optional(canon, source=source, published=published, expected=expected)
    return Case(name, description, source, unit, file, sha256, mechanism=mech,
                published=published, expected=expected, data=canon)


def case_of(result: Any) -> Case:
    """The Case of a result file (rrs3bench.store.result.ResultFile), rebuilt from its `case.data`
    block."""
    c = result.case
    return case_from_data(c["data"], file=c.get("file") or "<results>", sha256=c.get("sha256"))


def mechanism_case(mech: Mechanism, name: str, description: str = "",
                   expected: dict[str, Any] | None = None) -> Case:
    """A Case built in code (random geometries in tests and benchmarks), validated like a file."""
    data: dict[str, Any] = {"name": name, "description": description, **mechanism_data(mech)}
    if expected:
        data["expected"] = expected
    return case_from_data(data, file=f"<{name}>")


def _optional(canon: dict[str, Any], **blocks: Any) -> None:
    """The optional top-level blocks of the canonical form, those that are given."""
    canon.update({k: b for k, b in blocks.items() if b is not None})


def _mechanism(v: Validator, d: dict[str, Any]) -> Mechanism:
    """The mechanism of a case: its `kind` (default 3-RRS) reads `[geometry]` and `[inputs]`."""
    name = v.string(d.get("kind", DEFAULT_KIND), "kind")
    if name not in KINDS:
        near = difflib.get_close_matches(name, list(KINDS), n=1, cutoff=0.5)
        hint = f" (did you mean '{near[0]}'?)" if near else ""
        raise v.fail("kind", f"unknown mechanism kind {name!r}{hint}; known: "
                             f"{', '.join(KINDS)}")
    geometry = v.table(v.require(d, "geometry", ""), "geometry")
    inputs = v.table(v.require(d, "inputs", ""), "inputs")
    return kind_named(name).parse(v, geometry, inputs)


def mechanism_data(mech: Mechanism) -> dict[str, Any]:
    """The canonical `kind`, `geometry` and `inputs` of a mechanism (no `kind` for 3-RRS, the
    default, so that today's result files keep their form)."""
    geometry, inputs = mech.kind_object.canonical(mech)
    out: dict[str, Any] = {} if mech.kind == DEFAULT_KIND else {"kind": mech.kind}
    out.update(geometry=geometry, inputs=inputs)
    return out


def _expected(v: Validator, e: Any) -> dict[str, Any]:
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


def _published(v: Validator, p: Any) -> dict[str, Any]:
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


def published_generic(v: Validator, p: Any, n: int) -> dict[str, Any]:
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
                                                 f"{typename(p['generating'])}")
        out["generating"] = p["generating"]
    if "solutions" in p:
        sols = p["solutions"]
        if not isinstance(sols, list):
            raise v.fail("published.solutions", "must be a list of solutions, each a list of "
                                                f"{n} [re, im] pairs")
        out["solutions"] = []
        for i, sol in enumerate(sols):
            out["solutions"].append([[z.real, z.imag] for z in
                                     v.complex_point(sol, f"published.solutions[{i}]", n)])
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


def _system(v: Validator, s: Any) -> GenericSystem:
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
    from .equations import parse_equations
    parse_equations(names, eqs, v.file)
    shown = s.get("report_variable")
    if shown is not None and shown not in names:
        raise v.fail("system.report_variable", f"{shown!r} is not one of system.variables")
    return GenericSystem(tuple(names), tuple(eqs), shown)
