"""The floor plan holds: no import cycle in the Python package or the Rust core (docs/architecture.md).

Every import counts, including those inside functions (a function-level import
hides a cycle from the interpreter, not from the design). Python imports are
read with ``ast``; Rust ``use crate::...`` paths are resolved to the file that
defines the item (through a parent module's ``pub use`` re-exports), so a child
naming an item by its parent's re-export depends on the sibling that defines it.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

from reference.paths import ROOT

PKG = ROOT / "python" / "escooter_rs"
CORE = ROOT / "rust" / "core"


def _strongly_connected(graph: dict[str, set[str]]) -> list[list[str]]:
    """Tarjan's strongly connected components (iterative enough for our sizes)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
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
            out.append(comp)

    for v in list(graph):
        if v not in index:
            visit(v)
    return out


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    return [sorted(c) for c in _strongly_connected(graph) if len(c) > 1 or c[0] in graph.get(c[0], ())]


# --- Python -----------------------------------------------------------------------------


def _module_name(path: Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def python_import_graph() -> dict[str, set[str]]:
    files = sorted(PKG.rglob("*.py"))
    modules = {_module_name(f): f for f in files}
    modules["escooter_rs._core"] = PKG / "_core.pyi"
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for name, path in modules.items():
        if path.suffix != ".py":
            continue
        is_pkg = path.name == "__init__.py"
        here = name.split(".") if is_pkg else name.split(".")[:-1]
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = here[: len(here) - (node.level - 1)] if node.level else []
                mod = ".".join(base + ([node.module] if node.module else []))
                for a in node.names:
                    # `from pkg import sub` names a module when pkg.sub is one; else the name lives in pkg.
                    targets.append(f"{mod}.{a.name}" if f"{mod}.{a.name}" in modules else mod)
            for t in targets:
                if t.startswith("escooter_rs") and t in modules and t != name:
                    graph[name].add(t)
    return graph


def _unresolved_imports() -> list[str]:
    """Every import of the package's own modules, function-level ones included, whose module does not exist (a
    moved file leaves such an import behind, and a function-level one fails only when that function runs)."""
    files = sorted(PKG.rglob("*.py"))
    modules = {_module_name(f) for f in files} | {"escooter_rs._core"}
    bad = []
    for path in files:
        name = _module_name(path)
        here = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith("escooter_rs")):
                base = here[: len(here) - (node.level - 1)] if node.level else []
                mod = ".".join(base + ([node.module] if node.module else []))
                if mod not in modules:
                    bad.append(f"{path.relative_to(PKG)}:{node.lineno}: {mod}")
    return bad


def test_every_import_of_the_package_resolves() -> None:
    bad = _unresolved_imports()
    assert not bad, "imports of modules that do not exist:\n" + "\n".join(bad)


def test_python_package_has_no_import_cycle() -> None:
    graph = python_import_graph()
    assert len(graph) > 30, "the package was not found"
    cycles = _cycles(graph)
    assert not cycles, f"import cycles in the Python package: {cycles}"


def test_python_import_graph_sees_function_level_imports(tmp_path: Path) -> None:
    # The checker must see through a function-level import (the way cycles used to hide).
    text = "def f():\n    from .b import g\n"
    tree = ast.parse(text)
    found = [n for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    assert found and found[0].module == "b" and found[0].level == 1
    assert _cycles({"a": {"b"}, "b": {"a"}}) == [["a", "b"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []


def test_library_does_not_import_studies_or_cli() -> None:
    """Lower layers do not know the upper ones: only cli/ may import studies/, nothing imports cli/."""
    graph = python_import_graph()
    for mod, deps in graph.items():
        if mod.startswith("escooter_rs.cli") or mod == "escooter_rs.__main__":
            continue
        assert not any(d.startswith("escooter_rs.cli") for d in deps), f"{mod} imports the CLI"
        if not mod.startswith("escooter_rs.studies"):
            assert not any(d.startswith("escooter_rs.studies") for d in deps), f"{mod} imports a study"


# --- Rust ------------------------------------------------------------------------------------

_USE = re.compile(r"\buse\s+crate::([^;]+);", re.S)
_PUB_USE = re.compile(r"\bpub\s+use\s+([a-z_0-9]+)::([^;]+);", re.S)


def _rust_modules() -> dict[str, Path]:
    out: dict[str, Path] = {}
    for f in CORE.rglob("*.rs"):
        rel = f.relative_to(CORE)
        if rel.parts[0] == "tests":
            continue
        parts = list(rel.with_suffix("").parts)
        if parts == ["lib"]:
            parts = []
        elif parts[-1] == "mod":
            parts = parts[:-1]
        out["::".join(parts)] = f
    return out


def _expand(tree: str) -> list[str]:
    """``a::{b, c::{d, e}}`` -> [a::b, a::c::d, a::c::e] (whitespace-insensitive)."""
    tree = re.sub(r"\s+", "", tree)
    if "{" not in tree:
        return [tree]
    head, rest = tree.split("{", 1)
    inner = rest[: rest.rfind("}")]
    parts, depth, cur = [], 0, ""
    for ch in inner:
        if ch == "," and depth == 0:
            parts.append(cur)
            cur = ""
            continue
        depth += ch == "{"
        depth -= ch == "}"
        cur += ch
    if cur:
        parts.append(cur)
    return [p for part in parts for p in _expand(head + part)]


def rust_module_graph() -> dict[str, set[str]]:
    modules = _rust_modules()
    # Re-exports of directory modules: item name -> the child module defining it.
    reexports: dict[str, dict[str, str]] = {}
    for mod, path in modules.items():
        for m in _PUB_USE.finditer(path.read_text()):
            child = f"{mod}::{m.group(1)}" if mod else m.group(1)
            for item in _expand(m.group(2)):
                reexports.setdefault(mod, {})[item.split("::")[-1].split(" as ")[0]] = child
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for mod, path in modules.items():
        for m in _USE.finditer(path.read_text()):
            for target in _expand(m.group(1)):
                segs = [s.split(" as ")[0] for s in target.split("::") if s not in ("self", "*")]
                # Longest prefix that is a module.
                best = ""
                for k in range(len(segs), 0, -1):
                    if "::".join(segs[:k]) in modules:
                        best = "::".join(segs[:k])
                        rest = segs[k:]
                        break
                else:
                    continue
                if rest and best in reexports and rest[0] in reexports[best]:
                    best = reexports[best][rest[0]]
                if best != mod and best:
                    graph[mod].add(best)
    return graph


def test_rust_core_has_no_module_cycle() -> None:
    graph = rust_module_graph()
    assert "comfort::design" in graph and "comfort::biquad" in graph
    cycles = _cycles(graph)
    assert not cycles, f"module cycles in the Rust core: {cycles}"


def test_rust_core_knows_nothing_of_python() -> None:
    for path in _rust_modules().values():
        text = path.read_text()
        assert "pyo3" not in text and "numpy" not in text, f"{path} mentions Python"


# What makes state process-wide in Rust: a `static` of a lock, cell or atomic, a lazily made static
# (`OnceLock`, `LazyLock`), a `static mut`, a thread-local.
_PROCESS_STATE = re.compile(
    r"\bstatic\s+mut\b|\bstatic\s+\w+\s*:[^=]*\b(Mutex|RwLock|Cell|RefCell|OnceCell|Atomic\w+)\b"
    r"|\b(OnceLock|LazyLock|LazyCell|thread_local!)"
)

#: Core files allowed a process-wide memo, with why; none is (a memo is owned by its caller, as the
#: weighting designs' `comfort::DesignMemo` is). Delete an entry with its memo.
PROCESS_STATE_ALLOWED: dict[str, str] = {}


def _process_state(text: str) -> list[str]:
    lines = (re.sub(r"//.*$", "", line) for line in text.splitlines())
    return [line.strip() for line in lines if _PROCESS_STATE.search(line)]


def test_the_process_state_pattern_catches_what_it_is_for() -> None:
    caught = [
        "static CHOSEN: std::sync::Mutex<Vec<(Key, Choice)>> = std::sync::Mutex::new(Vec::new());",
        "    static CACHE: OnceLock<Cache> = OnceLock::new();",
        "static COUNT: AtomicUsize = AtomicUsize::new(0);",
        "thread_local! { static SCRATCH: RefCell<Vec<f64>> = RefCell::new(Vec::new()); }",
        "static mut SEEN: usize = 0;",
    ]
    assert all(_process_state(line) for line in caught)
    clean = ["fn cache() -> &'static Cache {", "pub const INTERPOLATION_TOL: f64 = 1e-14;", "// a static memo"]
    assert not any(_process_state(line) for line in clean)


def test_rust_core_keeps_no_process_wide_state() -> None:
    # A memo belongs to whoever owns the work it serves (a study owns its stage-road choices), so
    # the core stays a set of pure functions and values.
    found = {
        path.relative_to(CORE).as_posix(): hits
        for path in _rust_modules().values()
        if (hits := _process_state(path.read_text()))
    }
    stale = sorted(set(PROCESS_STATE_ALLOWED) - set(found))
    assert not stale, f"allowed process-wide state that is gone (delete the entries): {stale}"
    bad = {p: h for p, h in found.items() if p not in PROCESS_STATE_ALLOWED}
    assert not bad, f"process-wide state in the Rust core (let the caller own it and pass it): {bad}"
