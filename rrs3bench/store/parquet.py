"""The Parquet campaign store: a dataset in long form, written part by part.

    STORE/manifest.json                 campaign file and its SHA-256, versions, seeds, created
    STORE/points/part-NNNNN.parquet     one row per point (NNNNN = chunk), with its verdict
    STORE/runs/part-NNNNN.parquet       one row per (point, label, seed)
    STORE/solutions/part-NNNNN.parquet  one row per solution of a run (same NNNNN as its runs)
    STORE/certified/part-NNNNN.parquet  one row per root of a point's certified union (chunk)

Every part is written to a temporary name and renamed, runs after their solutions, so a part
exists whole or not at all and a runs part marks its runs done. On open, temporary files and
solutions parts without their runs part (a kill between the two writes) are removed. Resume
reruns only the (point, label, seed) missing from runs/.
"""

from __future__ import annotations

import json
import platform
import queue
import re
import sys
import threading
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from ..errors import InputError
from ..solve.solver import PATH_KEYS
from .atomic import write_atomic

if TYPE_CHECKING:
    from ..campaign.spec import Campaign

KINDS = ("points", "runs", "solutions", "certified")
TMP = ".tmp"        # suffix of a part being written (rrs3bench.store.atomic), removed on resume
_PART = re.compile(r"^part-(\d{5,})\.parquet$")
W_COLUMNS = [f"w{i}_{p}" for i in range(1, 10) for p in ("re", "im")]


def runs_schema(field_cols: list[str]) -> pa.Schema:
    return pa.schema([("point", pa.int64())] + [(c, pa.float64()) for c in field_cols]
                     + [("label", pa.string()), ("solver", pa.string()), ("seed", pa.int64()),
                        ("status", pa.string()), ("message", pa.string()),
                        ("time_s", pa.float64()), ("n_solutions", pa.int64()),
                        ("n_real", pa.int64())]
                     + [(f"paths_{k}", pa.int64()) for k in PATH_KEYS])


SOLUTIONS_SCHEMA = pa.schema(
    [("point", pa.int64()), ("label", pa.string()), ("seed", pa.int64()), ("index", pa.int64())]
    + [(c, pa.float64()) for c in W_COLUMNS]
    + [("real", pa.bool_()), ("residual", pa.float64()), ("condition", pa.float64()),
       ("certified", pa.bool_()), ("certified_real", pa.bool_()),
       ("certified_nonreal", pa.bool_()), ("box_radius", pa.float64())])

CERTIFIED_SCHEMA = pa.schema(
    [("point", pa.int64()), ("index", pa.int64())] + [(c, pa.float64()) for c in W_COLUMNS]
    + [("real", pa.bool_()), ("box_radius", pa.float64())])


def points_schema(field_cols: list[str], explicit_cols: tuple[str, ...]) -> pa.Schema:
    """The points table: the campaign's field columns, then the kind's explicit geometry and
    input columns (rrs3bench.campaign.fields.explicit_columns) it does not already hold."""
    extra = [c for c in explicit_cols if c not in field_cols]
    return pa.schema([("point", pa.int64())] + [(c, pa.float64()) for c in field_cols]
                     + [(c, pa.float64()) for c in extra]
                     + [("status", pa.string()), ("reason", pa.string()),
                        ("verdict", pa.string()), ("verdict_reason", pa.string()),
                        ("n_certified", pa.int64()), ("n_real", pa.int64()),
                        ("max_condition", pa.float64())])


class Store:
    """A campaign store directory. With start_writer(), parts are written by one background
    thread in the order they were handed over (a runs part still after its solutions part), so
    that encoding and fsync overlap the wait for the next task; flush() waits for them."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._next: int | None = None
        self._queue: queue.Queue | None = None
        self._thread: threading.Thread | None = None
        self._error: BaseException | None = None

    # ------------------------------------------------------------------ background writes
    def start_writer(self, depth: int = 16) -> None:
        if self._thread is not None:
            return
        self._queue = queue.Queue(maxsize=depth)
        self._thread = threading.Thread(target=self._drain, name="rrs3bench-store",
                                        daemon=True)
        self._thread.start()

    def _drain(self) -> None:
        while True:
            item = self._queue.get()
            try:
                if item is None:
                    return
                if self._error is None:
                    _write_table(*item)
            except BaseException as exc:        # handed to the caller by _write / flush
                self._error = exc
            finally:
                self._queue.task_done()

    def _write(self, path: Path, table: pa.Table) -> None:
        if self._error is not None:
            raise self._error
        if self._queue is None:
            _write_table(path, table)
        else:
            self._queue.put((path, table))

    def flush(self) -> None:
        """Wait for every part handed over; stop the writer; raise what it raised."""
        if self._thread is not None:
            self._queue.put(None)
            self._thread.join()
            self._thread, self._queue = None, None
        if self._error is not None:
            err, self._error = self._error, None
            raise err

    # ------------------------------------------------------------------ opening
    def open_for(self, camp: Campaign, labels_versions: dict[str, str | None]) -> dict:
        """Create the store, or check that it belongs to this campaign (resume); tidy up."""
        man = self.path / "manifest.json"
        if man.exists():
            m = self.manifest()
            if m.get("campaign_sha256") != camp.sha256:
                raise InputError(str(man), "campaign_sha256",
                                 f"the store was made by another campaign file "
                                 f"({m.get('campaign_file')}); use a new --store")
            self._tidy()
            return m
        for k in KINDS:
            (self.path / k).mkdir(parents=True, exist_ok=True)
        m = {"schema": 1, "name": camp.name, "campaign_file": camp.file,
             "campaign_sha256": camp.sha256, "campaign": camp.text,
             "case": camp.case_file, "seeds": list(camp.seeds),
             "labels": {s.label: {"solver": s.name, "options": s.options,
                                  "version": labels_versions.get(s.label)}
                        for s in camp.specs},
             "kind": camp.kind,
             "fields": camp.field_columns, "n_points": camp.n_points, "chunk": camp.chunk,
             "created": datetime.now(UTC).isoformat(timespec="seconds"),
             "python": sys.version.split()[0], "platform": platform.platform(),
             "versions": _versions()}
        _write_atomic(man, json.dumps(m, indent=1).encode())
        return m

    def manifest(self) -> dict[str, Any]:
        man = self.path / "manifest.json"
        try:
            return json.loads(man.read_text("utf-8"))
        except (OSError, ValueError) as exc:
            raise InputError(str(man), None, f"not a campaign store: {exc}") from None

    def _tidy(self) -> None:
        for k in KINDS:
            d = self.path / k
            d.mkdir(parents=True, exist_ok=True)
            for p in d.glob(f".*{TMP}"):       # left by a writer killed mid-write
                p.unlink()
        runs = set(self.parts("runs"))
        for n, p in self.parts("solutions").items():
            if n not in runs:
                p.unlink()

    def parts(self, kind: str) -> dict[int, Path]:
        d = self.path / kind
        out = {}
        for p in d.glob("part-*.parquet") if d.is_dir() else []:
            m = _PART.match(p.name)
            if m:
                out[int(m.group(1))] = p
        return out

    # ------------------------------------------------------------------ reading
    def read(self, kind: str, columns: list[str] | None = None,
             filters: Any = None) -> pa.Table:
        parts = [p for _, p in sorted(self.parts(kind).items())]
        if not parts:
            return pa.table({})
        if filters is None:     # ParquetFile: ~0.3 ms a part, read_table's dataset ~17 ms
            tabs = [pq.ParquetFile(p).read(columns=columns) for p in parts]
        else:
            tabs = [pq.read_table(p, columns=columns, filters=filters) for p in parts]
        return pa.concat_tables(tabs, promote_options="default")

    def done_runs(self) -> set[tuple[int, str, int]]:
        t = self.read("runs", ["point", "label", "seed"])
        if t.num_rows == 0:
            return set()
        return set(zip(t["point"].to_pylist(), t["label"].to_pylist(), t["seed"].to_pylist(),
                       strict=True))

    # ------------------------------------------------------------------ writing
    def _number(self) -> int:
        if self._next is None:
            have = list(self.parts("runs")) + list(self.parts("solutions"))
            self._next = max(have, default=-1) + 1
        n = self._next
        self._next += 1
        return n

    def write_task(self, runs: pa.Table, solutions: pa.Table | None) -> int:
        n = self._number()
        if solutions is not None and solutions.num_rows:
            self._write(self.path / "solutions" / f"part-{n:05d}.parquet", solutions)
        self._write(self.path / "runs" / f"part-{n:05d}.parquet", runs)
        return n

    def write_chunk(self, chunk: int, points: pa.Table, certified: pa.Table) -> None:
        if certified.num_rows:
            self._write(self.path / "certified" / f"part-{chunk:05d}.parquet", certified)
        self._write(self.path / "points" / f"part-{chunk:05d}.parquet", points)


def _versions() -> dict[str, str]:
    import dask
    import numpy
    import pyarrow

    out = {"numpy": numpy.__version__, "dask": dask.__version__, "pyarrow": pyarrow.__version__}
    try:
        from importlib.metadata import version

        out["rrs3bench"] = version("rrs3bench")
    except Exception:
        pass
    return out


def _write_atomic(path: Path, data: bytes) -> None:
    write_atomic(path, lambda tmp: tmp.write_bytes(data), fsync=True, suffix=TMP)


def _write_table(path: Path, table: pa.Table) -> None:
    """One part. Dictionary encoding only for the string columns (labels, statuses,
    messages): on the float columns it costs more than half the encoding time of a solutions
    part and makes the file larger."""
    strings = [f.name for f in table.schema if pa.types.is_string(f.type)]
    write_atomic(path, lambda tmp: pq.write_table(table, tmp, use_dictionary=strings),
                 fsync=True, suffix=TMP)


def w_columns(w: np.ndarray) -> dict[str, np.ndarray]:
    """w (n, 9) complex as the w1_re, w1_im, ... columns."""
    out = {}
    for i in range(9):
        out[f"w{i + 1}_re"] = w[:, i].real.astype(float)
        out[f"w{i + 1}_im"] = w[:, i].imag.astype(float)
    return out


def w_of(table: pa.Table) -> np.ndarray:
    """The w columns of a table back as (n, 9) complex."""
    re = np.column_stack([table[f"w{i}_re"].to_numpy() for i in range(1, 10)])
    im = np.column_stack([table[f"w{i}_im"].to_numpy() for i in range(1, 10)])
    return re + 1j * im
