"""Start the forkserver that a LocalCluster's workers fork from before anything else, so that
its imports (Dask, numpy, the campaign kernels, numba and its cached machine code, ~1 s) run
while this process imports and loads the campaign, and every worker starts with them done.

Left to Dask, the forkserver starts when the first worker is spawned, imports Dask then, and
each worker loads numba and the kernels in its first task, in series with the work
(docs/benchmarks.md § Campaigns has the cost). The forkserver is started with the environment
Dask's nanny gives workers (one BLAS thread each), except MALLOC_TRIM_THRESHOLD_ (see
kernel.tune_malloc). It exits with this process. Only for the embedded LocalCluster: a remote
cluster's workers are started by `dask worker`.
"""

from __future__ import annotations

import multiprocessing
import multiprocessing.forkserver
import os

#: What Dask's nanny sets for each worker (distributed.nanny.pre-spawn-environ), less the
#: malloc trim threshold.
WORKER_ENVIRON = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
PRELOAD = ["distributed", "numpy", "rrs3bench.campaign.warm"]


def start_early() -> None:
    """Start the forkserver now, with the campaign kernels preloaded (idempotent)."""
    for k, v in WORKER_ENVIRON.items():
        os.environ.setdefault(k, v)
    multiprocessing.get_context("forkserver").set_forkserver_preload(PRELOAD)
    multiprocessing.forkserver.ensure_running()
