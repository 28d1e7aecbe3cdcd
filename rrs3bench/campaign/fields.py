"""Field names of a campaign (one rule; each is also a column name of the store).

- inputs: `q1_deg`..`q3_deg` or `q1_rad`..`q3_rad` (either works on any base case);
- symmetric scalars as in the case file: `upper_link`, `lower_link`, `base_side`,
  `base_circumradius`, `platform_side`, `platform_circumradius` (base case in symmetric form);
- one limb's value of an explicit vector: `upper_links_2`, `lower_links_1`, `platform_sides_3`;
- one vector component: `base_points_1_x`, `joint_axes_2_z`;
- a whole explicit vector (for `[sample]` only, e.g. `upper_links = {relative = 0.1}`):
  `upper_links`, `lower_links`, `platform_sides`, `base_points`, `joint_axes`, whose columns are
  the per-entry names above.
"""

from __future__ import annotations

import copy
import math
import re
from dataclasses import dataclass
from typing import Any

SCALARS = ("base_circumradius", "base_side", "platform_side", "platform_circumradius",
           "lower_link", "upper_link")
#: On an explicit geometry (when another field needs that form) these set all three entries.
SCALAR_VECTOR = {"lower_link": "lower_links", "upper_link": "upper_links",
                 "platform_side": "platform_sides"}
PARTNER = {"base_circumradius": "base_side", "base_side": "base_circumradius",
           "platform_side": "platform_circumradius",
           "platform_circumradius": "platform_side"}
VECTORS = ("lower_links", "upper_links", "platform_sides")
POINT_ARRAYS = ("base_points", "joint_axes")
AXES = "xyz"
_INPUT = re.compile(r"^q([123])_(deg|rad)$")
_ENTRY = re.compile(r"^(lower_links|upper_links|platform_sides)_([123])$")
_COMPONENT = re.compile(r"^(base_points|joint_axes)_([123])_([xyz])$")

#: Columns of the full explicit geometry and inputs (every point row has them).
EXPLICIT_COLUMNS = tuple(
    [f"{k}_{i}_{a}" for k in POINT_ARRAYS for i in (1, 2, 3) for a in AXES]
    + [f"{k}_{i}" for k in VECTORS for i in (1, 2, 3)]
    + [f"q{i}_rad" for i in (1, 2, 3)])


@dataclass(frozen=True)
class Field:
    """A parsed field name: what it sets, and the store columns it fills."""

    name: str
    kind: str            # input | scalar | entry | component | vector
    columns: tuple[str, ...]
    explicit: bool       # needs the explicit geometry form

    @property
    def width(self) -> int:
        return len(self.columns)


def parse_field(name: str) -> Field | None:
    """The Field of a name, or None when the name follows no rule."""
    if _INPUT.match(name):
        return Field(name, "input", (name,), False)
    if name in SCALARS:
        return Field(name, "scalar", (name,), False)
    if _ENTRY.match(name) or _COMPONENT.match(name):
        return Field(name, "entry" if _ENTRY.match(name) else "component", (name,), True)
    if name in VECTORS:
        return Field(name, "vector", tuple(f"{name}_{i}" for i in (1, 2, 3)), True)
    if name in POINT_ARRAYS:
        return Field(name, "vector", tuple(f"{name}_{i}_{a}" for i in (1, 2, 3) for a in AXES),
                     True)
    return None


def base_form(raw: dict[str, Any], canon: dict[str, Any], explicit: bool) -> dict[str, Any]:
    """The base case as a TOML-like dict that fields are applied to: its geometry as written
    (or the explicit form when a field needs it), its inputs in radians."""
    out = copy.deepcopy({k: v for k, v in raw.items() if k not in ("published", "expected")})
    if explicit:
        out["geometry"] = copy.deepcopy(canon["geometry"])
    out["inputs"] = {"q_rad": list(canon["inputs"]["q_rad"])}
    return out


def apply(data: dict[str, Any], field: Field, values: tuple[float, ...]) -> None:
    """Set a field's values in a case dict made by base_form (in place)."""
    g = data["geometry"]
    name = field.name
    if field.kind == "input":
        m = _INPUT.match(name)
        i, unit = int(m.group(1)) - 1, m.group(2)
        data["inputs"]["q_rad"][i] = math.radians(values[0]) if unit == "deg" else values[0]
    elif field.kind == "scalar" and SCALAR_VECTOR.get(name) in g:
        g[SCALAR_VECTOR[name]] = [values[0]] * 3
    elif field.kind == "scalar":
        g.pop(PARTNER.get(name, ""), None)
        g[name] = values[0]
    elif field.kind == "entry":
        m = _ENTRY.match(name)
        g[m.group(1)][int(m.group(2)) - 1] = values[0]
    elif field.kind == "component":
        m = _COMPONENT.match(name)
        g[m.group(1)][int(m.group(2)) - 1][AXES.index(m.group(3))] = values[0]
    elif name in VECTORS:
        g[name] = list(values)
    else:
        g[name] = [list(values[3 * i:3 * i + 3]) for i in range(3)]


def current(data: dict[str, Any], field: Field) -> tuple[float, ...] | None:
    """A field's value in a base-form dict (None when the base case lacks it)."""
    g = data["geometry"]
    name = field.name
    if field.kind == "input":
        m = _INPUT.match(name)
        q = data["inputs"]["q_rad"][int(m.group(1)) - 1]
        return (math.degrees(q) if m.group(2) == "deg" else q,)
    if field.kind == "scalar":
        if name in g:
            return (float(g[name]),)
        vec = g.get(SCALAR_VECTOR.get(name, ""))
        if vec is not None:
            return (float(vec[0]),) if len(set(vec)) == 1 else None
        other = PARTNER.get(name)
        if other in g:          # the other form of the pair: a side is √3 circumradii
            x = float(g[other])
            return (x / math.sqrt(3.0) if name.endswith("circumradius") else x * math.sqrt(3.0),)
        return None
    if field.kind == "entry":
        m = _ENTRY.match(name)
        return (float(g[m.group(1)][int(m.group(2)) - 1]),)
    if field.kind == "component":
        m = _COMPONENT.match(name)
        return (float(g[m.group(1)][int(m.group(2)) - 1][AXES.index(m.group(3))]),)
    if name in VECTORS:
        return tuple(float(x) for x in g[name])
    return tuple(float(x) for row in g[name] for x in row)


def explicit_values(canon: dict[str, Any]) -> list[float]:
    """The EXPLICIT_COLUMNS values of a case's canonical data."""
    g = canon["geometry"]
    out = [float(x) for k in POINT_ARRAYS for row in g[k] for x in row]
    out += [float(x) for k in VECTORS for x in g[k]]
    return out + [float(x) for x in canon["inputs"]["q_rad"]]
