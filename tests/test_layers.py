"""The import rules of CONTRIBUTING.md: every layer imports only the layers below it.

Imports are read with ``ast`` from the source of every module under
``src/doorlog`` -- module-level, inside functions (lazy imports) and under
``TYPE_CHECKING`` alike -- so a rule cannot be dodged by importing late.
"""

from __future__ import annotations

import ast
import pathlib
import sys

SRC = pathlib.Path(__file__).resolve().parents[1] / "src"

LAYERS: dict[str, tuple[tuple[str, ...], frozenset[str]]] = {
    # layer: (its modules, by prefix; the layers it may import besides itself)
    "base": (("doorlog.errors", "doorlog.files", "doorlog.progress"), frozenset()),
    "syntax": (("doorlog.operators", "doorlog.terms", "doorlog.parser"), frozenset({"base"})),
    "grounding": (("doorlog.grounding",), frozenset({"base", "syntax"})),
    "bdd": (("doorlog.kc.bdd",), frozenset()),
    "kc": (("doorlog.kc",), frozenset({"base", "bdd"})),
    "compilation": (("doorlog.compilation",), frozenset({"base", "grounding", "kc"})),
    "loader": (("doorlog.loader", "doorlog.extern", "doorlog.python_modules"),
               frozenset({"base", "syntax", "grounding"})),
    "inference": (("doorlog.inference",), frozenset({"base", "grounding", "kc", "compilation"})),
    "tasks": (("doorlog.tasks",), frozenset({"base", "grounding", "kc", "compilation",
                                              "inference"})),
    "program": (("doorlog.program",),
                frozenset({"base", "syntax", "grounding", "kc", "compilation", "loader",
                           "inference", "tasks"})),
    "batch": (("doorlog.batch",), frozenset({"base", "grounding", "kc", "compilation", "program"})),
    "lfi": (("doorlog.lfi",), frozenset({"base", "syntax", "grounding", "kc", "compilation",
                                          "loader", "inference", "tasks", "program",
                                          "batch"})),
    "package": (("doorlog.__init__",), frozenset({"base", "syntax", "grounding", "kc",
                                                   "compilation", "loader", "inference",
                                                   "tasks", "program", "batch", "lfi"})),
    "cli": (("doorlog.cli", "doorlog.learn_cli", "doorlog.output"),
            frozenset({"base", "syntax", "grounding", "kc", "compilation", "loader", "inference",
                       "tasks", "program", "batch", "lfi", "package"})),
    "door": (("doorlog.door",), frozenset({"base", "syntax", "grounding", "kc", "compilation",
                                            "loader", "inference", "tasks", "program", "batch",
                                            "lfi", "package"})),
}
"""Bottom to top; ``bdd`` (the standalone BDD package) imports nothing outside itself."""

ORDER = list(LAYERS)


def layer_of(module: str) -> str | None:
    """The layer of a doorlog module (the longest matching prefix), None outside doorlog."""
    if module == "doorlog":
        module = "doorlog.__init__"
    best = None
    for layer, (prefixes, _) in LAYERS.items():
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and (
                    best is None or len(prefix) > len(best[1])):
                best = (layer, prefix)
    return best[0] if best else None


def module_name(path: pathlib.Path, src: pathlib.Path = SRC) -> str:
    parts = list(path.relative_to(src).with_suffix("").parts)
    if parts[-1] == "__init__" and len(parts) > 1:
        parts.pop()
    return ".".join(parts)


def imported(path: pathlib.Path, src: pathlib.Path = SRC, runtime: bool = False) -> list[str]:
    """Every module a source file imports, relative imports resolved (with
    ``runtime``, not those under ``if TYPE_CHECKING:``, which never run)."""
    name = module_name(path, src)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = []
    tree = ast.parse(path.read_text(encoding="utf-8"))
    if runtime:
        for node in ast.walk(tree):
            for field in ("body", "orelse"):
                block = getattr(node, field, None)
                if isinstance(block, list):
                    setattr(node, field, [n for n in block if not _type_checking(n)])
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[:len(package.split(".")) - (node.level - 1)]
                base = ".".join(anchor + ([base] if base else []))
            found.append(base)
            found += [f"{base}.{alias.name}" for alias in node.names
                      if _is_module(src, f"{base}.{alias.name}")]
    return found


def _type_checking(node: ast.AST) -> bool:
    return isinstance(node, ast.If) and ast.unparse(node.test) in ("TYPE_CHECKING",
                                                                   "typing.TYPE_CHECKING")


def _is_module(src: pathlib.Path, name: str) -> bool:
    """Whether ``from package import name`` imports a module (not a name in one)."""
    path = src.joinpath(*name.split("."))
    return path.is_dir() or path.with_suffix(".py").exists()


def violations(src: pathlib.Path = SRC) -> list[tuple[str, str, str, str]]:
    """(module, what it imports, its layer, that module's layer) for each broken rule."""
    broken = []
    for path in sorted((src / "doorlog").rglob("*.py")):
        name = module_name(path, src)
        own = layer_of(name)
        assert own is not None, f"{name} belongs to no layer: add it to LAYERS"
        for target in imported(path, src):
            if not target.startswith("doorlog"):
                continue
            other = layer_of(target)
            assert other is not None, f"{name} imports {target}, which belongs to no layer"
            if other != own and other not in LAYERS[own][1]:
                broken.append((name, target, own, other))
    return broken


def test_the_table_only_looks_down() -> None:
    for layer, (_, allowed) in LAYERS.items():
        assert all(ORDER.index(other) < ORDER.index(layer) for other in allowed), layer


def test_no_layer_imports_one_above_it() -> None:
    broken = violations()
    assert not broken, "\n".join(f"{m} ({a}) imports {t} ({b})" for m, t, a, b in broken)


def test_the_engine_cli_knows_no_door() -> None:
    broken = [v for v in violations() if v[2] == "cli" and v[3] == "door"]
    assert not broken, broken


def test_the_bdd_package_imports_only_the_standard_library() -> None:
    for path in sorted((SRC / "doorlog" / "kc" / "bdd").rglob("*.py")):
        for target in imported(path):
            top = target.split(".")[0]
            assert target.startswith("doorlog.kc.bdd") or top in sys.stdlib_module_names \
                or top == "__future__", f"{module_name(path)} imports {target}"


def test_a_lower_layer_importing_a_higher_one_is_found(tmp_path: pathlib.Path) -> None:
    """The checker itself, on a tree where kc imports grounding, lazily and relatively."""
    kc = tmp_path / "doorlog" / "kc"
    kc.mkdir(parents=True)
    (tmp_path / "doorlog" / "grounding").mkdir()
    for init in ("doorlog", "doorlog/kc", "doorlog/grounding"):
        (tmp_path / init / "__init__.py").write_text("")
    (tmp_path / "doorlog" / "grounding" / "ground_program.py").write_text("")
    (kc / "fine.py").write_text("from doorlog.errors import DoorlogError\n")
    (kc / "bad.py").write_text("def f():\n    from ..grounding import ground_program\n")
    assert violations(tmp_path) == [
        ("doorlog.kc.bad", "doorlog.grounding", "kc", "grounding"),
        ("doorlog.kc.bad", "doorlog.grounding.ground_program", "kc", "grounding")]


def import_cycles(prefixes: tuple[str, ...], src: pathlib.Path = SRC) -> list[list[str]]:
    """The import cycles among the modules under ``prefixes`` (lazy imports
    included; imports for type checking only, which never run, left out), each
    as the list of modules around it."""
    modules = {module_name(p, src): p for p in sorted((src / "doorlog").rglob("*.py"))}
    mine = {m for m in modules if m.startswith(prefixes)}
    graph = {m: {t for t in imported(modules[m], src, runtime=True) if t in mine and t != m}
             for m in mine}
    cycles, done = [], set()

    def visit(module: str, path: list[str]) -> None:
        for target in sorted(graph[module]):
            if target in path:
                cycles.append(path[path.index(target):] + [target])
            elif target not in done:
                visit(target, path + [target])
        done.add(module)

    for module in sorted(mine):
        if module not in done:
            visit(module, [module])
    return cycles


def test_the_door_modules_and_the_clis_import_each_other_one_way() -> None:
    """Within a layer the rule is one way too: a lazy import must not hide a cycle."""
    assert import_cycles(("doorlog.door", "doorlog.cli", "doorlog.learn_cli",
                          "doorlog.output")) == []


def test_no_module_imports_back_a_module_that_imports_it() -> None:
    """Everywhere, lazy imports included; a package's ``__init__`` and its own
    modules excepted (it re-exports them, or imports them to register what
    they define, as the builtins do)."""
    def package_and_member(cycle: list[str]) -> bool:
        members = sorted(set(cycle))
        return len(members) == 2 and members[1].startswith(members[0] + ".")

    assert [c for c in import_cycles(("doorlog",)) if not package_and_member(c)] == []


def test_an_import_cycle_is_found(tmp_path: pathlib.Path) -> None:
    door = tmp_path / "doorlog" / "door"
    door.mkdir(parents=True)
    (door / "__init__.py").write_text("")
    (door / "a.py").write_text("from doorlog.door.b import f\n")
    (door / "b.py").write_text("def f():\n    from doorlog.door import a\n")
    (door / "c.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                               "    from doorlog.door.d import D\n")
    (door / "d.py").write_text("from doorlog.door.c import C\n")
    assert import_cycles(("doorlog.door",), tmp_path) == [
        ["doorlog.door.a", "doorlog.door.b", "doorlog.door.a"]]
