"""`campaign report STORE [-o FILE.md] [--html FILE.html]`: Markdown (and PNG figures beside it)
about a store, and an interactive HTML page of the same (rrs3bench.campaign.page).

Per label: runs and statuses, solutions found, missed and spurious solutions against the
per-point union of certified solutions (verified points only; rates with 95% Wilson intervals),
median and p90 time per FKP; how often a label's solution set changes with the seed; over a 2-D
grid a map of the certified real count and, per label, maps of where it missed certified roots
and where it reported spurious solutions (rrs3bench.campaign.maps); the points where the
Jacobian is nearest singular; the points where solvers disagree, each with the commands that
reproduce it.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from ..mechanisms import DEFAULT_KIND
from ..store.atomic import write_atomic, write_text_atomic
from ..tolerance import DISTINCT_TOL
from .maps import Grid, count_maps, draw_grid_map, grid_fields, layout_of
from .summary import Summary, summarise

Z95 = 1.959963984540054
#: rows of the near-singular and disagreement tables
NEAR_SINGULAR_ROWS = 10
DISAGREEMENT_ROWS = 30


def wilson(k: int, n: int) -> tuple[float, float]:
    """95% Wilson score interval of a proportion k/n."""
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    d = 1 + Z95 ** 2 / n
    c = (p + Z95 ** 2 / (2 * n)) / d
    h = Z95 * math.sqrt(p * (1 - p) / n + Z95 ** 2 / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))


def _rate(k: int, n: int) -> str:
    if n == 0:
        return "–"
    lo, hi = wilson(k, n)
    return f"{k}/{n} = {100 * k / n:.2f}% [{100 * lo:.2f}, {100 * hi:.2f}]"


def _ms(t: list[float], q: float) -> str:
    return f"{np.percentile(t, q) * 1e3:.2f} ms" if t else "–"


def solver_table(s: Summary) -> tuple[list[str], list[list[str]]]:
    """The per-solver table: header and rows."""
    head = ["label", "solver", "runs", "ok", "error", "timeout", "other", "solutions",
            "missed (of certified roots)", "spurious (of solutions)", "median time",
            "p90 time"]
    rows = []
    for lab, d in s.totals.items():
        st = d.status
        other = d.runs - st.get("ok", 0) - st.get("error", 0) - st.get("timeout", 0)
        solver = s.manifest.get("labels", {}).get(lab, {}).get("solver", "?")
        rows.append([lab, solver, str(d.runs), str(st.get("ok", 0)), str(st.get("error", 0)),
                     str(st.get("timeout", 0)), str(other), str(d.solutions),
                     _rate(d.missed, d.roots), _rate(d.spurious, d.solutions_verified),
                     _ms(d.times, 50), _ms(d.times, 90)])
    return head, rows


def near_singular_table(s: Summary) -> tuple[list[str], list[list[str]]]:
    """The points of largest Jacobian condition (κ₂ of the worst solution found there)."""
    cond = sorted(((c, p) for p, c in zip(s.point_ids, s.max_condition, strict=True)
                   if c is not None), reverse=True)
    head = ["point", *s.fields, "largest κ₂", "verdict"]
    rows = []
    for c, p in cond[:NEAR_SINGULAR_ROWS]:
        k = s.index(p)
        rows.append([str(p), *(f"{s.values[f][k]:.6g}" for f in s.fields), f"{c:.3g}",
                     str(s.verdict[k])])
    return head, rows


def disagreement_table(s: Summary) -> tuple[list[str], list[list[str]], int]:
    """The first disagreement points: header, rows (the last cell the commands that reproduce
    the point), and how many there are in all."""
    dis = s.disagreements()
    head = ["point", *s.fields, "(solutions, real) per run", "verdict", "reproduce"]
    rows = []
    for p in dis[:DISAGREEMENT_ROWS]:
        k = s.index(p)
        counts = ", ".join(f"{lab}/{r['seed']}: ({r['n_solutions']}, {r['n_real']})"
                           for lab in s.labels for r in s.runs_at(lab, p)
                           if r["status"] == "ok")
        cmd = (f"rrs3bench campaign export {s.store} {p} -o p{p}.toml && "
               f"rrs3bench report p{p}.toml")
        rows.append([str(p), *(f"{s.values[f][k]:.6g}" for f in s.fields), counts,
                     f"{s.verdict[k]} ({s.n_real[k]} real)", cmd])
    return head, rows, len(dis)


def _md_table(head: list[str], rows: list[list[str]], align: str) -> list[str]:
    """A Markdown table; `align` has one letter a column, l (left) or r (right)."""
    rule = ["---:" if a == "r" else "---" for a in align]
    return (["| " + " | ".join(head) + " |", "|" + "|".join(rule) + "|"]
            + ["| " + " | ".join(r) + " |" for r in rows])


def write_report(store: str, output: str | None, html: str | None = None) -> int:
    """The Markdown report to `output` (with its PNG maps beside it; to stdout, without maps,
    when neither `output` nor `html` is given) and the HTML page to `html`."""
    if html is not None:
        from .page import require_plotly

        require_plotly()
    s = summarise(store)
    if html is not None:
        from .page import write_page

        write_page(s, html)
        print(f"wrote {html}", file=sys.stderr)
    if output is None and html is not None:
        return 0
    text = markdown(s, Path(output) if output else None)
    if output:
        write_text_atomic(output, text)
        print(f"wrote {output}", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 0


def markdown(s: Summary, output: Path | None) -> str:
    """The Markdown report; with `output`, the PNG maps are written beside it."""
    man = s.manifest
    status, verdict = s.status, s.verdict
    lines = [f"# Campaign {man.get('name')}", "",
             f"Store `{s.store}`, campaign file `{man.get('campaign_file')}` "
             f"(SHA-256 `{str(man.get('campaign_sha256'))[:16]}…`), created "
             f"{man.get('created')}; seeds {man.get('seeds')}; versions "
             f"{', '.join(f'{k} {v}' for k, v in man.get('versions', {}).items())}.", "",
             f"- points: {len(s.point_ids)} ({status.count('valid')} valid, "
             f"{status.count('invalid')} invalid geometries)",
             f"- verdicts (union of every run's Krawczyk-certified solutions): "
             f"{verdict.count('verified')} verified, {verdict.count('unverified')} unverified",
             ""]
    if s.data.kind != DEFAULT_KIND:
        lines[-1:-1] = [f"- mechanism kind: {s.data.kind} (the base case `{man.get('case')}`)"]
    if s.runs_left_out:
        lines += [f"{s.runs_left_out} runs of points whose chunk is not finished "
                  f"are left out (the store is partial: `campaign run` resumes it).", ""]
    inv = [(p, r) for p, st, r in zip(s.point_ids, status, s.reason, strict=True)
           if st == "invalid"]
    if inv:
        lines += [f"Invalid points (first of {len(inv)}): point {inv[0][0]}: {inv[0][1]}", ""]
    # ---------------------------------------------------------------- per label
    head, rows = solver_table(s)
    lines += ["## Per solver", "", *_md_table(head, rows, "llrrrrrrllrr"), ""]
    lines += ["Missed and spurious count over verified points only; rates with 95% Wilson "
              "score intervals. A solution matches a certified root within "
              f"{DISTINCT_TOL:g}·max(scale, |root − base centroid|) (max-norm) when the next "
              "root is at "
              "least 3 times farther (rrs3bench.check.verdict's rule).", ""]
    # ---------------------------------------------------------------- seeds
    if len(man.get("seeds", [])) > 1:
        lines += ["## Seed sensitivity", "",
                  "| label | points run with several seeds | solution set changes with the "
                  "seed |", "|---|---:|---|"]
        for lab in s.totals:
            multi = [v for (lb, _), v in s.seed_signatures.items() if lb == lab and len(v) > 1]
            changed = sum(1 for v in multi if len(set(v.values())) > 1)
            lines.append(f"| {lab} | {len(multi)} | {_rate(changed, len(multi))} |")
        lines.append("")
    # ---------------------------------------------------------------- figures
    if output is not None:
        if layout_of(s) == "grid":
            lines += _figures(s, output)
        else:
            lines += ["No PNG maps: the points are not a 2-D grid (`campaign report --html` "
                      "draws them as a line or a scatter).", ""]
    # ---------------------------------------------------------------- near singular
    head, rows = near_singular_table(s)
    if rows:
        lines += ["## Near-singular points", "",
                  "The points with the largest Jacobian condition number κ₂ among the solutions "
                  "found there (near the assembly-mode boundaries, where real solutions meet):",
                  "", *_md_table(head, rows, "r" * (len(head) - 1) + "l"), ""]
    # ---------------------------------------------------------------- disagreements
    head, rows, n_dis = disagreement_table(s)
    lines += ["## Disagreements", "",
              f"{n_dis} points where ok runs differ in their solution or real counts, "
              f"or a run missed a certified root."]
    if rows:
        rows = [[*r[:-1], f"`{r[-1]}`"] for r in rows]
        lines += ["", *_md_table(head, rows, "r" * (1 + len(s.fields)) + "lll")]
        if n_dis > DISAGREEMENT_ROWS:
            lines.append(f"\n… and {n_dis - DISAGREEMENT_ROWS} more.")
    lines.append("")
    return "\n".join(lines)


def _figures(s: Summary, out: Path) -> list[str]:
    """The PNG maps of a 2-D grid beside the report (each written whole or not at all), and
    their Markdown: an image per map, a sentence where a map would paint nothing."""
    import matplotlib.pyplot as plt

    fx, fy = grid_fields(s.manifest)
    grid = Grid.of(s, fx, fy)
    lines = ["## Maps", "",
             "Each cell is centred on its grid values; one colour per whole count. A "
             "label's maps are painted only where one of its ok runs met a verified point; a "
             "cross marks where it ran but could not be judged (no ok run, or the point is not "
             "verified).", ""]
    stem = out.with_suffix("")
    for m in count_maps(s):
        if m.empty is not None:
            lines += [m.empty, ""] if m.empty else []
            continue
        drawn = draw_grid_map(grid, s, m)
        path = Path(f"{stem}-{m.name}.png")
        try:
            write_atomic(path, lambda tmp, f=drawn.figure: f.savefig(tmp, format="png"),
                         suffix=".png")
        finally:
            plt.close(drawn.figure)
        lines += [f"![{m.title}]({path.name})", ""]
    return lines
