"""The type stub names every binding with the keywords the module takes."""

import ast
import inspect
import os

import bumpkit
import bumpkit._bumpkit as compiled


def stub_functions():
    path = os.path.join(os.path.dirname(bumpkit.__file__), "_bumpkit.pyi")
    tree = ast.parse(open(path).read())
    return {f.name: f for f in tree.body if isinstance(f, ast.FunctionDef)}


def keywords_of(doc_signature):
    # pybind11 puts "name(arg: type = default, *, kw: type = ...) -> ret" first in __doc__
    head = doc_signature.split("\n", 1)[0]
    inner = head[head.index("(") + 1: head.rindex(")")]
    names = []
    depth = 0
    current = ""
    for ch in inner:
        depth += ch in "([{"
        depth -= ch in ")]}"
        if ch == "," and depth == 0:
            names.append(current)
            current = ""
        else:
            current += ch
    names.append(current)
    return [n.split(":")[0].strip() for n in names if n.strip() and n.strip() != "*"]


def test_every_binding_has_a_stub_with_its_keywords():
    stubs = stub_functions()
    bound = [n for n, f in vars(compiled).items()
             if not n.startswith("_") and callable(f) and not inspect.isclass(f)]
    assert len(bound) >= 20
    for name in bound:
        assert name in stubs, name
        s = stubs[name].args
        stub_names = [a.arg for a in s.posonlyargs + s.args + s.kwonlyargs]
        assert stub_names == keywords_of(getattr(compiled, name).__doc__), name
        assert len(getattr(compiled, name).__doc__) > 80, name  # a docstring, not a bare signature
