"""The package's floors: every module imports only from its own floor or the floors below it."""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "vg_drake"

# Lowest first. Top-level helpers (validation, realtime) are at the bottom; the framework's floors up to
# analysis; then the tasks; the command line at the top.
FLOORS = {
    "vg_drake.validation": 0,
    "vg_drake.realtime": 0,
    "vg_drake.files": 0,
    "vg_drake.jit": 0,
    "vg_drake.layout": 0,
    "vg_drake.paper": 0,
    "vg_drake.warming": 0,
    "vg_drake.robot": 1,
    "vg_drake.scenarios": 1,
    "vg_drake.guides": 2,
    "vg_drake.paths": 2,
    "vg_drake.human": 3,
    "vg_drake.systems": 4,
    "vg_drake.diagrams": 5,
    "vg_drake.analysis": 6,
    # The framework ends here: it knows no task. Tasks do not import each other.
    "vg_drake.tasks": 7,
    "vg_drake.catalog": 8,
    "vg_drake.study": 8,
    "vg_drake.cli": 9,
    "vg_drake.warm_up": 10,
}


def floor_of(module: str) -> int:
    if module == "vg_drake":  # the package's own __init__: its version, nothing else
        return 0
    for prefix, floor in FLOORS.items():
        if module == prefix or module.startswith(prefix + "."):
            return floor
    raise AssertionError(f"{module} is on no floor of FLOORS")


def task_of(module: str) -> str | None:
    """The task package a module belongs to (``vg_drake.tasks.<task>``), or None."""
    parts = module.split(".")
    return parts[2] if len(parts) > 2 and parts[1] == "tasks" else None


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def test_no_module_imports_from_a_floor_above_its_own():
    """Parses every module's imports (also those inside functions): none reaches a higher floor, guides and
    paths (one floor) do not import each other, and no task imports another."""
    offences = []
    modules = [p for p in PACKAGE.rglob("*.py") if p.name != "__init__.py" or p.parent != PACKAGE]
    assert len(modules) > 40
    for path in modules:
        importer = module_name(path)
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("vg_drake"):
                imported = node.module
            elif isinstance(node, ast.Import):
                names = [alias.name for alias in node.names if alias.name.startswith("vg_drake")]
                if not names:
                    continue
                (imported,) = names
            else:
                continue
            above = floor_of(imported) > floor_of(importer)
            sideways = {*importer.split(".")[1:2], *imported.split(".")[1:2]} == {"guides", "paths"}
            other_task = task_of(importer) not in (None, task_of(imported)) and task_of(imported) is not None
            if above or sideways or other_task:
                offences.append(f"{importer} imports {imported}")
    assert not offences, offences


def test_every_subpackage_says_what_it_holds_and_re_exports_its_names():
    """Each subpackage's __init__ has a docstring, and every name in its __all__ is importable from it."""
    for init in PACKAGE.glob("*/__init__.py"):
        tree = ast.parse(init.read_text())
        assert ast.get_docstring(tree), f"{init} has no docstring"
        exported = [
            node for node in tree.body if isinstance(node, ast.Assign) and node.targets[0].id == "__all__"
        ]
        if exported:
            module = __import__(module_name(init), fromlist=["*"])
            for name in module.__all__:
                assert hasattr(module, name), f"{module_name(init)} does not define {name}"
