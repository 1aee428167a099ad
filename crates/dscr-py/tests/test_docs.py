"""Every public class, function, method and property has a docstring, and the type stubs
name everything the module exports."""

import ast
import inspect
import pathlib

import dscr

STUBS = pathlib.Path(__file__).resolve().parents[1] / "dscr.pyi"


def public(obj):
    return [n for n in dir(obj) if not n.startswith("_")]


def test_everything_public_has_a_docstring():
    missing = []
    for name in public(dscr):
        item = getattr(dscr, name)
        if inspect.isclass(item) or callable(item):
            if not (item.__doc__ or "").strip():
                missing.append(name)
        if inspect.isclass(item) and item.__module__.startswith("dscr") and name != "RobotFileError":
            for member in public(item):
                if not (getattr(item, member).__doc__ or "").strip():
                    missing.append(f"{name}.{member}")
    assert missing == []


def test_the_stubs_name_every_export():
    tree = ast.parse(STUBS.read_text())
    stubbed = set()
    for node in tree.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            stubbed.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            stubbed.add(node.target.id)
    exported = {n for n in public(dscr) if not inspect.ismodule(getattr(dscr, n))}
    assert exported - stubbed == set()
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    for name, node in classes.items():
        members = {m.name for m in node.body if isinstance(m, ast.FunctionDef)}
        members |= {m.target.id for m in node.body if isinstance(m, ast.AnnAssign)}
        actual = set(public(getattr(dscr, name))) - set(public(ValueError))
        assert actual - members == set(), name
