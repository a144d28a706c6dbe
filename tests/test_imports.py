"""The import graph of engine/, v2a_sim/ and models/, read from the source (imports inside functions too).

It has no cycle, no module imports another module's underscore name, and engine/ imports nothing but
the standard library.  The graph is built from the AST, so an import hidden in a function body counts
the same as one at the top of the file.
"""
from __future__ import annotations

import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("engine", "v2a_sim", "models")


def module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def project_modules(root: Path = ROOT, packages=PACKAGES) -> dict:
    """module name -> source path of every .py file under the packages."""
    out = {}
    for pkg in packages:
        for path in sorted((root / pkg).rglob("*.py")):
            out[module_name(path, root)] = path
    return out


def _base(mod: str, is_pkg: bool, node: ast.ImportFrom) -> str:
    """The absolute module an ``ImportFrom`` names (relative levels resolved)."""
    if node.level == 0:
        return node.module or ""
    parts = mod.split(".") if is_pkg else mod.split(".")[:-1]
    parts = parts[:len(parts) - (node.level - 1)]
    return ".".join(parts + ([node.module] if node.module else []))


def imports_of(mod: str, path: Path, known) -> list:
    """(imported module, name or None, line) for every import statement in the file, at any depth."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    is_pkg = path.name == "__init__.py"
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(a.name, None, node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = _base(mod, is_pkg, node)
            for a in node.names:
                sub = f"{base}.{a.name}"
                out.append((sub, None, node.lineno) if sub in known else (base, a.name, node.lineno))
    return out


def graph(modules: dict) -> dict:
    """module -> set of project modules it imports."""
    g = {}
    for mod, path in modules.items():
        g[mod] = {t for t, _, _ in imports_of(mod, path, modules) if t in modules and t != mod}
    return g


def find_cycles(g: dict) -> list:
    """The strongly connected components with more than one module (Tarjan), each sorted."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(g.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, 10 * len(g) + 100))
    try:
        for v in sorted(g):
            if v not in index:
                visit(v)
    finally:
        sys.setrecursionlimit(limit)
    return out


def underscore_imports(modules: dict) -> list:
    """'importer:line name from module' for each private name one project module takes from another."""
    bad = []
    for mod, path in modules.items():
        for target, name, line in imports_of(mod, path, modules):
            leaf = name if name is not None else target.rsplit(".", 1)[-1]
            if (target in modules and target != mod and leaf.startswith("_") and not leaf.startswith("__")):
                bad.append(f"{mod}:{line} {leaf} from {target}")
    return bad


def test_the_cycle_finder_finds_a_cycle():
    g = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": set()}
    assert find_cycles(g) == [["a", "b", "c"]]
    assert find_cycles({"a": {"b"}, "b": set()}) == []


def test_the_underscore_check_finds_a_private_import(tmp_path):
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("def _hidden():\n    pass\n")
    (pkg / "b.py").write_text("def f():\n    from .a import _hidden\n    return _hidden\n")
    mods = project_modules(tmp_path, ("pkg",))
    assert underscore_imports(mods) == ["pkg.b:2 _hidden from pkg.a"]
    assert graph(mods)["pkg.b"] == {"pkg.a"}


def test_no_import_cycle():
    assert find_cycles(graph(project_modules())) == []


def test_no_module_imports_another_modules_private_name():
    assert underscore_imports(project_modules()) == []


def test_control_has_no_cycle_nor_private_import():
    mods = {m: p for m, p in project_modules().items() if m.startswith("v2a_sim.control")}
    assert find_cycles(graph(mods)) == [] and underscore_imports(mods) == []


def test_engine_imports_only_the_standard_library():
    mods = project_modules()
    bad = []
    for mod, path in mods.items():
        if mod.split(".")[0] != "engine":
            continue
        for target, _, line in imports_of(mod, path, mods):
            top = target.split(".")[0]
            if top != "engine" and top not in sys.stdlib_module_names and top != "__future__":
                bad.append(f"{mod}:{line} {target}")
    assert bad == []
