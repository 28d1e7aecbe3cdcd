"""Every tolerance the core's judgements rest on, in one place, each with what it decides. The
module imports nothing (so that a backend's fast path does not pull in SymPy through
rrs3bench.solve.finalize). Lengths are relative to the case's length scale unless said otherwise."""

# ----------------------------------------------------------------------------- one solution
#: A solution is real when every imaginary part is below REAL_TOL · scale.
REAL_TOL = 1e-8
#: A solution "satisfies the closure equations" below this residual (|f_k| / scale^deg f_k).
RESIDUAL_TOL = 1e-8
#: Two candidates of one run closer than this (relative) are one solution unless certificates
#: say two (rrs3bench.solve.finalize).
DISTINCT_TOL = 1e-6
#: finalize: a candidate is vouched for when Newton from it reaches a root within VOUCH × the
#: distance to the other candidate.
VOUCH = 0.1

#: A mechanism's solution farther than FAR · scale from the local origin (max-norm) counts as
#: at infinity, for every solver (rrs3bench.solve.finalize, sylvester, msolve) and the verdict
#: (rrs3bench.check.infinity): no double holds such a point usefully, and its position is decided
#: by the last bits of the data (qhalfpi: q = π/2 and the geometry as doubles put the six roots at
#: infinity of the exact mechanism at about 1e15·scale).
FAR = 1e10

# ----------------------------------------------------------------------------- runs against runs
#: Two solutions of two runs match within MATCH_TOL · max(scale, |w|) (compare, verdict).
MATCH_TOL = 1e-6
#: verdict: a run's point matches a certified root only when the next root is at least
#: AMBIGUITY times farther (a pair's midpoint matches neither).
AMBIGUITY = 3.0
#: verdict: candidates this close (relative) are certified once.
CLUSTER_TOL = 1e-10
#: Significant digits are counted relative to max(|a|, |b|, DIGITS_FLOOR · scale).
DIGITS_FLOOR = 1e-3
#: Regression diff: a solution farther than MOVE_WINDOW · scale is lost + new, not moved.
MOVE_WINDOW = 1e-2

# ----------------------------------------------------------------------------- published results
#: A published solution is matched by a computed one within this max-norm distance relative to
#: max(1, |published|).
PUBLISHED_TOL = 1e-6
#: Published solutions with PHCpack's rco at or below this are singular (not required).
RCO_REGULAR = 1e-8
#: A coordinate below this (relative) is zero: the solution lies outside (C*)^n.
ZERO_TOL = 1e-8
#: A reported solution whose relative residual is above this is not a solution.
RESIDUAL_BAD = 1e-8
