"""The package's layout rules (ARCHITECTURE.md), checked on the source so that they stay true:
which sub-package may import which, module sizes, and the public names the README shows."""

import ast
import pathlib
import subprocess

import pytest

PACKAGE = pathlib.Path(__file__).resolve().parents[2] / "freefloat"

# Sub-package -> the sub-packages of freefloat it must never import.
FORBIDDEN = {
    "cosim": {"study", "report", "cli", "sspgen"},
    "report": {"study", "cli"},
    "study": {"cli"},
    "sspgen": {"cosim", "study", "report", "cli"},
    "robot": {"study", "report", "cli"},
    "view": {"study", "cli", "sspgen"},
}


def imported_modules(path: pathlib.Path) -> list[tuple[int, str]]:
    """(line, absolute module name) of every import in a module, lazy ones in functions and
    TYPE_CHECKING blocks included."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            assert node.level == 0, f"{path}:{node.lineno}: relative import"
            out += [(node.lineno, node.module)]
            out += [(node.lineno, f"{node.module}.{a.name}") for a in node.names]
    return out


def modules(part: str) -> list[pathlib.Path]:
    """Every module of a sub-package, those of its folders included."""
    found = sorted((PACKAGE / part).rglob("*.py"))
    assert found, f"freefloat/{part} has no module"
    return found


def module_name(path: pathlib.Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


# The engine's folders in the order of a run (freefloat/cosim/__init__.py): each may import the
# folders named here, nothing else of the engine; master.py and access.py, beside them, any.
COSIM_FOLDERS = {
    "isolation": set(),
    "loading": {"isolation"},
    "changes": {"loading"},
    "recording": {"loading", "changes"},
    "stepping": {"isolation", "loading", "changes", "recording"},
}


@pytest.mark.parametrize("part", sorted(FORBIDDEN))
def test_sub_package_imports_nothing_it_must_not(part):
    bad = []
    for path in modules(part):
        for line, name in imported_modules(path):
            head = name.split(".")
            if head[0] == "freefloat" and len(head) > 1 and head[1] in FORBIDDEN[part]:
                bad.append(f"{path.relative_to(PACKAGE.parent)}:{line}: imports {name}")
    assert not bad, "\n".join(bad)


def test_sspgen_needs_only_the_standard_library():
    """The build runs the SSP generator with the system's Python, before .venv has anything."""
    import sys
    bad = [f"{p.name}:{line}: {name}" for p in modules("sspgen")
           for line, name in imported_modules(p)
           if name.split(".")[0] not in sys.stdlib_module_names
           and name.split(".")[0] != "freefloat" and name != "__future__"]
    assert not bad, bad


def test_the_rule_catches_a_forbidden_import(tmp_path):
    """The walk sees a lazy import inside a function, so the rule above can fail."""
    f = tmp_path / "m.py"
    f.write_text("def f():\n    from freefloat.study.sweep import sweep\n")
    assert (2, "freefloat.study.sweep.sweep") in imported_modules(f)


def test_no_module_is_over_400_lines():
    long = [f"{p.relative_to(PACKAGE.parent)}: {n} lines" for p in PACKAGE.rglob("*.py")
            if (n := len(p.read_text().splitlines())) > 400]
    assert not long, long


def test_every_sub_package_says_what_it_owns_and_may_import():
    inits = list(PACKAGE.glob("*/__init__.py")) + list(PACKAGE.glob("*/*/__init__.py"))
    assert len(inits) > len(FORBIDDEN), inits
    for init in inits:
        doc = ast.get_docstring(ast.parse(init.read_text())) or ""
        assert "import" in doc and len(doc.split()) > 20, f"{init}: no docstring of its rules"


def test_the_names_the_readme_shows_still_work():
    import freefloat
    from freefloat import Master as TopMaster
    from freefloat import simulate as top_simulate
    from freefloat.cosim.master import Master as EngineMaster
    from freefloat.cosim.master import simulate as engine_simulate
    from freefloat.master import Master, simulate
    from freefloat.study.sweep import sweep as study_sweep
    from freefloat.sweep import sweep
    assert (Master, simulate, sweep) == (EngineMaster, engine_simulate, study_sweep)
    assert (TopMaster, top_simulate) == (EngineMaster, engine_simulate)
    # Once freefloat.sweep (the module) is imported, it is the package's attribute of that
    # name: it runs the sweep when called (the function itself: see the fresh process below).
    from freefloat import sweep as top_sweep
    assert top_sweep is freefloat.sweep and callable(top_sweep)
    with pytest.raises(AttributeError, match="no attribute 'Nothing'"):
        freefloat.Nothing  # noqa: B018 (the lookup is the test)


def _fresh(code: str) -> str:
    """What a fresh interpreter prints running code (this checkout first on its path)."""
    import subprocess
    import sys
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=PACKAGE.parent, check=True)
    return done.stdout.strip()


def test_the_package_gives_simulate_master_and_sweep_when_asked():
    code = ("from freefloat import Master, simulate, sweep\n"
            "from freefloat.cosim.master import Master as M, simulate as s\n"
            "from freefloat.study.sweep import sweep as w\n"
            "print((Master, simulate, sweep) == (M, s, w))")
    assert _fresh(code) == "True"


@pytest.mark.parametrize("module", ["freefloat", "freefloat.errors", "freefloat.sspgen.writer"])
def test_the_build_time_modules_import_no_engine(module):
    """The build runs freefloat.sspgen.writer with the system's Python, before numpy or fmpy
    exist: importing it (or the package, or its errors) must not import the engine."""
    code = (f"import sys, {module}\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] in "
            "('numpy', 'fmpy', 'lxml') or m.startswith(('freefloat.cosim', 'freefloat.study'))))")
    assert _fresh(code) == "[]"


def test_the_run_command_imports_nothing_of_the_replay_it_does_not_draw():
    """`freefloat run` writes parameters.json with freefloat.view.results; without --view it
    needs neither the page, the robot model nor the robot reader they import (their import
    is part of every run's start)."""
    code = ("import sys, freefloat.view.results, freefloat.cli.commands\n"
            "print(sorted(m for m in sys.modules if m.startswith(('freefloat.robot', "
            "'freefloat.view.page', 'freefloat.view.robot', 'matplotlib'))))\n"
            "from freefloat.view import RobotModel\n"
            "print('freefloat.view.robot' in sys.modules)")
    assert _fresh(code).splitlines() == ["[]", "True"]


def test_the_engine_is_folders_and_each_folder_imports_only_those_before_it():
    cosim = PACKAGE / "cosim"
    folders = {p.name for p in cosim.iterdir() if (p / "__init__.py").exists()}
    assert folders == set(COSIM_FOLDERS), folders
    flat = sorted(p.name for p in cosim.glob("*.py") if p.name != "__init__.py")
    assert flat == ["access.py", "master.py"], f"freefloat/cosim has loose modules: {flat}"
    bad = []
    for folder, allowed in COSIM_FOLDERS.items():
        for path in modules(f"cosim/{folder}"):
            for line, name in imported_modules(path):
                head = name.split(".")
                if head[:2] == ["freefloat", "cosim"] and len(head) > 2 and head[2] != folder \
                        and head[2] not in allowed:
                    bad.append(f"{path.relative_to(PACKAGE.parent)}:{line}: imports {name}")
    assert not bad, "\n".join(bad)


def import_graph() -> dict[str, set[str]]:
    """Module -> the package's modules it imports (lazy and TYPE_CHECKING ones included)."""
    paths = {module_name(p): p for p in PACKAGE.rglob("*.py")}
    graph = {}
    for name, path in paths.items():
        deps = set()
        for _, imported in imported_modules(path):
            while imported and imported not in paths:  # 'pkg.mod.Name' -> 'pkg.mod'
                imported = imported.rpartition(".")[0]
            if imported and imported != name and not name.startswith(imported + "."):
                deps.add(imported)
        graph[name] = deps
    return graph


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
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
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_module_imports_itself_through_others():
    """No import circle between modules, counting imports inside functions and for typing (a
    package's __init__ re-exporting its modules is not a circle: it is skipped above)."""
    assert circles(import_graph()) == []


def test_the_circle_check_can_fail():
    assert circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def folders_to_name() -> list[str]:
    """The folders a reader looks for in ARCHITECTURE.md: the repository's top-level ones, each
    FMU's, each part of the package and of the engine, each kind of test."""
    root = PACKAGE.parent
    tracked = {pathlib.Path(p).parent for p in subprocess.run(
        ["git", "ls-files"], cwd=root, capture_output=True, text=True, check=True).stdout.split()}
    tops = {p.parts[0] for p in tracked if p.parts and p.parts[0] != "."}
    found = set(tops)
    for parent in ("fmu", "freefloat", "freefloat/cosim", "tests"):
        found |= {str(p.relative_to(root)) for p in (root / parent).iterdir()
                  if p.is_dir() and p.name != "__pycache__" and any(
                      q == p.relative_to(root) or p.relative_to(root) in q.parents
                      for q in tracked)}
    return sorted(found)


def test_architecture_names_every_folder():
    text = (PACKAGE.parent / "ARCHITECTURE.md").read_text()
    missing = []
    for folder in folders_to_name():
        parts = folder.split("/")
        forms = {folder, "/".join(parts[-2:])}
        if parts[0] == "freefloat":
            forms.add(".".join(parts))
        if not any(f"`{f}" in text for f in forms):
            missing.append(folder)
    assert not missing, f"ARCHITECTURE.md does not name: {missing}"
    assert "freefloat/cosim/loading" in folders_to_name()  # the walk reaches the engine's folders


def exception_classes_outside_errors(package: pathlib.Path = PACKAGE) -> list[str]:
    """Classes deriving from an exception type (a base named *Error or Exception) defined
    anywhere in the package but its errors.py."""
    found = []
    for path in package.rglob("*.py"):
        if path == package / "errors.py":
            continue
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.ClassDef) and any(
                    (isinstance(b, ast.Name) and (b.id.endswith("Error") or b.id == "Exception"))
                    or (isinstance(b, ast.Attribute) and b.attr.endswith("Error"))
                    for b in node.bases):
                found.append(f"{path.relative_to(package.parent)}:{node.lineno}: {node.name}")
    return found


def test_every_exception_type_is_in_errors_py(tmp_path):
    assert exception_classes_outside_errors() == []
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "errors.py").write_text("class AError(Exception):\n    pass\n")
    (tmp_path / "pkg" / "m.py").write_text("import errors\nclass B(errors.AError):\n    pass\n")
    assert exception_classes_outside_errors(tmp_path / "pkg") == ["pkg/m.py:2: B"]


def test_every_package_folder_is_installed():
    """pyproject.toml lists the packages by name: a folder of the package missing there would
    be left out of a wheel (pip install .), though an editable install still finds it."""
    import tomllib
    listed = set(tomllib.loads((PACKAGE.parent / "pyproject.toml").read_text())
                 ["tool"]["setuptools"]["packages"])
    folders = {module_name(init) for init in PACKAGE.rglob("__init__.py")}
    assert folders == listed, {"not listed": folders - listed, "no folder": listed - folders}
