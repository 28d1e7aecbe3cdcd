"""Campaigns: thousands of FKPs x solvers x seeds on Dask, stored as Parquet, resumable.

Modules: spec (campaign files), fields (field names -> case data), points (grid and sample
expansion), closure (the closure equations vectorised), krawczyk (vectorised certificates),
kernel (one chunk in a Dask worker), store (the Parquet dataset), execute (Dask), verdict (per
point), report, diff, export, command (the CLI group).
"""
