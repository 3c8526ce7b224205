"""The type stub ``rwiv/_rwiv.pyi`` tested against the compiled module, so
that it cannot drift (issue 23, finding 17): the same classes, functions,
methods and fields (in the config's order), a docstring on every parameter
field, and every ``Literal`` choice accepted by the module while a word
outside it is refused."""

import ast
import pathlib

import pytest

import rwiv
from rwiv import _rwiv

STUB = pathlib.Path(rwiv.__file__).with_name("_rwiv.pyi")


def _stub():
    tree = ast.parse(STUB.read_text())
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    functions = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    return classes, functions


def _members(cls_node):
    fields, docs, methods = [], {}, set()
    body = cls_node.body
    for i, n in enumerate(body):
        if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name):
            fields.append(n.target.id)
            nxt = body[i + 1] if i + 1 < len(body) else None
            if isinstance(nxt, ast.Expr) and isinstance(nxt.value, ast.Constant) and isinstance(nxt.value.value, str):
                docs[n.target.id] = nxt.value.value
        elif isinstance(n, ast.FunctionDef):
            methods.add(n.name)
    return fields, docs, methods


def _public(obj):
    return {n for n in dir(obj) if not n.startswith("__")}


def test_the_stub_has_what_the_module_has():
    classes, functions = _stub()
    runtime_classes = {n for n in _public(_rwiv) if isinstance(getattr(_rwiv, n), type)}
    runtime_functions = {n for n in _public(_rwiv) if callable(getattr(_rwiv, n)) and n not in runtime_classes}
    assert runtime_classes == set(classes)
    assert runtime_functions == functions
    for name, node in classes.items():
        fields, _, methods = _members(node)
        stub = set(fields) | methods
        runtime = _public(getattr(_rwiv, name))
        # Private helpers the stub names (_from_state) exist; everything public is typed.
        assert {m for m in stub if not m.startswith("__")} <= runtime, name
        assert {m for m in runtime if not m.startswith("_")} <= stub, (name, runtime - stub)


SECTIONS = ["CableParams", "WindParams", "RivuletParams", "DamperParams", "ControlParams",
            "InitialParams", "SolverParams", "SimulationParams", "SemiactiveParams"]


@pytest.mark.parametrize("name", SECTIONS)
def test_every_parameter_field_is_typed_and_documented_in_order(name):
    classes, _ = _stub()
    fields, docs, _ = _members(classes[name])
    fields = [f for f in fields if f != "fields"]
    assert fields == list(getattr(_rwiv, name).fields)
    missing = [f for f in fields if len(docs.get(f, "").strip()) < 10]
    assert not missing, f"{name}: no docstring for {missing}"


def _literals(annotation):
    """The string choices of a ``Literal[...]`` in an annotation's source."""
    tree = ast.parse(annotation, mode="eval").body
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Subscript) and getattr(node.value, "id", "") == "Literal":
            sl = node.slice
            elts = sl.elts if isinstance(sl, ast.Tuple) else [sl]
            out += [e.value for e in elts]
    return out


def test_literal_choices_are_the_module_s_words():
    classes, _ = _stub()
    seen = 0
    for name in SECTIONS:
        for n in classes[name].body:
            if not (isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)):
                continue
            words = _literals(ast.unparse(n.annotation))
            if not words:
                continue
            field = n.target.id
            section = getattr(rwiv.Params(), name.removesuffix("Params").lower())
            for w in words:
                setattr(section, field, w)  # every choice is accepted...
                assert getattr(section, field) == w
            with pytest.raises(ValueError):  # ...and a word outside them is refused
                setattr(section, field, "surely-not-a-choice")
            seen += 1
    assert seen >= 7  # design, model, feedback, schedule, method, modes, coefficient
    gain = ast.unparse(next(n.annotation for n in classes["ControlParams"].body
                            if isinstance(n, ast.AnnAssign) and n.target.id == "gain"))
    assert gain.startswith("FloatArray")
