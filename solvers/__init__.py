"""Backends of rrs3bench, one module each, registered in pyproject.toml under the entry-point group
`rrs3bench.solvers`. A backend imports its heavy library inside `solve`, never at module level."""
