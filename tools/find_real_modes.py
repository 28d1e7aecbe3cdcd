"""Search seeded random mechanisms of one kind for an FKP with many real solutions (assembly
modes), with sylvester's batched float path; print the best one found as TOML lines.

    python tools/find_real_modes.py 3-PRS --seed 2 [--rounds 40] [--batch 200]

The result is evidence, not proof: solve the case with several solvers and let the verdict
certify the count (`rrs3bench solve CASE`), as the shipped cases/3rps-16-real.toml and
cases/3prs-16-real.toml were.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from rrs3bench.mechanisms import KINDS, kind_named  # noqa: E402
from solvers.sylvester.batched import solve_fast_batch  # noqa: E402


def n_real(w: np.ndarray) -> int:
    size = max(1.0, float(np.max(np.abs(w))))
    return int(np.sum(np.max(np.abs(w.imag), axis=1) < 1e-9 * size))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("kind", choices=list(KINDS))
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--rounds", type=int, default=40)
    ap.add_argument("--batch", type=int, default=200)
    args = ap.parse_args()
    kind = kind_named(args.kind)
    rng = np.random.default_rng(args.seed)
    best = (-1, None)
    for r in range(args.rounds):
        mechs = [kind.random(rng, symmetric=bool(rng.integers(2))) for _ in range(args.batch)]
        for m, (w, _) in zip(mechs, solve_fast_batch(mechs, 0, 1), strict=True):
            if w is not None and n_real(w) > best[0]:
                best = (n_real(w), m)
        print(f"round {r + 1}: best so far {best[0]} real", file=sys.stderr)
        if best[0] >= 16:
            break
    count, m = best
    if m is None:
        print("nothing solved", file=sys.stderr)
        return 1
    geometry, inputs = kind.canonical(m)
    print(f'# {count} real solutions (float path, not certified)\nkind = "{m.kind}"\n\n[geometry]')
    for k, v in geometry.items():
        print(f"{k} = {v}")
    print("\n[inputs]")
    for k, v in inputs.items():
        print(f"{k} = {v}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
