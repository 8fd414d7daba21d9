"""The campaign's results directory (the package docstring's "Results"): DIR/results.parquet, an
append-only Parquet dataset written one durable batch at a time (:class:`ResultStore`), the
client's lock on DIR, the atomic writes and the CSV export."""
from __future__ import annotations

import csv
import math
import os
import pathlib
import time
import uuid
from typing import IO, TYPE_CHECKING, Optional, Sequence

from ._types import Campaign, Row

if TYPE_CHECKING:
    import pandas
    import pyarrow

RESULTS = "results.parquet"
MANIFEST = "campaign.json"
CSV_LIMIT = 10_000


def columns(campaign: Campaign) -> list[str]:
    cols = ["sample", "controller", *campaign["parameters"], "verdict", "diverged_at", "reason", "peak_alpha_error",
            "e_final"]
    return cols + (["v_error", "h_error"] if campaign["scenario"] == "track" else []) + ["engine"]


def _schema(campaign: Campaign) -> pyarrow.Schema:
    import pyarrow as pa
    types = {"sample": pa.int64(), "controller": pa.string(), "verdict": pa.string(), "reason": pa.string(),
             "engine": pa.string()}
    for k, d in campaign["parameters"].items():
        types[k] = pa.int64() if isinstance(d.get("value"), int) else pa.float64()
    return pa.schema([(c, types.get(c, pa.float64())) for c in columns(campaign)])


def _fsync_dir(path: str | os.PathLike[str]) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class ResultsError(RuntimeError):
    """A results directory that is not one campaign's (e.g. repeated keys)."""


def lock_campaign(out: str | os.PathLike[str]) -> IO[str]:
    """Hold an exclusive lock on DIR/.campaign.lock (fcntl.flock, non-blocking) for the rest of
    the client's life (returns the open file; the lock goes with the process). Raises
    :class:`ResultsError` when another client holds it: two clients on one --out would fly and
    write the same runs."""
    import fcntl
    f = open(pathlib.Path(out) / ".campaign.lock", "a")
    try:
        fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        f.close()
        raise ResultsError(f"{out} is in use by another campaign client (it holds {out}/.campaign.lock); "
                           "wait for it to end, or choose another --out") from None
    return f


class ResultStore:
    """DIR/results.parquet: an append-only Parquet dataset, one file per batch (see the package
    docstring). :meth:`add` buffers rows; :meth:`flush` makes them durable and returns how many
    it wrote (only these count as done)."""

    def __init__(self, out: str | os.PathLike[str], campaign: Campaign, batch_rows: int = 256,
                 batch_seconds: float = 2.0) -> None:
        self.dir = pathlib.Path(out) / RESULTS
        self.schema = _schema(campaign)
        self.session = uuid.uuid4().hex[:12]
        self.seq = 0
        self.buf: list[Row] = []
        self.first: Optional[float] = None
        self.batch_rows, self.batch_seconds = batch_rows, batch_seconds
        if not self.dir.is_dir():
            self.dir.mkdir(parents=True)
            _fsync_dir(self.dir.parent)  # the new directory's entry is durable too
        # A batch a killed client did not finish: never counted. No live client's (the caller
        # holds the campaign's lock, :func:`lock_campaign`).
        for p in self.dir.glob(".*.tmp"):
            p.unlink()

    def read(self) -> Optional[pandas.DataFrame]:
        """The landed rows as a pandas DataFrame (sorted by sample, controller), or None."""
        import pyarrow.parquet as pq
        if not any(self.dir.glob("*.parquet")):
            return None
        t = pq.read_table(self.dir, schema=self.schema)
        df: pandas.DataFrame = t.to_pandas().sort_values(["sample", "controller"], kind="stable").reset_index(drop=True)
        dup = df[df.duplicated(["sample", "controller"], keep=False)]
        if len(dup):
            s, c = dup.iloc[0]["sample"], dup.iloc[0]["controller"]
            raise ResultsError(f"{self.dir} holds {len(dup)} rows of repeated (sample, controller) keys, e.g. "
                               f"({s}, {c}): not written by one client at a time; remove the repeated batch files")
        return df

    def add(self, rows: Sequence[Row]) -> None:
        if rows and self.first is None:
            self.first = time.monotonic()
        self.buf.extend(rows)

    def due(self) -> bool:
        if not self.buf:
            return False
        assert self.first is not None, "set by add with the first buffered row"
        return len(self.buf) >= self.batch_rows or time.monotonic() - self.first >= self.batch_seconds

    def flush(self) -> int:
        if not self.buf:
            return 0
        import pyarrow as pa
        import pyarrow.parquet as pq
        table = pa.Table.from_pylist(self.buf, schema=self.schema)
        name = f"part-{self.session}-{self.seq:06d}.parquet"
        tmp = self.dir / f".{name}.tmp"
        with open(tmp, "wb") as f:
            pq.write_table(table, f)
            f.flush()
            os.fsync(f.fileno())
        os.rename(tmp, self.dir / name)
        _fsync_dir(self.dir)
        self.seq += 1
        n = len(self.buf)
        self.buf, self.first = [], None
        return n


def write_atomic(path: str | os.PathLike[str], text: str) -> None:
    tmp = f"{path}.tmp"
    with open(tmp, "w", newline="") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    _fsync_dir(os.path.dirname(os.path.abspath(path)))


def export_csv(df: pandas.DataFrame, path: str | os.PathLike[str], cols: list[str]) -> None:
    """monte_carlo.csv: one row per run, sorted; missing numbers are empty (as before)."""
    import io
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(cols)
    for rec in df[cols].itertuples(index=False):
        w.writerow(["" if v is None or (isinstance(v, float) and math.isnan(v)) else v for v in rec])
    write_atomic(path, buf.getvalue())
