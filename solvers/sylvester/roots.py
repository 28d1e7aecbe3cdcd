"""Roots of the eliminant P: square-free factorisation with multiplicities, certified complex
root isolation (python-flint's `fmpz_poly.complex_roots`, arb balls), and a Sturm count of the
real roots that the isolation must agree with.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Root:
    """One distinct root of P: midpoint, certified radius (max of the real and imaginary
    radii), whether it is certified real (imaginary part exactly 0), its multiplicity."""

    value: complex
    radius: float
    real: bool
    multiplicity: int


@dataclass(frozen=True)
class RootReport:
    roots: list[Root]
    degree: int
    squarefree: list[tuple[int, int]]      # (degree of the factor, multiplicity)
    real_distinct: int                     # certified real roots, distinct
    sturm: int                             # Sturm count of distinct real roots
    sturm_method: str                      # how the Sturm sequence's signs were certified
    factors: list = field(default_factory=list)   # (fmpz_poly factor, multiplicity, root balls)
    prec: int = 53                         # bits the root balls were computed to


def sturm_count(coeffs: list[int]) -> tuple[int, str]:
    """Number of distinct real roots of a square-free integer polynomial (lowest degree first):
    sign changes of its Sturm sequence at −∞ minus those at +∞, and how it was computed.

    The sequence is first computed in arb ball arithmetic (python-flint), whose signs are
    certified once no leading coefficient's ball contains 0 (128 to 2048 bits); when that fails
    (an abnormal sequence, or a precision limit) exactly, over Z, by Collins' reduced PRS.
    """
    for prec in (128, 256, 512, 1024, 2048):
        n = _sturm_balls(coeffs, prec)
        if n is not None:
            return n, f"arb, {prec} bits"
    return _sturm_exact(coeffs), "exact"


def _count(seq_signs: list[int], degrees: list[int]) -> int:
    at_minus = [x if d % 2 == 0 else -x for x, d in zip(seq_signs, degrees, strict=True)]
    return _changes(at_minus) - _changes(seq_signs)


def _sturm_balls(coeffs: list[int], prec: int) -> int | None:
    """The Sturm count with certified signs at `prec` bits, or None when a sign is uncertain."""
    import flint

    old = flint.ctx.prec
    flint.ctx.prec = prec
    try:
        s0 = flint.arb_poly([flint.arb(int(c)) for c in coeffs])
        seq = [s0, s0.derivative()]
        while True:
            b = seq[-1]
            lc = b.coeffs()[-1]
            if not (lc > 0 or lc < 0):
                return None
            if b.degree() == 0:
                break
            _, r = divmod(seq[-2], b)
            if r.length() < b.degree():      # a degree dropped by two or more: abnormal
                return None
            seq.append(-r)
        signs = [1 if s.coeffs()[-1] > 0 else -1 for s in seq]
        return _count(signs, [s.degree() for s in seq])
    except (ZeroDivisionError, ValueError):
        return None
    finally:
        flint.ctx.prec = old


def _sturm_exact(coeffs: list[int]) -> int:
    """The Sturm count over Z: S_{k+1} = −|lc(S_k)|^(δ+1) rem(S_{k−1}, S_k) / |β_k| with Collins'
    reduced-PRS divisor β_k (exact division), so every S_k is a positive multiple of the
    classical Sturm polynomial and the signs are those of the classical sequence."""
    import flint

    p0 = flint.fmpz_poly(coeffs)
    if p0.degree() <= 0:
        return 0
    seq = [p0, p0.derivative()]
    while seq[-1].degree() > 0:
        a, b = seq[-2], seq[-1]
        d = a.degree() - b.degree()
        _, r = divmod(a * abs(b.leading_coefficient()) ** (d + 1), b)
        if r.is_zero():
            break
        if len(seq) >= 3:
            beta = abs(a.leading_coefficient()) ** (seq[-3].degree() - a.degree() + 1)
            r = flint.fmpz_poly([c // beta for c in r.coeffs()])
        seq.append(-r)
    signs = [_sign(s.leading_coefficient()) for s in seq]
    return _count(signs, [s.degree() for s in seq])


def _changes(signs: list[int]) -> int:
    s = [x for x in signs if x != 0]
    return sum(1 for u, v in zip(s, s[1:], strict=False) if u != v)


def isolate(coeffs: list[int], prec: int = 128) -> RootReport:
    """Square-free factorisation of P, then certified isolation of each factor's roots (balls
    accurate to at least `prec` bits)."""
    import flint

    p = flint.fmpz_poly(coeffs)
    _, factors = p.factor_squarefree()
    roots: list[Root] = []
    kept = []
    old = flint.ctx.prec
    flint.ctx.prec = prec
    try:
        for fac, mult in factors:
            balls = [ball for ball, _m in fac.complex_roots()]
            kept.append((fac, int(mult), balls))
            for ball in balls:
                re, im = ball.real, ball.imag
                real = bool(im == 0)
                rad = max(float(re.rad()), float(im.rad()))
                roots.append(Root(complex(float(re.mid()), 0.0 if real else float(im.mid())),
                                  rad, real, int(mult)))
    finally:
        flint.ctx.prec = old
    real_distinct = sum(1 for r in roots if r.real)
    sqf = flint.fmpz_poly([1])
    for fac, _m in factors:
        sqf *= fac
    sturm, how = sturm_count([int(c) for c in sqf.coeffs()])
    return RootReport(roots, p.degree(), [(f.degree(), int(m)) for f, m in factors],
                      real_distinct, sturm, how, kept, prec)


def _sign(x) -> int:
    """Sign of an fmpz."""
    n = int(x)
    return (n > 0) - (n < 0)

