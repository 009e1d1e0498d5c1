"""The package's layout rules (ARCHITECTURE.md), checked on the source so that they stay true:
which sub-package may import which, module sizes, and the public names the README shows."""

import ast
import pathlib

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
    found = sorted((PACKAGE / part).glob("*.py"))
    assert found, f"freefloat/{part} has no module"
    return found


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
    for init in PACKAGE.glob("*/__init__.py"):
        doc = ast.get_docstring(ast.parse(init.read_text())) or ""
        assert "import" in doc and len(doc.split()) > 20, f"{init}: no docstring of its rules"


def test_the_names_the_readme_shows_still_work():
    from freefloat.cosim.master import Master as EngineMaster
    from freefloat.cosim.master import simulate as engine_simulate
    from freefloat.master import Master, simulate
    from freefloat.study.sweep import sweep as study_sweep
    from freefloat.sweep import sweep
    assert (Master, simulate, sweep) == (EngineMaster, engine_simulate, study_sweep)
