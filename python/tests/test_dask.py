# featurelines.dask on a distributed.LocalCluster of 2 worker processes over the public meshes,
# every output checked against `featurelines batch` (which writes what `extract` writes).
import json
import subprocess

import pytest

distributed = pytest.importorskip("distributed", reason="python3-distributed not installed")

from featurelines.dask import extract_many  # noqa: E402


def test_extract_many_on_a_local_cluster_matches_the_cli(cli, shared_data, tmp_path):
    corrupt = tmp_path / "corrupt.off"
    corrupt.write_bytes((shared_data / "crank.off").read_bytes()[:3000])
    inputs = [str(shared_data), str(corrupt)]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        records = extract_many(inputs, str(tmp_path / "dask"), client=client)
    p = subprocess.run([cli, "batch", *inputs, "-o", str(tmp_path / "cli"), "-q"], capture_output=True, text=True)
    assert p.returncode == 1, p.stderr  # the corrupt file fails
    theirs = {json.loads(l)["input"]: json.loads(l) for l in (tmp_path / "cli/report.jsonl").read_text().splitlines()}
    ours = {json.loads(l)["input"]: json.loads(l) for l in (tmp_path / "dask/report.jsonl").read_text().splitlines()}
    assert [r["input"] for r in records] == list(ours)
    assert set(ours) == set(theirs) and len(ours) >= 13
    assert ours[str(corrupt)]["status"] == "error" and theirs[str(corrupt)]["status"] == "error"
    assert ours[str(corrupt)]["error"] == theirs[str(corrupt)]["error"]
    n_ok = 0
    for path, rec in ours.items():
        if rec["status"] != "ok":
            continue
        n_ok += 1
        stem = rec["stem"]
        assert theirs[path]["stem"] == stem and theirs[path]["lines"] == rec["lines"]
        a, b = tmp_path / "dask" / stem, tmp_path / "cli" / stem
        for suffix in (".vertices.ply", ".lines.obj"):
            assert (a / (stem + suffix)).read_bytes() == (b / (stem + suffix)).read_bytes(), path
        ja, jb = (json.loads((d / (stem + ".lines.json")).read_text()) for d in (a, b))
        ja.pop("timings_ms"), jb.pop("timings_ms")
        assert ja == jb, path
    assert n_ok == len(ours) - 1
