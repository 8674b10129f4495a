#!/usr/bin/python3
"""The measurements of docs/scale.md and docs/python.md ("Costs"), side by side in one run.

    /usr/bin/python3 scripts/scale_timings.py build/featurelines ../shared/data [--reps 3]
    PYTHONPATH=build/python /usr/bin/python3 scripts/scale_timings.py build/featurelines ../shared/data --python

Batch (the issue's targets): the meshes of DATA_DIR, those of DATA_DIR/abc and a truncated OFF
file, each run as one `featurelines extract` process (summed) and as one `featurelines batch`
with --jobs 1 and --jobs 2, in the default mode (auto) unless --mode is given; the three runs are
interleaved (with --dask also extract_many on a LocalCluster of 2 worker processes), rotating
their order, REPS times, and the medians printed. Per-mesh overhead of
batch: `wall_ms - timings_ms.total` of its report. With --python: the module's per-call
overhead (wall time of extract(V, F) over the C++ stages it reports) on ~120K-face parts, and the
resident size over 1,000 calls on a small mesh. Prints timings only; it asserts nothing but
that every good mesh succeeded and the corrupt one failed.
"""
import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

MESH = {".ply", ".stl", ".off", ".obj"}


def inputs_of(data, tmp):
    public = sorted(p for p in data.iterdir() if p.suffix.lower() in MESH)
    abc = sorted(p for p in (data / "abc").iterdir() if p.suffix.lower() in MESH)
    corrupt = tmp / "corrupt.off"
    corrupt.write_bytes((data / "crank.off").read_bytes()[:3000])
    return [str(p) for p in public + abc] + [str(corrupt)], str(corrupt)


def run(cmd):
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    return time.perf_counter() - t, p


def singles(cli, inputs, out, mode):
    total, per = 0.0, {}
    for x in inputs:
        wall, _ = run([cli, "extract", x, "-o", str(out), "-q", "--mode", mode])
        total += wall
        per[x] = wall
    return total, per


def batch(cli, inputs, out, jobs, mode):
    wall, p = run([cli, "batch", *inputs, "-o", str(out), "-q", "--jobs", str(jobs), "--mode", mode])
    report = [json.loads(line) for line in (out / "report.jsonl").read_text().splitlines()]
    return wall, p.returncode, report


def batch_section(args):
    with tempfile.TemporaryDirectory() as t:
        tmp = pathlib.Path(t)
        inputs, corrupt = inputs_of(pathlib.Path(args.data), tmp)
        walls = {"singles": [], "j1": [], "j2": []}
        client = None
        if args.dask:  # a LocalCluster of 2 processes x 1 thread, started before the timings
            import distributed
            from featurelines.dask import extract_many
            cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                               dashboard_address=None)
            client = distributed.Client(cluster)
            walls["dask"] = []
        per_single = {x: [] for x in inputs}
        overhead = {}  # input -> [wall_ms - total] over the runs of --jobs 1
        faces, paths, batch_ms, read_share = {}, {}, {}, {}
        for rep in range(args.reps):
            order = list(walls)
            order = order[rep % len(order):] + order[:rep % len(order)]
            for what in order:
                out = tmp / f"{what}-{rep}"
                if what == "dask":
                    t = time.perf_counter()
                    records = extract_many(inputs, str(out), client=client, mode=args.mode)
                    walls["dask"].append(time.perf_counter() - t)
                    assert [r["input"] for r in records if r["status"] != "ok"] == [corrupt]
                    continue
                if what == "singles":
                    total, per = singles(args.cli, inputs, out, args.mode)
                    walls["singles"].append(total)
                    for x, w in per.items():
                        per_single[x].append(w)
                    continue
                wall, rc, report = batch(args.cli, inputs, out, 1 if what == "j1" else 2, args.mode)
                walls[what].append(wall)
                ok = [r for r in report if r["status"] == "ok"]
                bad = [r for r in report if r["status"] != "ok"]
                assert rc == 1 and len(report) == len(inputs), (rc, len(report))
                assert [r["input"] for r in bad] == [corrupt], bad
                if what == "j1":
                    for r in ok:
                        overhead.setdefault(r["input"], []).append(r["wall_ms"] - r["timings_ms"]["total"])
                        faces[r["input"]] = r["faces"]
                        paths[r["input"]] = r["path"]
                        batch_ms.setdefault(r["input"], []).append(r["wall_ms"])
                        read_share.setdefault(r["input"], []).append(
                            r["timings_ms"]["read"] / r["timings_ms"]["total"])
                if rep == 0 and what == "j1":
                    print(f"corrupt file: {bad[0]['error']}")
        med = {k: statistics.median(v) for k, v in walls.items()}
        n_faces = sum(faces.values())
        print(f"{len(inputs)} inputs ({len(inputs) - 1} meshes, {n_faces:,} faces, + 1 corrupt), "
              f"--mode {args.mode}, medians of {args.reps} interleaved runs, "
              f"load average before: {os.getloadavg()[0]:.1f}")
        print(f"  {len(inputs)} x extract, sum      {med['singles']:7.2f} s")
        print(f"  batch --jobs 1              {med['j1']:7.2f} s")
        print(f"  batch --jobs 2              {med['j2']:7.2f} s   target <= 1.2 x sum / 2 = "
              f"{1.2 * med['singles'] / 2:.2f} s")
        if "dask" in med:
            print(f"  extract_many, LocalCluster 2 x 1 {med['dask']:7.2f} s (cluster start-up excluded)")
            client.close()
            cluster.close()
        paths_count = {}
        for p in paths.values():
            paths_count[p] = paths_count.get(p, 0) + 1
        print(f"  paths chosen: {paths_count}")
        print("  per-mesh batch overhead (wall_ms - timings_ms.total, median over runs), 10K-15K faces:")
        for x in sorted(overhead, key=lambda k: faces[k]):
            if 10000 <= faces[x] <= 15000:
                print(f"    {pathlib.Path(x).name:28s} {faces[x]:7,} faces  {paths[x]:5s} "
                      f"{statistics.median(overhead[x]):6.2f} ms   (one extract process: "
                      f"{1000 * statistics.median(per_single[x]):6.1f} ms wall)")
        allov = {x: statistics.median(v) for x, v in overhead.items()}
        print(f"  overhead over all meshes: median {statistics.median(allov.values()):.2f} ms, "
              f"mean {statistics.mean(allov.values()):.2f} ms; largest:")
        for x in sorted(allov, key=allov.get)[-3:]:
            print(f"    {pathlib.Path(x).name:28s} {faces[x]:9,} faces  {paths[x]:5s} {allov[x]:6.2f} ms")
        abc = [x for x in overhead if "/abc/" in x]
        if abc:
            # Per ABC mesh, the batch's own wall time per mesh: from --jobs 1's report.
            per = [statistics.median(batch_ms[x]) for x in abc]
            us = [1000 * statistics.median(batch_ms[x]) / faces[x] for x in abc]
            print(f"  ABC meshes: median {statistics.median(faces[x] for x in abc):,.0f} faces, "
                  f"max {max(faces[x] for x in abc):,}; in batch --jobs 1 median {statistics.median(per):.1f} ms "
                  f"per mesh, {statistics.median(us):.2f} us per face, reading "
                  f"{100 * statistics.median(statistics.median(read_share[x]) for x in abc):.0f} % of it; "
                  f"one extract process median "
                  f"{1000 * statistics.median(statistics.median(per_single[x]) for x in abc):.1f} ms")


def rss_kb():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])


def python_section(args):
    import featurelines as fl
    print(f"featurelines {fl.__version__} from {fl.__file__}")
    cases = [("sample, clean", fl.generate("sample", resolution=args.resolution)[:2]),
             ("sample, noise 0.2", fl.generate("sample", resolution=args.resolution, tess="irregular",
                                               noise=0.2, seed=3)[:2])]
    for name, (V, F) in cases:
        fl.extract(V, F)  # warm-up
        walls, stages, path = [], [], None
        for _ in range(args.reps):
            t = time.perf_counter()
            r = fl.extract(V, F)
            walls.append(1000 * (time.perf_counter() - t))
            stages.append(sum(r.timings_ms.values()))
            path = r.mode["path"]
        w, s = statistics.median(walls), statistics.median(stages)
        over = [100 * (a - b) / b for a, b in zip(walls, stages)]
        print(f"  {name}: {len(F):,} faces, auto -> {path}: extract(V, F) {w:.1f} ms, C++ stages "
              f"{s:.1f} ms, overhead median {statistics.median(over):.2f} % (target <= 5 %)")
    V, F, _, _ = fl.generate("cube", resolution=4)
    for _ in range(50):
        r = fl.extract(V, F)
        r.lines, r.k1
    start = rss_kb()
    for _ in range(1000):
        r = fl.extract(V, F)
        r.lines, r.k1
    print(f"  1,000 calls on a {len(V)}-vertex cube after 50 warm-up calls: resident size "
          f"{start} -> {rss_kb()} KiB ({rss_kb() - start:+d} KiB)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cli")
    ap.add_argument("data")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--mode", default="auto")
    ap.add_argument("--python", action="store_true", help="the module's costs instead of batch")
    ap.add_argument("--dask", action="store_true",
                    help="with the batch runs, featurelines.dask.extract_many on a LocalCluster")
    ap.add_argument("--resolution", type=float, default=40, help="of the generated sample part")
    args = ap.parse_args()
    if args.python:
        python_section(args)
    else:
        batch_section(args)


if __name__ == "__main__":
    sys.exit(main())
