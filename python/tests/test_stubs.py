"""The type stubs describe the module as built: every public name and method of the native
module has a stub, every stub exists, and every public method has a docstring for help()."""

import ast
import pathlib

import aiauv
from aiauv import _aiauv

STUB = pathlib.Path(aiauv.__file__).with_name("_aiauv.pyi")


def stub_tree():
    tree = ast.parse(STUB.read_text())
    classes, functions, names = {}, set(), set()
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            classes[node.name] = {
                n.name for n in node.body if isinstance(n, ast.FunctionDef)
            }
        elif isinstance(node, ast.FunctionDef):
            functions.add(node.name)
        elif isinstance(node, ast.AnnAssign):
            names.add(node.target.id)
    return classes, functions, names


def public(obj):
    return {n for n in dir(obj) if not n.startswith("__")}


def test_stubs_match_the_module():
    assert STUB.exists()
    classes, functions, names = stub_tree()
    module_names = {n for n in dir(_aiauv) if not n.startswith("_") or n == "__version__"}
    assert module_names == set(classes) | functions | names
    for cls, methods in classes.items():
        obj = getattr(_aiauv, cls)
        if issubclass(obj, BaseException):
            continue
        stubbed = {m for m in methods if not m.startswith("__") or m in ("__init__",)}
        stubbed.discard("__init__")
        assert public(obj) == stubbed, cls


def test_help_explains_every_public_method():
    for name in dir(_aiauv):
        obj = getattr(_aiauv, name)
        if isinstance(obj, type) and not issubclass(obj, BaseException):
            assert obj.__doc__, name
            for m in public(obj):
                assert getattr(obj, m).__doc__, f"{name}.{m}"
        elif callable(obj):
            assert obj.__doc__, name
