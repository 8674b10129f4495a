# The type stubs (featurelines/__init__.pyi, featurelines/_core.pyi) against the real module:
# the same functions with the same parameters (names, kinds, defaults), the same Result and
# Line members, and a docstring on everything public.
import ast
import inspect
import pathlib
import re

import pytest

import featurelines as fl
from featurelines import _core

PKG = pathlib.Path(fl.__file__).resolve().parent


def stub(name):
    return ast.parse((PKG / name).read_text())


def stub_functions(tree):
    return {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}


def stub_params(fn):
    """[(name, kind, default or None)] of a stub function, as inspect names the kinds."""
    a = fn.args
    out = []
    positional = a.posonlyargs + a.args
    defaults = [None] * (len(positional) - len(a.defaults)) + [ast.literal_eval(d) for d in a.defaults]
    for arg, d in zip(positional, defaults):
        out.append((arg.arg, "POSITIONAL_OR_KEYWORD", d))
    if a.vararg:
        out.append((a.vararg.arg, "VAR_POSITIONAL", None))
    for arg, d in zip(a.kwonlyargs, a.kw_defaults):
        out.append((arg.arg, "KEYWORD_ONLY", None if d is None else ast.literal_eval(d)))
    if a.kwarg:
        out.append((a.kwarg.arg, "VAR_KEYWORD", None))
    return out


def real_params(f):
    out = []
    for p in inspect.signature(f).parameters.values():
        d = None if p.default is inspect.Parameter.empty else p.default
        out.append((p.name, p.kind.name, d))
    return out


def test_package_stub_matches_the_package():
    fns = stub_functions(stub("__init__.pyi"))
    public = [n for n in fl.__all__ if callable(getattr(fl, n)) and not inspect.isclass(getattr(fl, n))]
    assert sorted(fns) == sorted(public)
    for name in public:
        assert stub_params(fns[name]) == real_params(getattr(fl, name)), name
        assert (getattr(fl, name).__doc__ or "").strip(), f"{name} has no docstring"


def pybind_params(f):
    # pybind11 puts the signature on the docstring's first line: name(a: T, b: T = x) -> R
    first = f.__doc__.splitlines()[0]
    m = re.fullmatch(r"\w+\((.*)\) -> .*", first)
    assert m, first
    names = []
    depth, cur = 0, ""
    for ch in m.group(1) + ",":
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        if ch == "," and depth == 0:
            if cur.strip():
                names.append(cur.split(":")[0].strip())
            cur = ""
        else:
            cur += ch
    return names


def test_core_stub_matches_the_compiled_module():
    tree = stub("_core.pyi")
    fns = stub_functions(tree)
    real = [n for n, v in vars(_core).items() if callable(v) and not inspect.isclass(v) and not n.startswith("_")]
    assert sorted(fns) == sorted(real)
    for name in real:
        assert [p[0] for p in stub_params(fns[name])] == pybind_params(getattr(_core, name)), name
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    assert set(classes) == {"Line", "Result"}
    for cname, node in classes.items():
        cls = getattr(_core, cname)
        in_stub = {n.name for n in node.body if isinstance(n, ast.FunctionDef) and not n.name.startswith("_")}
        members = {n for n in dir(cls) if not n.startswith("_")}
        assert in_stub == members, cname
        for n in members:
            assert (getattr(cls, n).__doc__ or "").strip(), f"{cname}.{n} has no docstring"
    write = next(n for n in classes["Result"].body if isinstance(n, ast.FunctionDef) and n.name == "write")
    assert [p[0] for p in stub_params(write)] == pybind_params(_core.Result.write)
