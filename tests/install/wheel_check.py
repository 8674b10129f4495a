"""The staged wheel root of wheel_test.cmake, used as a user's interpreter would use an installed
wheel: run with PYTHONPATH = the wheel root only, in an empty environment, from a directory
outside the source tree.

Usage: python3 wheel_check.py WHEEL_ROOT VERSION CLI
Checks that `import featurelines` loads the staged package (not the build tree or an install
under /usr/local), that its version is pyproject's, and that extract() on a generated part gives
the same files as the command-line tool of the main build, from the path and from arrays.
"""
import json
import os
import pathlib
import subprocess
import sys

root, version, cli = pathlib.Path(sys.argv[1]).resolve(), sys.argv[2], sys.argv[3]

import featurelines as fl  # noqa: E402

where = pathlib.Path(fl.__file__).resolve()
assert where.is_relative_to(root), f"imported {where}, not from the wheel root {root}"
assert pathlib.Path(fl._core.__file__).resolve().is_relative_to(root), fl._core.__file__
assert fl.__version__ == version, f"module version {fl.__version__} != pyproject's {version}"
import featurelines.dask  # noqa: E402,F401  (imports distributed only when called)


def run(*args):
    p = subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return p


def same_files(a, b, stem, same_input=True):
    for suffix in (".vertices.ply", ".lines.obj"):
        assert (a / (stem + suffix)).read_bytes() == (b / (stem + suffix)).read_bytes(), suffix
    ja = json.loads((a / (stem + ".lines.json")).read_text())
    jb = json.loads((b / (stem + ".lines.json")).read_text())
    ta, tb = list(ja.pop("timings_ms")), list(jb.pop("timings_ms"))
    if not same_input:  # from arrays nothing is read
        ta.remove("read")
    assert ta == tb, (ta, tb)
    if not same_input:
        assert jb.pop("input") == "<array>"
        ja.pop("input")
    assert ja == jb, "lines.json differs"
    return ja


work = pathlib.Path.cwd()
# The generated part: sharp edges, fillets, a through hole (both continuities, both kinds).
run("generate", "sample", "--resolution", "8", "-o", work / "sample.ply")
run("extract", work / "sample.ply", "-o", work / "cli", "-q")
fl.extract(work / "sample.ply").write(work / "py", "sample")
doc = same_files(work / "cli", work / "py", "sample")
V, F = fl.read_mesh(work / "sample.ply")
fl.extract(V, F).write(work / "arr", "sample")
same_files(work / "cli", work / "arr", "sample", same_input=False)
kinds = {(l["continuity"], l["kind"]) for l in doc["lines"]}
assert len(doc["lines"]) >= 5 and {("C0", "convex"), ("C1", "convex"), ("C1", "concave")} <= kinds, kinds

# Errors keep the CLI's messages through the installed module.
try:
    fl.extract(V, F, ring=9)
    raise AssertionError("ring=9 accepted")
except ValueError as e:
    assert str(e) == "ring must be in [1, 4], got 9", e
p = subprocess.run([cli, "extract", work / "sample.ply", "-o", work / "bad", "--ring", "9"],
                   capture_output=True, text=True)
assert p.returncode != 0 and "ring must be in [1, 4], got 9" in p.stderr, p.stderr
print(f"wheel ok: {len(doc['lines'])} lines, identical to the CLI; {where}")
