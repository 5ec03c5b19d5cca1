"""The campaign's output directory.

    OUT/runs.parquet      one row per run: key, point, seed, the grid values, the metrics
    OUT/parts/*.parquet   rows flushed while a campaign runs (merged into runs.parquet at the end)
    OUT/summary.parquet   one row per grid point: runs, divergence rate, mean and percentiles
    OUT/summary.csv       the same, as text
    OUT/campaign.json     the campaign's fingerprint (a re-run into OUT must match it)
    OUT/*.png             the plots

Rows are written in parts as they arrive, so a driver that stops loses at most the rows of
the part being filled; a re-run reads runs.parquet and the parts, skips the keys found there
and merges everything (one row per key).
"""
import json
import os
import pathlib
import uuid

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

PERCENTILES = (5, 50, 95)


class OutputMismatch(ValueError):
    """The output directory holds rows of a different campaign."""


def prepare(out, campaign):
    out = pathlib.Path(out)
    (out / "parts").mkdir(parents=True, exist_ok=True)
    meta = out / "campaign.json"
    fp = campaign.fingerprint()
    if meta.exists():
        old = json.loads(meta.read_text())
        if old.get("fingerprint") != fp:
            raise OutputMismatch(
                f"{out} holds runs of a different campaign (`{old.get('name')}` with other "
                f"base, duration, step, set, parameters or metrics); choose another --out"
            )
    meta.write_text(json.dumps({"name": campaign.name, "fingerprint": fp}, indent=1) + "\n")
    return out


def _tables(out):
    out = pathlib.Path(out)
    files = []
    if (out / "runs.parquet").exists():
        files.append(out / "runs.parquet")
    files += sorted((out / "parts").glob("*.parquet")) if (out / "parts").exists() else []
    return files


def read_rows(out):
    """Every row found in OUT (runs.parquet and the parts), one per key, as a list of dicts."""
    seen, rows = set(), []
    for f in _tables(out):
        for r in pq.read_table(f).to_pylist():
            if r["key"] not in seen:
                seen.add(r["key"])
                rows.append(r)
    return rows


def done_keys(out):
    return {r["key"] for r in read_rows(out)}


class PartWriter:
    """Buffers rows and writes them as a new part file every `every` rows (and at close)."""

    def __init__(self, out, every=50):
        self.dir = pathlib.Path(out) / "parts"
        self.every = every
        self.rows = []

    def add(self, row):
        self.rows.append(row)
        if len(self.rows) >= self.every:
            self.flush()

    def flush(self):
        if not self.rows:
            return
        path = self.dir / f"part-{uuid.uuid4().hex}.parquet"
        tmp = path.with_suffix(".tmp")
        pq.write_table(pa.Table.from_pylist(self.rows), tmp)
        os.replace(tmp, path)
        self.rows = []


def consolidate(out, order):
    """Merges runs.parquet and the parts into runs.parquet (one row per key, in `order`: the
    campaign's key order, unknown keys last) and removes the parts. Returns the rows."""
    out = pathlib.Path(out)
    rows = read_rows(out)
    rank = {k: i for i, k in enumerate(order)}
    rows.sort(key=lambda r: (rank.get(r["key"], len(rank)), r["key"]))
    if rows:
        tmp = out / "runs.parquet.tmp"
        pq.write_table(pa.Table.from_pylist(rows), tmp)
        os.replace(tmp, out / "runs.parquet")
    for f in (out / "parts").glob("*.parquet"):
        f.unlink()
    return rows


def summarise(out, rows, axes, metrics):
    """summary.parquet / .csv: per grid point the runs, divergence rate and, per numeric metric,
    mean and percentiles."""
    out = pathlib.Path(out)
    by_point = {}
    for r in rows:
        by_point.setdefault(tuple(r[a] for a in axes), []).append(r)
    numeric = [m for m in metrics if m not in ("err_h_quantiles", "diverged")]
    table = []
    for values, rs in sorted(by_point.items(), key=lambda kv: min(r["point"] for r in kv[1])):
        s = dict(zip(axes, values))
        s["runs"] = len(rs)
        if "diverged" in metrics:
            s["diverged_rate"] = float(np.mean([bool(r["diverged"]) for r in rs]))
        for m in numeric:
            x = np.array([r[m] for r in rs], dtype=float)
            x = x[np.isfinite(x)]
            s[f"{m}_mean"] = float(x.mean()) if x.size else float("nan")
            for p in PERCENTILES:
                s[f"{m}_p{p}"] = float(np.percentile(x, p)) if x.size else float("nan")
        table.append(s)
    t = pa.Table.from_pylist(table)
    pq.write_table(t, out / "summary.parquet")
    import pyarrow.csv as pacsv

    pacsv.write_csv(t, out / "summary.csv")
    return table
