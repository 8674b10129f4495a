# docs/python.md's tutorial runs as written (in a temporary directory, with ../shared/data
# pointing at the public meshes), and so does the figure script of python/examples/.
import contextlib
import io
import os
import pathlib
import re
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def python_blocks():
    text = (ROOT / "docs" / "python.md").read_text()
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


def test_the_tutorial_runs(shared_data, tmp_path, monkeypatch):
    blocks = python_blocks()
    assert len(blocks) >= 4
    monkeypatch.chdir(tmp_path)
    namespace = {}
    ran = 0
    for code in blocks:
        # trimesh and Open3D are not Debian packages: the mesh-object path is tested with
        # stand-ins in test_featurelines.py.
        if "import trimesh" in code or "import open3d" in code:
            continue
        code = code.replace("../shared/data/", f"{shared_data}/")
        with contextlib.redirect_stdout(io.StringIO()):
            exec(compile(code, "docs/python.md", "exec"), namespace)
        ran += 1
    assert ran >= 4
    assert (tmp_path / "out" / "fandisk.lines.json").is_file()
    assert (tmp_path / "box.truth.json").is_file()


def test_the_figure_example_runs(shared_data, tmp_path):
    pytest.importorskip("matplotlib", reason="python3-matplotlib not installed")
    env = dict(os.environ, MPLCONFIGDIR=str(tmp_path / "mpl"))
    p = subprocess.run([sys.executable, str(ROOT / "python/examples/fandisk_figure.py"),
                        str(shared_data / "fandisk.obj"), str(tmp_path / "f.png")],
                       capture_output=True, text=True, env=env)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
