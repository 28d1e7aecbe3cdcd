"""`campaign report STORE [-o FILE.md]`: Markdown (and PNG figures beside it) about a store.

Per label: runs and statuses, solutions found, missed and spurious solutions against the
per-point union of certified solutions (verified points only; rates with 95% Wilson intervals),
median and p90 time per FKP; how often a label's solution set changes with the seed; a heatmap
of the certified real count over a 2-D grid and one map per label of where it missed solutions;
the points where the Jacobian is nearest singular; the points where solvers disagree, each with
the commands that reproduce it.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from ..mechanisms import DEFAULT_KIND
from ..tolerance import DISTINCT_TOL
from .tables import certified_roots, grouped_solutions, load_store, match_roots

Z95 = 1.959963984540054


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


def write_report(store: str, output: str | None) -> int:
    data = load_store(store)
    man = data.manifest
    pts = data.points
    status = pts["status"].to_pylist()
    verdict = pts["verdict"].to_pylist()
    point_ids = pts["point"].to_pylist()
    n_real = dict(zip(point_ids, pts["n_real"].to_pylist(), strict=True))
    verified = {p for p, v in zip(point_ids, verdict, strict=True) if v == "verified"}
    scale, origin = data.scale(), data.origin()
    roots = certified_roots(data.certified)
    sols = grouped_solutions(data.solutions)
    known = set(point_ids)
    all_runs = data.runs.to_pylist()
    runs = [r for r in all_runs if r["point"] in known]
    labels = list(man.get("labels", {}))
    empty = np.zeros((0, 9), dtype=complex)
    lines = [f"# Campaign {man.get('name')}", "",
             f"Store `{Path(store).as_posix()}`, campaign file `{man.get('campaign_file')}` "
             f"(SHA-256 `{str(man.get('campaign_sha256'))[:16]}…`), created "
             f"{man.get('created')}; seeds {man.get('seeds')}; versions "
             f"{', '.join(f'{k} {v}' for k, v in man.get('versions', {}).items())}.", "",
             f"- points: {len(point_ids)} ({status.count('valid')} valid, "
             f"{status.count('invalid')} invalid geometries)",
             f"- verdicts (union of every run's Krawczyk-certified solutions): "
             f"{verdict.count('verified')} verified, {verdict.count('unverified')} unverified",
             ""]
    if data.kind != DEFAULT_KIND:
        lines[-1:-1] = [f"- mechanism kind: {data.kind} (the base case `{man.get('case')}`)"]
    if len(runs) < len(all_runs):
        lines += [f"{len(all_runs) - len(runs)} runs of points whose chunk is not finished "
                  f"are left out (the store is partial: `campaign run` resumes it).", ""]
    inv = [(p, r) for p, s, r in zip(point_ids, status, pts["reason"].to_pylist(), strict=True)
           if s == "invalid"]
    if inv:
        lines += [f"Invalid points (first of {len(inv)}): point {inv[0][0]}: {inv[0][1]}", ""]
    # ---------------------------------------------------------------- per label
    missed_at: dict[str, dict[int, int]] = {lab: {} for lab in labels}
    sig: dict[tuple[str, int], dict[int, tuple]] = {}
    per: dict[str, dict] = {lab: {"runs": 0, "st": {}, "sol": 0, "miss": 0, "roots": 0,
                                  "spur": 0, "nsol_v": 0, "t": []} for lab in labels}
    nsol_at: dict[int, set] = {}
    for r in runs:
        lab, p = r["label"], r["point"]
        d = per.setdefault(lab, {"runs": 0, "st": {}, "sol": 0, "miss": 0, "roots": 0,
                                 "spur": 0, "nsol_v": 0, "t": []})
        d["runs"] += 1
        d["st"][r["status"]] = d["st"].get(r["status"], 0) + 1
        if r["status"] != "ok":
            continue
        d["sol"] += r["n_solutions"] or 0
        if r["time_s"] is not None:
            d["t"].append(r["time_s"])
        nsol_at.setdefault(p, set()).add((r["n_solutions"], r["n_real"]))
        w = sols.get((p, lab, r["seed"]), empty)
        if p in verified:
            rw, _ = roots[p]
            found, genuine = match_roots(rw, w, scale[p], DISTINCT_TOL, origin=origin[p])
            miss = int(np.sum(~found))
            d["miss"] += miss
            d["roots"] += len(rw)
            d["spur"] += int(np.sum(~genuine))
            d["nsol_v"] += len(w)
            if miss:
                missed_at.setdefault(lab, {})[p] = max(miss, missed_at[lab].get(p, 0))
            sig.setdefault((lab, p), {})[r["seed"]] = tuple(np.flatnonzero(found)) + (
                int(np.sum(~genuine)),)
        else:
            sig.setdefault((lab, p), {})[r["seed"]] = (len(w), int(np.sum(np.abs(w.imag).max(
                axis=1) <= 1e-8 * scale[p])) if len(w) else 0)
    lines += ["## Per solver", "",
              "| label | solver | runs | ok | error | timeout | other | solutions | "
              "missed (of certified roots) | spurious (of solutions) | median time | p90 time |",
              "|---|---|---:|---:|---:|---:|---:|---:|---|---|---:|---:|"]
    for lab, d in per.items():
        st = d["st"]
        other = d["runs"] - st.get("ok", 0) - st.get("error", 0) - st.get("timeout", 0)
        t = np.array(d["t"]) if d["t"] else np.array([np.nan])
        solver = man.get("labels", {}).get(lab, {}).get("solver", "?")
        lines.append(f"| {lab} | {solver} | {d['runs']} | {st.get('ok', 0)} | "
                     f"{st.get('error', 0)} | {st.get('timeout', 0)} | {other} | {d['sol']} | "
                     f"{_rate(d['miss'], d['roots'])} | {_rate(d['spur'], d['nsol_v'])} | "
                     f"{np.nanmedian(t) * 1e3:.2f} ms | {np.nanpercentile(t, 90) * 1e3:.2f} ms |")
    lines += ["", "Missed and spurious count over verified points only; rates with 95% Wilson "
                  "score intervals. A solution matches a certified root within "
                  f"{DISTINCT_TOL:g}·max(scale, |root − base centroid|) (max-norm) when the next "
                  "root is at "
                  "least 3 times farther (rrs3bench.check.verdict's rule).", ""]
    # ---------------------------------------------------------------- seeds
    if len(man.get("seeds", [])) > 1:
        lines += ["## Seed sensitivity", "",
                  "| label | points run with several seeds | solution set changes with the "
                  "seed |", "|---|---:|---|"]
        for lab in per:
            multi = [s for (lb, _), s in sig.items() if lb == lab and len(s) > 1]
            changed = sum(1 for s in multi if len(set(s.values())) > 1)
            lines.append(f"| {lab} | {len(multi)} | {_rate(changed, len(multi))} |")
        lines.append("")
    # ---------------------------------------------------------------- figures
    fields = man.get("fields", [])
    grid_fields = _grid_fields(man)
    if output:
        Path(output).parent.mkdir(parents=True, exist_ok=True)
    if output and len(grid_fields) == 2 and len(fields) == 2:
        lines += _figures(Path(output), pts, grid_fields, n_real, missed_at, labels)
    # ---------------------------------------------------------------- near singular
    cond = sorted(((c, p) for p, c in zip(point_ids, pts["max_condition"].to_pylist(),
                                              strict=True) if c is not None), reverse=True)
    if cond:
        lines += ["## Near-singular points", "",
                  "The points with the largest Jacobian condition number κ₂ among the solutions "
                  "found there (near the assembly-mode boundaries, where real solutions meet):",
                  "", "| point | " + " | ".join(fields) + " | largest κ₂ | verdict |",
                  "|---:|" + "---:|" * len(fields) + "---:|---|"]
        for c, p in cond[:10]:
            k = point_ids.index(p)
            vals = " | ".join(f"{pts[f][k].as_py():.6g}" for f in fields)
            lines.append(f"| {p} | {vals} | {c:.3g} | {verdict[k]} |")
        lines.append("")
    # ---------------------------------------------------------------- disagreements
    dis = sorted(p for p, s in nsol_at.items() if len(s) > 1)
    dis_set = set(dis) | {p for m in missed_at.values() for p in m}
    lines += ["## Disagreements", "",
              f"{len(dis_set)} points where ok runs differ in their solution or real counts, "
              f"or a run missed a certified root."]
    if dis_set:
        lines += ["", "| point | " + " | ".join(fields) + " | (solutions, real) per run | "
                  "verdict | reproduce |", "|---:|" + "---:|" * len(fields) + "---|---|---|"]
        for p in sorted(dis_set)[:30]:
            k = point_ids.index(p)
            vals = " | ".join(f"{pts[f][k].as_py():.6g}" for f in fields)
            counts = ", ".join(f"{r['label']}/{r['seed']}: ({r['n_solutions']}, {r['n_real']})"
                               for r in runs if r["point"] == p and r["status"] == "ok")
            cmd = (f"`rrs3bench campaign export {Path(store).as_posix()} {p} -o p{p}.toml && "
                   f"rrs3bench report p{p}.toml`")
            lines.append(f"| {p} | {vals} | {counts} | {verdict[k]} "
                         f"({n_real.get(p)} real) | {cmd} |")
        if len(dis_set) > 30:
            lines.append(f"\n… and {len(dis_set) - 30} more.")
    lines.append("")
    text = "\n".join(lines)
    if output:
        Path(output).write_text(text, encoding="utf-8")
        print(f"wrote {output}", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 0


def _grid_fields(man: dict) -> list[str]:
    import tomllib

    try:
        camp = tomllib.loads(man.get("campaign", ""))
    except tomllib.TOMLDecodeError:
        return []
    return list(camp.get("grid", {}))


def _figures(out: Path, pts, grid_fields: list[str], n_real: dict, missed_at: dict,
             labels: list[str]) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fx, fy = grid_fields
    x = np.array(pts[fx].to_pylist(), dtype=float)
    y = np.array(pts[fy].to_pylist(), dtype=float)
    xs, ys = np.unique(x), np.unique(y)
    ix, iy = np.searchsorted(xs, x), np.searchsorted(ys, y)
    ids = pts["point"].to_pylist()
    lines = ["## Maps", ""]
    stem = out.with_suffix("")

    def save(grid: np.ndarray, title: str, name: str, cmap: str, label: str) -> str:
        fig, ax = plt.subplots(figsize=(5.2, 4.2), dpi=110)
        im = ax.imshow(grid.T, origin="lower", aspect="auto", cmap=cmap, interpolation="nearest",
                       extent=(xs[0], xs[-1], ys[0], ys[-1]))
        ax.set_xlabel(fx)
        ax.set_ylabel(fy)
        ax.set_title(title)
        fig.colorbar(im, ax=ax, label=label)
        fig.tight_layout()
        path = Path(f"{stem}-{name}.png")
        fig.savefig(path)
        plt.close(fig)
        return path.name

    real = np.full((len(xs), len(ys)), np.nan)
    for k, p in enumerate(ids):
        if n_real.get(p) is not None:
            real[ix[k], iy[k]] = n_real[p]
    name = save(real, "certified real solutions (blank: unverified)", "real-count", "viridis",
                "real solutions")
    lines += [f"![real count]({name})", ""]
    for lab in labels:
        miss = np.zeros((len(xs), len(ys)))
        for k, p in enumerate(ids):
            miss[ix[k], iy[k]] = missed_at.get(lab, {}).get(p, 0)
        name = save(miss, f"{lab}: certified roots missed", f"missed-{lab}", "Reds", "missed")
        lines += [f"![{lab} missed]({name})", ""]
    return lines
