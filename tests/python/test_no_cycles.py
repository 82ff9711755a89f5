"""No cycle of calls between the C files of fmu_src/ nor of imports between
the modules of deasim (issue 30): each file depends only on files below it.

The C call graph is read from the build's own objects: file A calls file B
when A's object leaves undefined a symbol that B's object defines (`nm`),
so macros, inline functions and types, which are no calls, do not count.
The Python graph is the modules' imports, read with `ast` (function-level
imports included: a cycle through a deferred import is still a cycle)."""

from __future__ import annotations

import ast
import subprocess
from collections import defaultdict
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
OBJECTS = ROOT / "build" / "CMakeFiles"


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one node (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_cycle_finder_finds_a_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def c_call_graph() -> dict[str, set[str]]:
    objects: dict[str, Path] = {}
    for o in sorted(OBJECTS.glob("*.dir/fmu_src/**/*.c.o")):
        source = str(o.relative_to(o.parents[len(o.relative_to(OBJECTS).parts) - 2])).removesuffix(".o")
        objects.setdefault(source, o)  # one object per source (the core is built once per FMU)
    defined: dict[str, str] = {}
    undefined: dict[str, set[str]] = {}
    for source, o in objects.items():
        out = subprocess.run(["nm", str(o)], capture_output=True, text=True, check=True).stdout
        undefined[source] = set()
        for line in out.splitlines():
            parts = line.split()
            if len(parts) == 2 and parts[0] == "U":
                undefined[source].add(parts[1])
            elif len(parts) == 3 and parts[1] in "TDBR":
                defined.setdefault(parts[2], source)
    graph: dict[str, set[str]] = defaultdict(set)
    for source, names in undefined.items():
        graph[source] |= {defined[n] for n in names if n in defined and defined[n] != source}
    return graph


def test_no_call_cycle_between_the_c_files():
    graph = c_call_graph()
    assert len(graph) >= 20, f"only {len(graph)} objects found under {OBJECTS}: run ./build.sh first"
    assert cycles(graph) == []


def python_import_graph() -> dict[str, set[str]]:
    package = ROOT / "python" / "deasim"
    modules = {".".join(p.relative_to(package.parent).with_suffix("").parts).removesuffix(".__init__"): p
               for p in package.rglob("*.py")}
    graph: dict[str, set[str]] = defaultdict(set)
    for name, path in modules.items():
        for node in ast.walk(ast.parse(path.read_text())):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                targets = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
            for t in targets:
                if t in modules and t != name and not name.startswith(t + "."):
                    graph[name].add(t)
    return graph


def test_no_import_cycle_between_the_python_modules():
    graph = python_import_graph()
    assert len(graph) >= 20
    assert cycles(graph) == []


@pytest.mark.parametrize("finder", [c_call_graph, python_import_graph])
def test_the_graphs_see_the_layers(finder):
    """The graphs are not empty by accident: the FMI shims call the core,
    the command line imports the runtime."""
    graph = finder()
    edges = {(a, b) for a, bs in graph.items() for b in bs}
    if finder is c_call_graph:
        assert ("fmu_src/fmi/fmi2_functions.c", "fmu_src/core/instance.c") in edges
    else:
        assert ("deasim.cli", "deasim.runtime.actuator") in edges


def test_fmpy_is_used_through_its_public_api():
    """No private name of fmpy (an import of _x, or the loaded library's
    ctypes internals) in deasim."""
    import re

    bad = []
    for path in sorted((ROOT / "python" / "deasim").rglob("*.py")):
        text = path.read_text()
        for pattern in (r"from fmpy[\w.]* import[^\n]*\b_\w+", r"\bdll\._\w+", r"\bfmpy(\.\w+)*\._\w+"):
            bad += [f"{path.relative_to(ROOT)}: {m.group(0)}" for m in re.finditer(pattern, text)]
    assert bad == []
