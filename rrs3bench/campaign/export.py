"""`campaign export STORE POINT -o case.toml`: one point as an explicit case file of the
campaign's mechanism kind, so that `rrs3bench solve` and `rrs3bench report` show it in full."""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from ..mechanisms import DEFAULT_KIND
from ..mechanisms.base import GENERIC_SOLUTIONS
from ..model.case import load_case
from .fields import rules_of
from .tables import load_store


def _num(x: float) -> str:
    return repr(float(x))


def export_point(store: str, point: int, out: str) -> None:
    data = load_store(store)
    p = data.points
    rows = [k for k, v in enumerate(p["point"].to_pylist()) if v == point]
    if not rows:
        raise InputError(store, "point", f"no point {point} in the store "
                                         f"(0..{p.num_rows - 1} if complete)")
    r = {c: p[c][rows[0]].as_py() for c in p.column_names}
    if r["status"] != "valid":
        raise InputError(store, "point", f"point {point} is invalid: {r['reason']}")
    name = f"{data.manifest.get('name', 'campaign')}-p{point}"
    fields = ", ".join(f"{c} = {r[c]!r}" for c in data.manifest.get("fields", []))

    def row3(key: str) -> str:
        return "[" + ", ".join("[" + ", ".join(_num(r[f"{key}_{i}_{x}"]) for x in "xyz") + "]"
                               for i in (1, 2, 3)) + "]"

    def vec(key: str) -> str:
        return "[" + ", ".join(_num(r[f"{key}_{i}"]) for i in (1, 2, 3)) + "]"

    rules = rules_of(data.kind)
    geometry = "".join(f"{k} = {row3(k) if k in rules.point_arrays else vec(k)}\n"
                       for k in rules.order)
    inputs = "[" + ", ".join(_num(r[c]) for c in rules.input_columns) + "]"
    kind = "" if data.kind == DEFAULT_KIND else f'kind = "{data.kind}"\n'
    text = (f'name = "{name}"\n'
            f'description = "point {point} of campaign {data.manifest.get("name")} ({fields})"\n'
            f'source = "rrs3bench campaign export {Path(store).as_posix()} {point}"\n{kind}\n'
            f"[geometry]\n{geometry}\n"
            f"[inputs]\n{rules.input_key} = {inputs}\n")
    if r.get("verdict") == "verified":
        text += (f'\n[expected]\nsolutions = {GENERIC_SOLUTIONS}\nreal = {r["n_real"]}\n'
                 f'source = "campaign verdict: {GENERIC_SOLUTIONS} disjoint Krawczyk-certified '
                 f'boxes"\n')
    Path(out).write_text(text, encoding="utf-8")
    load_case(out)          # what we wrote must load
