"""The problem: case files (TOML and PHCpack) loaded and validated into a Case, the equations
parsed, the PolynomialSystem (closure equations or a generic system), its exports for other
tools, the conditioning frame, Bezout numbers, seeded random cases."""
