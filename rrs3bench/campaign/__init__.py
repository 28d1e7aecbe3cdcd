"""Campaigns: thousands of FKPs x solvers x seeds on Dask, stored as Parquet, resumable.

Modules: spec (campaign files), fields (field names -> case data), points (grid and sample
expansion), kernel (one chunk in a Dask worker), execute (Dask), watchdog (time limits inside a
worker), forkserver and warm (workers that start with the kernels loaded), report, tables,
export, bench. The batched problem is rrs3bench.model.batched, its certificates and per-point
verdicts rrs3bench.check (batch_certify, point_verdict, store_diff), the Parquet store
rrs3bench.store.parquet.
"""
