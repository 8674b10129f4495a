# The Python module against analytic expectations and against the CLI on the same mesh.
import json
import os
import signal
import subprocess
import threading

import numpy as np
import pytest

import featurelines as fl


def cube(n=6):
    V, F, curves, e = fl.generate("cube", resolution=n)
    return V, F, curves, e


def test_cube_gives_twelve_convex_sharp_lines():
    V, F, curves, _ = fl.generate("cube")
    assert len(curves) == 12
    r = fl.extract(V, F)
    assert len(r.lines) == 12
    assert all(l.continuity == "C0" and l.kind == "convex" and l.cause == "sharp" for l in r.lines)
    assert r.counts["corner"] == 8
    # Per-vertex arrays: one row per input vertex, read-only views.
    assert r.normals.shape == (len(V), 3) and r.normals.dtype == np.float64
    assert r.k1.shape == (len(V),) and r.saliency.dtype == np.uint8
    assert r.convexity.dtype == np.int8 and r.feature.dtype == np.uint8
    assert not r.k1.flags.writeable
    assert np.allclose(np.linalg.norm(r.normals, axis=1), 1.0)
    # Every line point lies on the cube's surface, i.e. on an edge: two coordinates at +-1.
    for l in r.lines:
        assert l.points.shape[1] == 3
        on_edge = (np.abs(np.abs(l.points) - 1.0) < 1e-9).sum(axis=1)
        assert (on_edge >= 2).all()
    assert set(r.params) >= {"crease_angle_deg", "junction_reach", "sharp_edge_link_angle_deg"}
    assert r.params["crease_angle_deg"] == 45.0 and r.params["smooth"] is False
    assert "normal_tensor" in r.timings_ms and all(v >= 0 for v in r.timings_ms.values())


def test_inside_out_cube_is_concave_and_arrays_outlive_the_result():
    V, F, _, _ = fl.generate("cube", inside_out=True)
    r = fl.extract(V, F)
    kinds = {l.kind for l in r.lines}
    k1 = r.k1
    lines = r.lines
    del r  # the views keep the C++ result alive
    assert kinds == {"concave"}
    assert k1.shape == (len(V),) and np.isfinite(k1).all()
    assert len(lines) == 12 and lines[0].points.shape[1] == 3


def test_sphere_curvature_is_one_over_radius():
    V, F, _, _ = fl.generate("sphere")  # radius 1, 4 subdivisions
    r = fl.extract(V, F)
    assert np.median(r.k1) == pytest.approx(1.0, rel=0.02)
    assert np.median(r.k2) == pytest.approx(1.0, rel=0.02)
    assert len(r.lines) == 0


def test_mesh_objects_with_vertices_and_faces_or_triangles():
    V, F, _, _ = cube()

    class TrimeshLike:
        vertices, faces = V, F

    class Open3dLike:
        vertices, triangles = V.tolist(), F.astype(np.int32)

    a = fl.extract(TrimeshLike())
    b = fl.extract(Open3dLike())
    c = fl.extract(V, F.astype(np.int64))
    assert len(a.lines) == len(b.lines) == len(c.lines) == 12
    assert np.array_equal(a.k1, b.k1) and np.array_equal(a.k1, c.k1)


def test_keywords_set_parameters_and_mode():
    V, F, _, _ = cube()
    r = fl.extract(V, F, crease_angle_deg=30, min_length=6, ring=2)
    assert r.params["crease_angle_deg"] == 30.0
    assert r.params["sharp_edge_link_angle_deg"] == 30.0  # follows the crease angle
    assert r.params["min_length"] == 6.0
    assert r.params["curvature_ring"] == 2 and r.params["detection_ring"] == 2
    n = fl.extract(V, F, mode="noisy")
    assert n.params["smooth"] is True and n.params["smooth_iterations"] == 10
    assert n.params["smooth_ring"] == 2
    off = fl.extract(V, F, mode="noisy", smooth_iterations=0)
    assert off.params["smooth"] is False
    names = {p["name"] for p in fl.parameters()}
    assert {"ring", "gap_ratio", "junction_reach"} <= names
    assert fl.modes() == ["auto", "cad", "noisy"]
    # The default is auto: a clean cube is a clean tessellation, so the CAD path runs unsmoothed.
    assert r.mode["requested"] == "auto" and r.mode["path"] == "cad"
    assert r.mode["smoothing_iterations"] == 0 and r.mode["noise_estimate"] < 0.01
    assert n.mode == {"requested": "noisy", "path": "noisy", "noise_estimate": None,
                      "smoothing_iterations": 10, "ring": 2}


def test_auto_mode_takes_the_noisy_path_on_a_noisy_part():
    V, F, _, _ = fl.generate("rounded-box", tess="irregular", noise=0.2, seed=2)
    r = fl.extract(V, F)
    assert r.mode["path"] == "noisy" and r.mode["smoothing_iterations"] == 10
    # The generator's noise 0.2 is the level the estimate reports (within the 25 %).
    assert abs(r.mode["noise_estimate"] - 0.2) < 0.05


@pytest.mark.parametrize("kwargs, message", [
    ({"crease_angle_deg": 200}, "crease_angle_deg must be in (0, 180), got 200"),
    ({"ring": 9}, "ring must be in [1, 4], got 9"),
    ({"ring": 1.5}, "ring must be an integer, got 1.5"),
    ({"gap_ratio": 1}, "gap_ratio must be in (1, 1000], got 1"),
    ({"mode": "fast"}, "unknown mode 'fast' (expected auto, cad, noisy)"),
])
def test_bad_parameters_raise_value_error_with_the_cli_message(kwargs, message):
    V, F, _, _ = cube()
    with pytest.raises(ValueError) as e:
        fl.extract(V, F, **kwargs)
    assert str(e.value) == message


def test_unknown_keyword_is_a_type_error():
    V, F, _, _ = cube()
    with pytest.raises(TypeError, match="gap_ratio"):
        fl.extract(V, F, gap_ration=3)


def test_bad_arrays_raise_value_error():
    V, F, _, _ = cube()
    with pytest.raises(ValueError, match="vertices must be an \\(n, 3\\) array"):
        fl.extract(V[:, :2], F)
    bad = F.copy()
    bad[3, 1] = len(V)
    with pytest.raises(ValueError, match=f"face 3: vertex index {len(V)} out of range"):
        fl.extract(V, bad)
    with pytest.raises(ValueError, match="integer"):
        fl.extract(V, F.astype(float))
    nan = V.copy()
    nan[0, 0] = np.nan
    with pytest.raises(ValueError, match="vertex 0: coordinate is not finite"):
        fl.extract(nan, F)


def test_io_errors_are_os_errors_and_malformed_files_value_errors(tmp_path):
    with pytest.raises(OSError, match="missing.ply"):
        fl.read_mesh(tmp_path / "missing.ply")
    (tmp_path / "broken.off").write_text("OFF\n4 2 0\n0 0 0\n1 0 0\n")
    with pytest.raises(ValueError, match="broken.off"):
        fl.extract(tmp_path / "broken.off")


def test_unusable_or_out_of_scale_meshes_name_the_file(tmp_path):
    # Session 13 sweep: build_mesh's errors carry the path, as the readers' do, and say why.
    faces = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"
    point = tmp_path / "point.off"
    point.write_text("OFF\n4 4 0\n1 2 3\n1 2 3\n1 2 3\n1 2 3\n" + faces)
    with pytest.raises(ValueError) as e:
        fl.extract(point)
    assert str(e.value) == (f"{point}: mesh has no usable faces: all 4 faces are degenerate "
                            "(a repeated corner or zero area); all vertices are at one point")
    huge = tmp_path / "huge.off"
    huge.write_text("OFF\n4 4 0\n0 0 0\n1e100 0 0\n0 1e100 0\n0 0 1e100\n" + faces)
    with pytest.raises(ValueError, match="huge.off: coordinates reach 1e\\+100: beyond 1e50"):
        fl.extract(huge)
    # A UTF-8 byte-order mark is skipped: the tetrahedron keeps its first vertex.
    bom = tmp_path / "bom.obj"
    bom.write_bytes(b"\xef\xbb\xbfv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n")
    V, F = fl.read_mesh(bom)
    assert V.shape == (4, 3) and F.shape == (4, 3) and V[0].tolist() == [0, 0, 0]


def test_read_write_mesh_round_trip(tmp_path):
    V, F, _, _ = cube()
    fl.write_mesh(tmp_path / "c.ply", V, F)
    V2, F2 = fl.read_mesh(tmp_path / "c.ply")
    assert np.array_equal(V, V2) and np.array_equal(F, F2) and F2.dtype == np.uint32


def run_cli(cli, *args):
    p = subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return p


def same_files(a_dir, b_dir, stem):
    for suffix in (".vertices.ply", ".lines.obj"):
        assert (a_dir / (stem + suffix)).read_bytes() == (b_dir / (stem + suffix)).read_bytes(), suffix
    a = json.loads((a_dir / (stem + ".lines.json")).read_text())
    b = json.loads((b_dir / (stem + ".lines.json")).read_text())
    # Wall times differ from run to run; the stage names do not.
    assert list(a.pop("timings_ms")) == list(b.pop("timings_ms"))
    assert a == b


def test_files_identical_to_the_cli_on_a_generated_part(cli, tmp_path):
    V, F, _, _ = fl.generate("sample", resolution=8)
    fl.write_mesh(tmp_path / "sample.ply", V, F)
    run_cli(cli, "extract", tmp_path / "sample.ply", "-o", tmp_path / "cli", "-q", "--gap-ratio", "2.5")
    fl.extract(tmp_path / "sample.ply", gap_ratio=2.5).write(tmp_path / "py", "sample")
    same_files(tmp_path / "cli", tmp_path / "py", "sample")
    # From arrays the per-vertex and line files are the same; lines.json differs only in "input".
    V2, F2 = fl.read_mesh(tmp_path / "sample.ply")
    fl.extract(V2, F2, gap_ratio=2.5).write(tmp_path / "arr", "sample")
    assert (tmp_path / "arr/sample.lines.obj").read_bytes() == (tmp_path / "cli/sample.lines.obj").read_bytes()
    assert (tmp_path / "arr/sample.vertices.ply").read_bytes() == (tmp_path / "cli/sample.vertices.ply").read_bytes()


@pytest.mark.parametrize("name, args", [("fandisk.obj", []), ("fandisk_noisy0.3.obj", ["--noisy"])])
def test_files_identical_to_the_cli_on_fandisk(cli, shared_data, tmp_path, name, args):
    mesh = shared_data / name
    run_cli(cli, "extract", mesh, "-o", tmp_path / "cli", "-q", *args)
    r = fl.extract(mesh, mode="noisy" if args else "auto")
    r.write(tmp_path / "py", mesh.stem)
    same_files(tmp_path / "cli", tmp_path / "py", mesh.stem)
    cli_json = json.loads((tmp_path / "cli" / (mesh.stem + ".lines.json")).read_text())
    assert len(r.lines) == len(cli_json["lines"]) > 0
    # From numpy arrays (the target): the same .vertices.ply and .lines.obj byte for
    # byte, and lines.json the same but for "input" and the reader's own warnings.
    V, F = fl.read_mesh(mesh)
    fl.extract(np.array(V), np.array(F, dtype=np.int64), mode="noisy" if args else "auto").write(
        tmp_path / "np", mesh.stem)
    for suffix in (".vertices.ply", ".lines.obj"):
        assert (tmp_path / "np" / (mesh.stem + suffix)).read_bytes() == \
            (tmp_path / "cli" / (mesh.stem + suffix)).read_bytes(), suffix
    np_json = json.loads((tmp_path / "np" / (mesh.stem + ".lines.json")).read_text())
    assert np_json.pop("input") == "<array>" and cli_json.pop("input") == str(mesh)
    np_json.pop("timings_ms"), cli_json.pop("timings_ms")
    # The mesh's warnings are in both; the file reader's (e.g. OBJ comments) only with a path.
    assert set(np_json.pop("warnings")) <= set(cli_json.pop("warnings"))
    assert np_json == cli_json


def test_evaluate_matches_the_cli(cli, tmp_path):
    V, F, curves, e = fl.generate("rounded-box", resolution=8, truth=tmp_path / "t.json")
    r = fl.extract(V, F)
    ours = fl.evaluate(tmp_path / "t.json", r)
    fl.write_mesh(tmp_path / "rb.ply", V, F)
    run_cli(cli, "extract", tmp_path / "rb.ply", "-o", tmp_path / "out", "-q")
    p = run_cli(cli, "evaluate", tmp_path / "t.json", tmp_path / "out/rb.lines.json", "--json")
    theirs = json.loads(p.stdout)
    assert ours["recall"] == pytest.approx(theirs["recall"], abs=1e-12)
    assert ours["precision"] == pytest.approx(theirs["precision"], abs=1e-12)
    assert ours["recall"] > 0.9
    # The truth curves themselves score perfect recall and precision.
    self_score = fl.evaluate(curves, curves, mean_edge_length=e)
    assert self_score["recall"] == pytest.approx(1.0) and self_score["precision"] == pytest.approx(1.0)


def test_ctrl_c_interrupts_a_long_extract():
    V, F, _, _ = fl.generate("sample", resolution=60)  # ~500K faces, noisy path: seconds
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        fl.extract(V, F, mode="noisy")
    timer.join()
    # Python's handler is back and the cancel flag cleared: the next call runs normally.
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    assert len(fl.extract(*cube()[:2]).lines) == 12


def test_gil_is_released_during_extract():
    V, F, _, _ = fl.generate("sample", resolution=24)
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(1)
            stop.wait(0.005)

    t = threading.Thread(target=count)
    t.start()
    before = len(ticks)
    fl.extract(V, F, mode="noisy")
    during = len(ticks) - before
    stop.set()
    t.join()
    assert during >= 5  # the other thread ran while extract worked


def test_no_memory_growth_over_many_calls():
    V, F, _, _ = cube(4)

    def rss_kb():
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])

    for _ in range(50):  # warm-up: allocator pools, TBB workers
        r = fl.extract(V, F)
        r.lines, r.k1
    start = rss_kb()
    for _ in range(1000):
        r = fl.extract(V, F)
        r.lines, r.k1
    grown = rss_kb() - start
    assert grown < 4096, f"RSS grew by {grown} KiB over 1000 calls"


def test_every_parameter_is_documented():
    import pathlib
    doc = (pathlib.Path(__file__).resolve().parents[2] / "docs" / "formats.md").read_text()
    for p in fl.parameters():
        assert f"`{p['name']}" in doc and f"`{p['flag']}`" in doc, p["name"]


def test_segment_returns_the_regions_of_the_revolved_part(tmp_path):
    # The flanged ring (aligned): nine truth faces, two fillets (r 0.2 and 0.25, docs/generator.md).
    V, F, _, _ = fl.generate("revolved")
    r = fl.extract(V, F, segment=True)
    reg = r.regions
    assert reg["format"] == "featurelines.regions/1"
    assert reg["face_region"].shape == (len(F),) and reg["face_region"].dtype == np.int32
    assert len(reg["regions"]) == 9
    assert int(reg["face_region"].max()) == 8
    fillets = sorted(round(x["fillet"]["radius"], 3) for x in reg["regions"] if x["fillet"])
    assert fillets == [0.2, 0.25]
    assert {x["type"] for x in reg["regions"]} >= {"plane", "cylinder", "torus"}
    assert fl.extract(V, F).regions is None
    # A segmentation parameter is a keyword (and checked like the CLI flag).
    assert fl.extract(V, F, segment=True, segment_band_width=0.5).params["segment_band_width"] == 0.5
    with pytest.raises(ValueError, match="segment_band_width"):
        fl.extract(V, F, segment=True, segment_band_width=0)
    # write() adds STEM.regions.json, and colours by region on request.
    r.write(tmp_path, "ring", colors="regions")
    on_disk = json.loads((tmp_path / "ring.regions.json").read_text())
    assert on_disk["face_region"] == reg["face_region"].tolist()
    with pytest.raises(ValueError, match="segment=True"):
        fl.extract(V, F).write(tmp_path, "plain", colors="regions")
