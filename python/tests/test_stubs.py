"""The type stubs cover the extension exactly: every public function, class and method of
``braver._braver`` has a stub and every stub names something that exists."""

import ast
import pathlib

import braver
from braver import _braver


def _stub():
    path = pathlib.Path(braver.__file__).with_name("_braver.pyi")
    assert pathlib.Path(braver.__file__).with_name("py.typed").exists()
    return ast.parse(path.read_text())


def test_every_extension_name_has_a_stub_and_back():
    tree = _stub()
    stubbed = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            stubbed.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            stubbed.add(node.target.id)
    public = {n for n in dir(_braver) if not n.startswith("__")}
    assert public - stubbed == set(), "not stubbed"
    assert {n for n in stubbed - public if not n.startswith("_")} == set(), "stubbed but absent"


def test_every_method_has_a_stub_and_back():
    for node in _stub().body:
        # The stubs' own TypedDicts (the results' keys) are private to them.
        if isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
            cls = getattr(_braver, node.name)
            stubbed = {n.name for n in node.body if isinstance(n, ast.FunctionDef)} - {"__init__"}
            public = {n for n in dir(cls) if not n.startswith("_")}
            # The iterator protocol, where a class has it, is stubbed too.
            public |= {n for n in ("__iter__", "__next__") if n in vars(cls)}
            assert stubbed == public, node.name


def test_the_trim_typeddicts_name_the_keys_the_trims_return():
    tree = _stub()
    fields = {
        node.name: {n.target.id for n in node.body if isinstance(n, ast.AnnAssign)}
        for node in tree.body
        if isinstance(node, ast.ClassDef) and node.name in ("_Trim", "_SteadyTrim")
    }
    ac = _braver.Aircraft()
    assert set(ac.trim(7.0)) == fields["_Trim"]
    assert set(ac.trim_steady(8.0, 0.0, 0.3)) == fields["_Trim"] | fields["_SteadyTrim"]
