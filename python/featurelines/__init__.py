"""featurelines: surface-feature lines on triangle meshes (Tsuchie & Higashi's normal tensor
framework), from Python.

    >>> import featurelines as fl
    >>> V, F = fl.read_mesh("part.ply")
    >>> r = fl.extract(V, F)                    # or fl.extract("part.ply"), or a trimesh mesh
    >>> [(l.continuity, l.kind, len(l.points)) for l in r.lines][:3]
    >>> r.write("out", "part")                  # the CLI's three files

Every keyword of extract() is a parameter of the method (see ``parameters()`` and
docs/formats.md); ``mode`` is "auto" (the default: the data chooses the path), "cad" or "noisy". Errors raise ValueError
(bad input) or OSError (I/O) with the command-line tool's one-line messages; Ctrl-C interrupts a
long extract with KeyboardInterrupt. The work runs without the GIL.
"""
from __future__ import annotations

import json
import os
from typing import Any

import numpy as np

from . import _core
from ._core import Line, Result

__version__ = _core.__version__
__all__ = ["read_mesh", "write_mesh", "extract", "evaluate", "generate", "parameters", "modes",
           "Line", "Result", "__version__"]

_PARAMETERS = {p["name"]: p for p in _core.parameters()}


def parameters() -> list[dict[str, Any]]:
    """Every parameter of the method: name (the keyword of extract()), CLI flag, type, range,
    meaning, default on the CAD path and with mode="noisy", whether lines.json records it
    ("recorded") and whether it is the segmentation's ("segmentation": recorded only with
    segment=True)."""
    return _core.parameters()


def modes() -> list[str]:
    """The names accepted by extract(mode=...)."""
    return _core.modes()


def read_mesh(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Reads a PLY, STL, OFF or OBJ mesh as (V, F): (n, 3) float64 positions and (m, 3) uint32
    triangles (polygons fan-split; STL vertices welded). Raises OSError if the file cannot be
    read, ValueError if it is malformed."""
    return _core.read_mesh(os.fspath(path))


def write_mesh(path: str | os.PathLike, vertices, faces) -> None:
    """Writes a mesh in the format of the extension (.ply binary, .stl binary, .off, .obj)."""
    _core.write_mesh(os.fspath(path), np.asarray(vertices), np.asarray(faces))


def _mesh_arrays(mesh, faces):
    if faces is not None:
        return np.asarray(mesh), np.asarray(faces)
    if hasattr(mesh, "vertices"):
        # trimesh.Trimesh has .faces; Open3D's TriangleMesh has .triangles.
        tris = getattr(mesh, "faces", None)
        if tris is None:
            tris = getattr(mesh, "triangles", None)
        if tris is None:
            raise ValueError("mesh has .vertices but neither .faces nor .triangles")
        return np.asarray(mesh.vertices), np.asarray(tris)
    if isinstance(mesh, (tuple, list)) and len(mesh) == 2:
        return np.asarray(mesh[0]), np.asarray(mesh[1])
    raise ValueError("expected (vertices, faces) arrays, a mesh object with .vertices and "
                     ".faces/.triangles, or a file path")


def _overrides(params: dict[str, Any]) -> list[tuple[str, float]]:
    out = []
    for name, value in params.items():
        if name not in _PARAMETERS:
            near = [n for n in _PARAMETERS if n.split("_")[0] == name.split("_")[0]]
            hint = f" (did you mean {', '.join(near)}?)" if near else " (see featurelines.parameters())"
            raise TypeError(f"extract() got an unexpected keyword argument '{name}'{hint}")
        if isinstance(value, (bool, np.bool_)):
            value = 1.0 if value else 0.0
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise TypeError(f"{name} must be a number, got {value!r}") from None
        out.append((name, value))
    return out


def extract(mesh, faces=None, *, mode: str = "auto", segment: bool = False, **params) -> Result:
    """Runs the method on a mesh and returns a Result.

    ``mesh`` is an (n, 3) float array of positions with ``faces`` an (m, 3) integer array; or an
    object with ``.vertices`` and ``.faces`` (trimesh) or ``.triangles`` (Open3D); or a path to a
    mesh file (then Result.write() gives byte for byte the files of ``featurelines extract``,
    timings aside). ``mode`` is "auto" (the default, as the CLI: the noise is estimated and
    the path chosen; Result.mode says what ran), "cad" (clean tessellations) or "noisy" (the
    paper's noisy-scan path, ``--noisy``). Each keyword sets one parameter by its lines.json
    name, e.g. ``crease_angle_deg=30``, ``ring=2``, ``min_length=6`` (see parameters()).
    ``segment=True`` also segments the mesh into regions bounded by the lines, with a primitive,
    fillets and chamfers per region (``--segment``): Result.regions, as in STEM.regions.json;
    the segmentation parameters (segment_band_width, split_*, fit_*, ...) are keywords too.

    Raises ValueError for bad input or a parameter out of range, OSError if a file cannot be
    read, KeyboardInterrupt on Ctrl-C, TypeError for an unknown keyword."""
    overrides = _overrides(params)
    if faces is None and isinstance(mesh, (str, os.PathLike)):
        return _core.extract_path(os.fspath(mesh), mode, overrides, bool(segment))
    V, F = _mesh_arrays(mesh, faces)
    return _core.extract_arrays(V, F, mode, overrides, bool(segment))


def evaluate(truth, lines, *, mean_edge_length: float | None = None, tau: float = 1.5) -> dict:
    """Scores ``lines`` against ``truth`` like ``featurelines evaluate --json``: recall,
    precision, f1, kind accuracy, distances in mean edge lengths, per-cause and per-curve recall.

    ``truth`` is a truth file (``featurelines generate --truth``) or a list of Line;
    ``lines`` a lines.json path, a Result or a list of Line. The mean edge length comes from the
    truth file, else from the Result, else must be given."""
    return json.loads(_core.evaluate_json(truth, lines, mean_edge_length or 0.0, tau))


def generate(shape: str, *, resolution: float = 16.0, tess: str = "aligned", noise: float = 0.0,
             seed: int = 1, inside_out: bool = False, truth: str | os.PathLike | None = None):
    """A test shape with exactly known feature curves, as ``featurelines generate``: "cube",
    "rounded-box", "inflection", "revolved", "sample" (parts, at ``resolution`` samples per
    unit, ``tess`` "aligned" or "irregular"), "torus" or "sphere" (their CLI defaults).
    ``noise`` moves every vertex by up to that many mean edge lengths (seeded).

    Returns (V, F, curves, mean_edge_length); writes the truth file too when ``truth`` is a
    path."""
    return _core.generate(shape, float(resolution), tess, float(noise), int(seed), bool(inside_out),
                          os.fspath(truth) if truth is not None else "")
