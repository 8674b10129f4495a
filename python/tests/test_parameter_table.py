# The one parameter table (src/parameters.cpp) drives the CLI flags, the Python keywords, the
# validation and the "parameters" object of lines.json: for every entry, the flag exists on
# `extract` and `batch`, a valid non-default value given as a flag and as a keyword is recorded
# as given in both, and an out-of-range value fails with the same one-line message in both.
import json
import math
import subprocess

import pytest

import featurelines as fl

PARAMS = fl.parameters()


def valid(p, v):
    lo_ok = v > p["min"] if p["min_open"] else v >= p["min"]
    hi_ok = v < p["max"] if p["max_open"] else v <= p["max"]
    return lo_ok and hi_ok and (p["type"] != "int" or v == int(v))


def other_value(p):
    """A valid value other than the CAD default."""
    d = p["default"]
    if p["type"] == "bool":
        return not d
    if p["type"] == "int":
        cands = [d + 1, d - 1]
    else:
        cands = [d * 1.25, d * 0.8, d + 0.5, d - 0.5, (p["min"] + p["max"]) / 2]
    return next(v for v in cands if v != d and valid(p, v))


def bad_value(p):
    """An out-of-range value (above the maximum, else below the minimum)."""
    if math.isfinite(p["max"]):
        return p["max"] + (0 if p["max_open"] else 1)
    return p["min"] - (0 if p["min_open"] else 1)


def text(p, v):
    if p["type"] == "bool":
        return "true" if v else "false"
    if p["type"] == "int":
        return str(int(v))
    return repr(float(v))


@pytest.fixture(scope="module")
def mesh(tmp_path_factory):
    d = tmp_path_factory.mktemp("table")
    V, F, _, _ = fl.generate("cube", resolution=3)
    fl.write_mesh(d / "cube.ply", V, F)
    return d / "cube.ply", V, F


def cli_params(cli, path, outdir, *flags):
    p = subprocess.run([cli, "extract", str(path), "-o", str(outdir), "-q", "--mode", "cad", *flags],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return json.loads((outdir / (path.stem + ".lines.json")).read_text())["parameters"]


def test_every_entry_is_a_flag_of_extract_and_batch(cli):
    for cmd in ("extract", "batch"):
        help_text = subprocess.run([cli, cmd, "--help"], capture_output=True, text=True).stdout
        for p in PARAMS:
            assert p["flag"] in help_text, (cmd, p["flag"])


def test_the_dump_holds_exactly_the_recorded_entries(cli, mesh, tmp_path):
    path, V, F = mesh
    recorded = {p["name"] for p in PARAMS if p["recorded"]}
    segmentation = {p["name"] for p in PARAMS if p["segmentation"]}
    assert {"segment_band_width", "chamfer_aspect", "fit_huber_k"} <= segmentation
    assert "crease_angle_deg" not in segmentation and segmentation <= recorded
    # Without --segment the segmentation's parameters did not run and are not listed.
    dumped = cli_params(cli, path, tmp_path / "cli")
    assert set(dumped) == recorded - segmentation
    assert fl.extract(V, F, mode="cad").params == dumped
    # With it, every recorded entry.
    segmented = cli_params(cli, path, tmp_path / "seg", "--segment")
    assert set(segmented) == recorded
    assert fl.extract(V, F, mode="cad", segment=True).params == segmented
    # The CAD defaults of the table are what runs with no flags.
    assert all(segmented[p["name"]] == p["default"] for p in PARAMS if p["recorded"])


@pytest.mark.parametrize("p", PARAMS, ids=[p["name"] for p in PARAMS])
def test_flag_and_keyword_set_the_same_value(cli, mesh, tmp_path, p):
    path, V, F = mesh
    v = other_value(p)
    # A segmentation parameter is recorded where segmentation runs.
    seg = ["--segment"] if p["segmentation"] else []
    dumped = cli_params(cli, path, tmp_path / "cli", *seg, p["flag"], text(p, v))
    ours = fl.extract(V, F, mode="cad", segment=p["segmentation"], **{p["name"]: v}).params
    assert ours == dumped
    if p["recorded"]:
        assert dumped[p["name"]] == v
    else:  # a shorthand: it changed some recorded field
        assert dumped != fl.extract(V, F, mode="cad").params


@pytest.mark.parametrize("p", [p for p in PARAMS if p["type"] != "bool"],
                         ids=[p["name"] for p in PARAMS if p["type"] != "bool"])
def test_out_of_range_fails_with_the_same_message(cli, mesh, tmp_path, p):
    path, V, F = mesh
    v = bad_value(p)
    with pytest.raises(ValueError) as e:
        fl.extract(V, F, **{p["name"]: v})
    message = str(e.value)
    assert message.startswith(p["name"] + " must be in "), message
    r = subprocess.run([cli, "extract", str(path), "-o", str(tmp_path / "bad"), p["flag"], text(p, v)],
                       capture_output=True, text=True)
    assert r.returncode != 0 and message in r.stderr, (message, r.stderr)
    assert not (tmp_path / "bad").exists() or not any((tmp_path / "bad").iterdir())
