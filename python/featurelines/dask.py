"""Run extract over many meshes on a Dask cluster (``python3-dask``, ``python3-distributed``).

    from distributed import Client, LocalCluster
    from featurelines.dask import extract_many

    if __name__ == "__main__":   # worker processes re-import the script
        with Client(LocalCluster(n_workers=4, threads_per_worker=1)) as client:
            report = extract_many(paths, "out", client=client, mode="auto")

Each mesh is one task: the worker reads it, runs the method and writes OUTDIR/STEM/ exactly as
``featurelines batch`` does (the three files of ``featurelines extract``); the records it returns
have the keys of batch's report.jsonl and are gathered into OUTDIR/report.jsonl. A failed mesh
is a record with status "error" and the message; the others go on. The workers need the
featurelines module importable (the same install or PYTHONPATH) and OUTDIR on a shared file
system. See docs/scale.md.
"""
from __future__ import annotations

import json
import os
import time
from collections import Counter
from typing import Any, Iterable

import featurelines as _fl

_MESH_EXTENSIONS = {".ply", ".stl", ".off", ".obj"}


def _stems(paths: list[str]) -> list[str]:
    # As `featurelines batch`: the file's stem, made unique by -2, -3, ... in input order.
    used: Counter[str] = Counter()
    out = []
    for p in paths:
        stem = os.path.splitext(os.path.basename(p))[0] or "mesh"
        used[stem] += 1
        out.append(stem if used[stem] == 1 else f"{stem}-{used[stem]}")
    return out


def extract_one(path: str, outdir: str, stem: str, mode: str = "auto", **params: Any) -> dict:
    """Extracts one mesh file into OUTDIR/STEM/ and returns its report record (never raises
    for a bad mesh: the error is in the record)."""
    start = time.perf_counter()
    record: dict[str, Any] = {"input": path, "stem": stem, "mode": mode}
    try:
        r = _fl.extract(path, mode=mode, **params)
        r.write(os.path.join(outdir, stem), stem)
    except (ValueError, OSError, MemoryError) as e:
        record.update(status="error", error=str(e) if not isinstance(e, MemoryError) else "out of memory")
        return record
    timings = {k: round(v, 3) for k, v in r.timings_ms.items()}
    timings["total"] = round(sum(r.timings_ms.values()), 3)
    c0 = sum(l.continuity == "C0" for l in r.lines)
    record.update(status="ok", error=None, method="tensor", vertices=r.n_vertices, faces=r.n_faces,
                  lines=len(r.lines), lines_C0=c0, lines_C1=len(r.lines) - c0,
                  points=r.counts["points"], warnings=r.warnings, timings_ms=timings,
                  wall_ms=round((time.perf_counter() - start) * 1e3, 3))
    return record


def mesh_paths(inputs: Iterable[str]) -> list[str]:
    """Mesh files of the inputs: files as they are, directories walked (sorted), as batch does."""
    out: list[str] = []
    for i in inputs:
        if os.path.isdir(i):
            found = []
            for root, _, files in os.walk(i):
                found += [os.path.join(root, f) for f in files
                          if os.path.splitext(f)[1].lower() in _MESH_EXTENSIONS]
            out += sorted(found)
        else:
            out.append(i)
    return out


def extract_many(paths: Iterable[str], outdir: str, client=None, mode: str = "auto",
                 **params: Any) -> list[dict]:
    """Maps extract_one over ``paths`` (files or directories) with a Dask ``client`` (default:
    the current distributed client, else a local one that is closed at the end), writes the
    gathered records to OUTDIR/report.jsonl in input order and returns them."""
    from distributed import Client, get_client

    paths = mesh_paths(paths)
    if not paths:
        raise ValueError("extract_many: no mesh files in the inputs")
    for name in params:  # a bad keyword fails here, not on every worker
        if name not in {p["name"] for p in _fl.parameters()}:
            raise TypeError(f"unknown parameter '{name}'")
    os.makedirs(outdir, exist_ok=True)
    own = None
    if client is None:
        try:
            client = get_client()
        except ValueError:
            client = own = Client(processes=False, dashboard_address=None)
    try:
        stems = _stems(paths)
        futures = client.map(extract_one, paths, [outdir] * len(paths), stems,
                             [mode] * len(paths), pure=False, **params)
        records = client.gather(futures)
    finally:
        if own is not None:
            own.close()
    report = os.path.join(outdir, "report.jsonl")
    tmp = report + ".tmp"
    with open(tmp, "w") as f:
        for rec in records:
            f.write(json.dumps(rec, sort_keys=True) + "\n")
    os.replace(tmp, report)
    return records
