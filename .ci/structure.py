"""Structure checks of the packages (run by .ci/run): no import cycle between the project's
modules, each package's stages importing only earlier ones (``LAYERS``), no module over
MAX_MODULE_LINES lines, no function over MAX_FUNCTION_LINES lines
unless its docstring says why ("Long by design: ..."); a function's length is counted
without its docstring.

Imports are read from the source (ast), at any depth of a module (function-level imports
count too), so a cycle hidden behind a late import is found as well; imports under
``if TYPE_CHECKING:`` (annotations only, never run) do not count. Importing ``pkg.mod``
counts as importing ``pkg`` (its ``__init__``) too, unless ``pkg`` holds the importer: a
cycle through a package's ``__init__`` fails at import time as well (2026-12-25: one did).
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

PACKAGES = ("kinematics", "planner")
#: Each package's stages (its modules and subpackages) in the order they may import each other:
#: a module imports only from its own stage and those before it (the README's Layout draws them
#: as arrows). A package's own ``__init__`` re-exports, so it may import any of them.
LAYERS = {
    "kinematics": (("errors", "validation", "angles", "branches", "rotations", "joint_windows"), ("chain",), ("geometry",), ("ik",),
                   ("feasibility",), ("obstacles",), ("singular_neighbourhoods", "self_motion", "arm_angle"), ("arm",),
                   ("presets", "kuka", "numerical", "paper"), ("description", "urdf"), ("urdf_visuals",)),
    "planner": (("errors", "argument_ranges"), ("path", "demo_paths"), ("follow",), ("io",), ("timing",), ("plan",), ("viz",),
                ("cli",)),
}
MAX_MODULE_LINES = 400
MAX_FUNCTION_LINES = 60
REASON = "Long by design"


def _modules(root: Path) -> dict:
    """Dotted module name -> path of every module of the packages."""
    out = {}
    for pkg in PACKAGES:
        for f in sorted((root / pkg).rglob("*.py")):
            parts = list(f.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = f
    return out


def _resolve(name: str, module: str, is_pkg: bool, level: int, known: dict) -> set:
    """Project modules named by one import (``from X import a, b`` may name submodules)."""
    if level:
        base = module.split(".") if is_pkg else module.split(".")[:-1]
        base = base[: len(base) - (level - 1)]
        name = ".".join(base + ([name] if name else []))
    return {name} if name in known else set()


def _imports(module: str, path: Path, known: dict) -> set:
    """The project modules ``module`` imports (the nearest known module of each dotted name)."""
    tree = ast.parse(path.read_text())
    is_pkg = path.name == "__init__.py"
    found = set()
    typing_only = set()
    for node in ast.walk(tree):  # imports under `if TYPE_CHECKING:` never run
        if isinstance(node, ast.If) and getattr(node.test, "id", getattr(node.test, "attr", "")) == "TYPE_CHECKING":
            typing_only.update(id(n) for sub in node.body for n in ast.walk(sub))
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.Import):
            for a in node.names:
                parts = a.name.split(".")
                for k in range(len(parts), 0, -1):
                    if ".".join(parts[:k]) in known:
                        found.add(".".join(parts[:k]))
                        break
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(node.module or "", module, is_pkg, node.level, known)
            base = (target or {None}).pop()
            for a in node.names:
                sub = f"{base}.{a.name}" if base else None
                if sub in known:
                    found.add(sub)
                elif base:
                    found.add(base)
    found.discard(module)
    return found


def _with_packages(module: str, targets: set, known: dict) -> set:
    """``targets`` and the packages each one's import runs first (not ``module``'s own ancestors)."""
    own = {".".join(module.split(".")[:k]) for k in range(1, module.count(".") + 1)}
    out = set(targets)
    for t in targets:
        parts = t.split(".")
        out.update(p for p in (".".join(parts[:k]) for k in range(1, len(parts))) if p in known and p not in own)
    out.discard(module)
    return out


def _cycles(graph: dict) -> list:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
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

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def _layer_problems(graph: dict) -> list:
    """Imports between a package's stages against :data:`LAYERS` (a later stage imported by an
    earlier one, or a stage missing from the list)."""
    out = []
    for pkg, layers in LAYERS.items():
        rank = {name: k for k, names in enumerate(layers) for name in names}

        def stage(m, pkg=pkg):
            parts = m.split(".")
            return parts[1] if parts[0] == pkg and len(parts) > 1 else None

        for m in sorted(graph):
            a = stage(m)
            if a is not None and a not in rank:
                out.append(f"layering: {m} is in no stage of LAYERS[{pkg!r}]")
                continue
            for t in sorted(graph[m]):
                b = stage(t)
                if a and b and a != b and rank.get(b, -1) > rank[a]:
                    out.append(f"layering: {m} imports {t} ({pkg}.{b} comes after {pkg}.{a})")
    return out


def main(root: Path) -> int:
    known = _modules(root)
    # importing "pkg.mod" first runs pkg/__init__ (unless pkg is the importer's own package or
    # an ancestor of it, whose __init__ is already running): an edge to it as well, since a
    # cycle through a package's __init__ fails at import time like any other
    graph = {m: _with_packages(m, _imports(m, p, known), known) for m, p in known.items()}
    problems = [f"import cycle: {' -> '.join(c)}" for c in _cycles(graph)] + _layer_problems(graph)
    for p in known.values():
        lines = p.read_text().splitlines()
        if len(lines) > MAX_MODULE_LINES:
            problems.append(f"{p.relative_to(root)}: {len(lines)} lines (> {MAX_MODULE_LINES})")
        for node in ast.walk(ast.parse("\n".join(lines))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                body = node.body[0] if node.body else None
                if isinstance(body, ast.Expr) and isinstance(getattr(body, "value", None), ast.Constant) \
                        and isinstance(body.value.value, str):
                    n -= body.end_lineno - body.lineno + 1
                doc = ast.get_docstring(node) or ""
                if n > MAX_FUNCTION_LINES and REASON not in doc:
                    problems.append(f"{p.relative_to(root)}:{node.lineno} {node.name}: {n} lines and no '{REASON}' reason")
    for line in problems:
        print(line)
    print(f"structure: {len(known)} modules, {sum(len(v) for v in graph.values())} internal imports, "
          f"{len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(Path(__file__).resolve().parent.parent))
