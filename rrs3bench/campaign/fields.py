"""Field names of a campaign (one rule per mechanism kind; each name is also a store column).

3-RRS:
- inputs: `q1_deg`..`q3_deg` or `q1_rad`..`q3_rad` (either works on any base case);
- symmetric scalars as in the case file: `upper_link`, `lower_link`, `base_side`,
  `base_circumradius`, `platform_side`, `platform_circumradius` (base case in symmetric form;
  the first three also set all three limbs of an explicit geometry);
- one limb's value of an explicit vector: `upper_links_2`, `lower_links_1`, `platform_sides_3`;
- one vector component: `base_points_1_x`, `joint_axes_2_z`;
- a whole explicit vector (for `[sample]` only, e.g. `upper_links = {relative = 0.1}`):
  `upper_links`, `lower_links`, `platform_sides`, `base_points`, `joint_axes`, whose columns are
  the per-entry names above.

3-RPS: inputs `d1`..`d3` (leg lengths); the base and platform scalars, `platform_sides_N`,
`base_points_N_x`, `joint_axes_N_x` and their whole vectors, as for 3-RRS (no links).
3-PRS: inputs `h1`..`h3` (slider positions); also `link` (scalar), `links_N`, `links`,
`rail_directions_N_x`, `rail_directions` and `rail_direction` (the shorthand's one rail for all
limbs, a 3-vector for `[sample]`, columns `rail_direction_x`..`_z`).

The explicit columns of a kind (every point row has them) are its canonical geometry, entry by
entry in the canonical order, then its inputs under the input field names of radians or
lengths: `q1_rad`..`q3_rad`, `d1`..`d3`, `h1`..`h3`.
"""

from __future__ import annotations

import copy
import math
import re
from dataclasses import dataclass, field
from typing import Any

from ..mechanisms import DEFAULT_KIND, kind_named

AXES = "xyz"
_BASE_SCALARS = ("base_circumradius", "base_side", "platform_side", "platform_circumradius")
PARTNER = {"base_circumradius": "base_side", "base_side": "base_circumradius",
           "platform_side": "platform_circumradius",
           "platform_circumradius": "platform_side"}


@dataclass(frozen=True)
class Rules:
    """The field rules of one mechanism kind (its canonical keys come from the Kind)."""

    kind: str
    input_pattern: str              # regex of the input fields; group 1 is the limb
    input_columns: tuple[str, ...]  # the inputs' explicit columns
    scalars: tuple[str, ...]
    scalar_vector: dict[str, str]   # on an explicit geometry these set all three entries
    vectors: tuple[str, ...]        # per-limb numbers (entries NAME_N), all lengths
    point_arrays: tuple[str, ...]   # per-limb 3-vectors (components NAME_N_x)
    positive_inputs: bool = False   # an input <= 0 makes the case invalid
    shorthand_vectors: dict[str, tuple[str, tuple[float, ...]]] = field(default_factory=dict)
    help: str = ""                  # the fields, for error messages

    @property
    def input_key(self) -> str:
        """The canonical [inputs] key: q_rad, d, h."""
        return kind_named(self.kind).canonical_input

    @property
    def order(self) -> tuple[str, ...]:
        """The canonical geometry keys, in order."""
        return kind_named(self.kind).geometry_keys

    @property
    def input_re(self) -> re.Pattern:
        return re.compile(self.input_pattern)

    @property
    def explicit_columns(self) -> tuple[str, ...]:
        out = []
        for k in self.order:
            if k in self.point_arrays:
                out += [f"{k}_{i}_{a}" for i in (1, 2, 3) for a in AXES]
            else:
                out += [f"{k}_{i}" for i in (1, 2, 3)]
        return tuple(out) + self.input_columns


RULES: dict[str, Rules] = {r.kind: r for r in (
    Rules("3-RRS", r"^q([123])_(deg|rad)$", tuple(f"q{i}_rad" for i in (1, 2, 3)),
          _BASE_SCALARS + ("lower_link", "upper_link"),
          {"lower_link": "lower_links", "upper_link": "upper_links",
           "platform_side": "platform_sides"},
          ("lower_links", "upper_links", "platform_sides"), ("base_points", "joint_axes"),
          help="inputs q1_deg..q3_deg or q1_rad..q3_rad; symmetric scalars such as upper_link; "
               "entries such as upper_links_2; components such as base_points_1_x"),
    Rules("3-RPS", r"^d([123])$", ("d1", "d2", "d3"), _BASE_SCALARS,
          {"platform_side": "platform_sides"}, ("platform_sides",),
          ("base_points", "joint_axes"), positive_inputs=True,
          help="inputs d1..d3; symmetric scalars such as platform_side; entries such as "
               "platform_sides_2; components such as base_points_1_x; no links"),
    Rules("3-PRS", r"^h([123])$", ("h1", "h2", "h3"), _BASE_SCALARS + ("link",),
          {"link": "links", "platform_side": "platform_sides"}, ("links", "platform_sides"),
          ("base_points", "rail_directions", "joint_axes"),
          shorthand_vectors={"rail_direction": ("rail_directions", (0.0, 0.0, 1.0))},
          help="inputs h1..h3; symmetric scalars such as link; entries such as links_2; "
               "components such as rail_directions_1_x; rail_direction for [sample]"),
)}

def rules_of(kind: str) -> Rules:
    return RULES[kind]


def explicit_columns(kind: str = DEFAULT_KIND) -> tuple[str, ...]:
    """The explicit geometry and input columns of a point of this kind (every point row)."""
    return RULES[kind].explicit_columns


@dataclass(frozen=True)
class Field:
    """A parsed field name: what it sets, and the store columns it fills."""

    name: str
    kind: str            # input | scalar | entry | component | vector
    columns: tuple[str, ...]
    explicit: bool       # needs the explicit geometry form
    mechanism: str = DEFAULT_KIND

    @property
    def width(self) -> int:
        return len(self.columns)

    @property
    def rules(self) -> Rules:
        return RULES[self.mechanism]


def _entry(r: Rules, name: str) -> tuple[str, int] | None:
    m = re.match(r"^([a-z_]+)_([123])$", name)
    if m and m.group(1) in r.vectors:
        return m.group(1), int(m.group(2)) - 1
    return None


def _component(r: Rules, name: str) -> tuple[str, int, int] | None:
    m = re.match(r"^([a-z_]+)_([123])_([xyz])$", name)
    if m and m.group(1) in r.point_arrays:
        return m.group(1), int(m.group(2)) - 1, AXES.index(m.group(3))
    return None


def parse_field(name: str, kind: str = DEFAULT_KIND) -> Field | None:
    """The Field of a name for a base case of this mechanism kind, or None when the name follows
    none of the kind's rules."""
    r = RULES[kind]
    if r.input_re.match(name):
        return Field(name, "input", (name,), False, kind)
    if name in r.scalars:
        return Field(name, "scalar", (name,), False, kind)
    if _entry(r, name):
        return Field(name, "entry", (name,), True, kind)
    if _component(r, name):
        return Field(name, "component", (name,), True, kind)
    if name in r.vectors:
        return Field(name, "vector", tuple(f"{name}_{i}" for i in (1, 2, 3)), True, kind)
    if name in r.point_arrays:
        return Field(name, "vector", tuple(f"{name}_{i}_{a}" for i in (1, 2, 3) for a in AXES),
                     True, kind)
    if name in r.shorthand_vectors:
        return Field(name, "vector", tuple(f"{name}_{a}" for a in AXES), False, kind)
    return None


def kinds_with(name: str) -> list[str]:
    """The mechanism kinds that have a field of this name."""
    return [k for k in RULES if parse_field(name, k) is not None]


def base_form(raw: dict[str, Any], canon: dict[str, Any], explicit: bool) -> dict[str, Any]:
    """The base case as a TOML-like dict that fields are applied to: its geometry as written
    (or the explicit form when a field needs it), its inputs in the canonical form (3-RRS: in
    radians)."""
    out = copy.deepcopy({k: v for k, v in raw.items() if k not in ("published", "expected")})
    if explicit:
        out["geometry"] = copy.deepcopy(canon["geometry"])
    key = RULES[canon.get("kind", DEFAULT_KIND)].input_key
    out["inputs"] = {key: list(canon["inputs"][key])}
    return out


def input_slot(field: Field) -> tuple[int, bool]:
    """(limb index, whether the value is in degrees) of an input field."""
    m = field.rules.input_re.match(field.name)
    return int(m.group(1)) - 1, m.lastindex == 2 and m.group(2) == "deg"


def input_value(field: Field, value: float) -> tuple[int, float]:
    """(limb index, canonical input value) of an input field's value (degrees to radians)."""
    i, deg = input_slot(field)
    return i, math.radians(value) if deg else value


def apply(data: dict[str, Any], field: Field, values: tuple[float, ...]) -> None:
    """Set a field's values in a case dict made by base_form (in place)."""
    g = data["geometry"]
    r = field.rules
    name = field.name
    if field.kind == "input":
        i, x = input_value(field, values[0])
        data["inputs"][r.input_key][i] = x
    elif field.kind == "scalar" and r.scalar_vector.get(name) in g:
        g[r.scalar_vector[name]] = [values[0]] * 3
    elif field.kind == "scalar":
        g.pop(PARTNER.get(name, ""), None)
        g[name] = values[0]
    elif field.kind == "entry":
        key, i = _entry(r, name)
        g[key][i] = values[0]
    elif field.kind == "component":
        key, i, a = _component(r, name)
        g[key][i][a] = values[0]
    elif name in r.shorthand_vectors:
        many = r.shorthand_vectors[name][0]
        if many in g:
            g[many] = [list(values) for _ in range(3)]
        else:
            g[name] = list(values)
    elif name in r.vectors:
        g[name] = list(values)
    else:
        g[name] = [list(values[3 * i:3 * i + 3]) for i in range(3)]


def current(data: dict[str, Any], field: Field) -> tuple[float, ...] | None:
    """A field's value in a base-form dict (None when the base case lacks it)."""
    g = data["geometry"]
    r = field.rules
    name = field.name
    if field.kind == "input":
        i, deg = input_slot(field)
        x = data["inputs"][r.input_key][i]
        return (math.degrees(x) if deg else x,)
    if field.kind == "scalar":
        if name in g:
            return (float(g[name]),)
        vec = g.get(r.scalar_vector.get(name, ""))
        if vec is not None:
            return (float(vec[0]),) if len(set(vec)) == 1 else None
        other = PARTNER.get(name)
        if other in g:          # the other form of the pair: a side is √3 circumradii
            x = float(g[other])
            return (x / math.sqrt(3.0) if name.endswith("circumradius") else x * math.sqrt(3.0),)
        return None
    if field.kind == "entry":
        key, i = _entry(r, name)
        return (float(g[key][i]),)
    if field.kind == "component":
        key, i, a = _component(r, name)
        return (float(g[key][i][a]),)
    if name in r.shorthand_vectors:
        many, default = r.shorthand_vectors[name]
        if name in g:
            return tuple(float(x) for x in g[name])
        if many in g:
            rows = {tuple(float(x) for x in row) for row in g[many]}
            return rows.pop() if len(rows) == 1 else None
        return default
    if name in r.vectors:
        return tuple(float(x) for x in g[name])
    return tuple(float(x) for row in g[name] for x in row)


def explicit_values(canon: dict[str, Any]) -> list[float]:
    """The explicit_columns values of a case's canonical data."""
    r = RULES[canon.get("kind", DEFAULT_KIND)]
    g = canon["geometry"]
    out: list[float] = []
    for k in r.order:
        if k in r.point_arrays:
            out += [float(x) for row in g[k] for x in row]
        else:
            out += [float(x) for x in g[k]]
    return out + [float(x) for x in canon["inputs"][r.input_key]]
