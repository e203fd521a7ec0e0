"""The package's structure: importing it changes nothing in the process, its layers (packages in
import order) import only the layers below them, its modules import one another without a cycle,
and no function is longer than a page."""

import ast
import json
import os
import subprocess
import sys
from pathlib import Path

import awesopt

PACKAGE = Path(awesopt.__file__).parent
#: Every module of the package, dotted below ``awesopt`` (a package's ``__init__`` as the package).
MODULES = sorted(".".join(p.relative_to(PACKAGE).with_suffix("").parts).removesuffix(".__init__")
                 for p in PACKAGE.rglob("*.py") if p.name != "__main__.py" and p != PACKAGE / "__init__.py")
#: The layers from the bottom: the base modules, then the packages whose order is the
#: architecture (docs/architecture.md), then the CLI. A layer imports only the layers before it.
LAYERS = ("files", "errors", "runtime", "data", "config", "model", "qsm", "ocp", "cycle",
          "curve", "energy", "study", "validation", "outputs", "cli")


def _path(module: str) -> Path:
    package = PACKAGE.joinpath(*module.split("."))
    return package / "__init__.py" if package.is_dir() else package.with_suffix(".py")
#: Longest function or method body allowed [lines, from its def to its last line].
MAX_FUNCTION_LINES = 80
#: Longest class allowed [lines], and most methods: a class past them does several jobs.
MAX_CLASS_LINES, MAX_METHODS = 300, 25
#: Longest module allowed [lines]: past it, a module holds more than one role.
MAX_MODULE_LINES = 500


def test_importing_every_module_changes_no_environment_variable_and_no_global_option():
    probe = f"""
import json, os, sys
import casadi
before_env, before_mode = dict(os.environ), casadi.GlobalOptions.getNumpyMode()
import importlib
for name in {MODULES!r}:
    importlib.import_module("awesopt." + name)
changed = sorted(k for k in set(os.environ) | set(before_env) if os.environ.get(k) != before_env.get(k))
print(json.dumps({{"changed": changed, "pyplot": "matplotlib.pyplot" in sys.modules,
                  "mode": [before_mode, casadi.GlobalOptions.getNumpyMode()],
                  "backend": sys.modules["matplotlib"].get_backend() if "matplotlib" in sys.modules else None,
                  "mplbackend": os.environ.get("MPLBACKEND")}}))
"""
    env = {k: v for k, v in os.environ.items() if k not in ("OMP_NUM_THREADS", "MPLBACKEND")}
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env,
                         check=True)
    report = json.loads(out.stdout.strip().splitlines()[-1])
    assert report["changed"] == []
    assert report["mode"][0] == report["mode"][1]
    assert not report["pyplot"]
    assert report["mplbackend"] is None


def _imports(module: str) -> set[str]:
    """The awesopt modules ``module`` imports, at any depth of its code, except under
    ``if TYPE_CHECKING:`` (annotations only)."""
    tree = ast.parse(_path(module).read_text())
    skipped = {id(n) for node in ast.walk(tree) if isinstance(node, ast.If)
               and getattr(node.test, "id", getattr(node.test, "attr", "")) == "TYPE_CHECKING"
               for n in ast.walk(node)}
    found = set()
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "awesopt":
            base = node.module.removeprefix("awesopt").removeprefix(".")
            for alias in node.names:
                name = f"{base}.{alias.name}" if base else alias.name
                found.add(name if name in MODULES else base)
        elif isinstance(node, ast.Import):
            found.update(a.name.removeprefix("awesopt.") for a in node.names
                         if a.name.startswith("awesopt."))
    return {m for m in found if m} - {module}


def _layer(module: str) -> int:
    return LAYERS.index(module.split(".")[0])


def test_every_module_belongs_to_a_layer():
    assert [m for m in MODULES if m.split(".")[0] not in LAYERS] == []
    assert {m.split(".")[0] for m in MODULES} == set(LAYERS)


def test_a_layer_imports_only_the_layers_below_it():
    upward = [f"{m} imports {n}" for m in MODULES for n in sorted(_imports(m))
              if _layer(n) > _layer(m)]
    assert upward == []


def test_no_import_cycle_between_modules():
    graph = {m: _imports(m) & set(MODULES) for m in MODULES}
    state = {}

    def visit(m, path):
        if state.get(m) == "done":
            return
        assert state.get(m) != "open", "import cycle: " + " -> ".join(path + [m])
        state[m] = "open"
        for n in sorted(graph[m]):
            visit(n, path + [m])
        state[m] = "done"

    for m in MODULES:
        visit(m, [])
    assert "cycle.result" in graph["curve.sweep"]                    # the walk sees edges
    assert "curve.sweep" in graph["energy.assessment"]


def test_no_function_is_longer_than_a_page():
    long = []
    for m in MODULES:
        for node in ast.walk(ast.parse(_path(m).read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = node.end_lineno - node.lineno + 1
                if lines > MAX_FUNCTION_LINES:
                    long.append(f"{m}.{node.name}: {lines} lines")
    assert long == []


def _oversized(name: str, text: str) -> list[str]:
    """The module ``name`` of source ``text`` where it breaks a cap, and each class that does."""
    found = []
    if text.count("\n") > MAX_MODULE_LINES:
        found.append(f"{name}: {text.count(chr(10))} lines")
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.ClassDef):
            lines = node.end_lineno - node.lineno + 1
            methods = sum(isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))
                          for n in node.body)
            if lines > MAX_CLASS_LINES or methods > MAX_METHODS:
                found.append(f"{name}.{node.name}: {lines} lines, {methods} methods")
    return found


def test_no_class_does_several_jobs_and_no_module_holds_several_roles():
    assert [f for m in MODULES for f in _oversized(m, _path(m).read_text())] == []


def test_the_caps_see_a_class_of_too_many_methods_or_lines_and_a_long_module():
    many = "class Many:\n" + "".join(f"    def m{i}(self):\n        return {i}\n"
                                     for i in range(MAX_METHODS + 1))
    long = "class Long:\n    def m(self):\n" + "        x = 1\n" * MAX_CLASS_LINES
    assert _oversized("a", many) == [f"a.Many: {2 * MAX_METHODS + 3} lines, {MAX_METHODS + 1} methods"]
    assert _oversized("b", long) == [f"b.Long: {MAX_CLASS_LINES + 2} lines, 1 methods"]
    assert _oversized("c", "x = 1\n" * (MAX_MODULE_LINES + 1)) == [f"c: {MAX_MODULE_LINES + 1} lines"]
    assert _oversized("d", many.replace(f"    def m{MAX_METHODS}(self):\n        return {MAX_METHODS}\n", "")) == []


def test_reading_a_curve_and_its_energy_loads_no_casadi():
    # `awesopt aep` reads a CSV curve and integrates it: the layers above config load lazily,
    # and the curve's data module needs no solver
    probe = ("import sys, awesopt\nfrom awesopt import read_power_curve, energy_yield, iec_class\n"
             "import awesopt.curve.power_curve, awesopt.energy.aep, awesopt.cycle.summary\n"
             "print(sorted(m for m in sys.modules if m.split('.')[0] == 'casadi'))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
