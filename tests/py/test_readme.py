"""The README's first screen walked as a new user would: its first 60 lines say what FreeFloat
is (with the replay's picture), name the two make targets, one `freefloat run` line, three
lines of Python, the variants and where to go next; each command is run as written, from a
directory whose dist/ is the built one, and its output is checked against what the text says
it prints and writes."""

from __future__ import annotations

import math
import os
import re
import shlex
import subprocess
import sys
import zipfile
from pathlib import Path

import pyarrow.parquet as pq
import pytest

ROOT = Path(__file__).resolve().parents[2]
FIRST_SCREEN = 60
FENCE = re.compile(r"^```(\w*)\n(.*?)^```$", re.MULTILINE | re.DOTALL)
LINK = re.compile(r"\]\(([^)\s]+)\)")


def first_screen() -> str:
    return "".join((ROOT / "README.md").read_text(encoding="utf-8").splitlines(True)[:FIRST_SCREEN])


def blocks(text: str, lang: str) -> list[str]:
    """The bodies of the fenced code blocks of one language, in order."""
    return [body for kind, body in FENCE.findall(text) if kind == lang]


def shell_commands(text: str) -> list[list[str]]:
    """Every command of the sh blocks: continuation lines joined, comments dropped."""
    out = []
    for body in blocks(text, "sh"):
        for line in body.replace("\\\n", " ").splitlines():
            words = shlex.split(line, comments=True)
            if words:
                out.append(words)
    return out


def freefloat_argv(words: list[str]) -> list[str]:
    """A `freefloat` command line as the user's shell runs it: the console script of this
    environment (the set-up's .venv/bin/freefloat), else `python -m freefloat`."""
    script = Path(sys.executable).parent / "freefloat"
    head = [str(script)] if script.is_file() else [sys.executable, "-m", "freefloat"]
    return head + words[1:]


@pytest.fixture()
def user_dir(tmp_path: Path, dist_dir: Path, freefloat_ssp: Path) -> Path:
    """A fresh working directory whose dist/ is the built one, as the checkout's is."""
    (tmp_path / "dist").symlink_to(dist_dir.resolve(), target_is_directory=True)
    return tmp_path


def test_the_first_screen_holds_what_a_new_user_needs():
    text = first_screen()
    assert text.startswith("# FreeFloat\n")
    assert "FMI 2.0 and 3.0 co-simulation" in text and "SSP" in text
    assert "](docs/replay_table4.png)" in text, "the first screen shows the replay's picture"
    commands = shell_commands(text)
    assert ["make", "table4"] in commands and ["make", "test"] in commands
    runs = [w for w in commands if Path(w[0]).name == "freefloat" and w[1] == "run"]
    assert len(runs) == 1, f"one `freefloat run` line on the first screen, found {runs}"
    python = blocks(text, "python")
    assert len(python) == 1 and len(python[0].strip().splitlines()) == 3
    assert python[0].startswith("from freefloat import simulate\n")
    assert "Where to go next" in text


def test_every_guide_page_is_linked_from_the_first_screen():
    """No page of docs/ is an orphan: the README's list reaches each one."""
    linked = {(ROOT / target.split("#")[0]).resolve() for target in LINK.findall(first_screen())}
    pages = sorted((ROOT / "docs").glob("*.md"))
    assert len(pages) >= 10, f"the guide's pages are missing: {pages}"
    missing = [p.name for p in pages if p.resolve() not in linked]
    assert not missing, f"docs pages the README's first screen does not link: {missing}"
    assert (ROOT / "bench" / "README.md").resolve() in linked


def test_the_make_targets_named_exist_and_do_what_the_text_says():
    """`make table4` runs the Table 4 scenario with the replay into out/table4; `make test`
    lints, builds and runs ctest and pytest; CI runs the same `make test`."""
    named = [w[1] for w in shell_commands(first_screen()) if w[0] == "make"]
    assert named == ["table4", "test"]
    makefile = (ROOT / "Makefile").read_text()
    for target in named:
        assert re.search(rf"^{target}:", makefile, re.MULTILINE), f"no rule for `make {target}`"

    def dry(target: str) -> str:
        # the make running these tests passes its flags down: the dry run is a user's own
        env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL")}
        p = subprocess.run(["make", "-n", "-C", str(ROOT), target], capture_output=True,
                           text=True, env=env)
        assert p.returncode == 0, p.stderr
        return p.stdout
    table4 = dry("table4")
    assert "build/setup.sh" in table4 and "freefloat_dist" in table4
    assert "-m freefloat table4 --view --out out/table4" in table4
    test = dry("test")
    for step in ("build/setup.sh", "clang-format", "ruff check", "ctest", "pytest"):
        assert step in test, f"`make test` does not run {step}"
    assert "make test" in (ROOT / ".ci" / "run").read_text().split("\n", 3)[-1]


def test_the_table4_figures_quoted_are_those_of_the_scenarios_page():
    """The first screen quotes the RMS of each law; docs/scenarios.md holds the table that
    test_table4 checks against the runs to its printed digits."""
    quoted = re.search(r"no adaptation ([\d.]+), gradient law ([\d.]+), composite law ([\d.]+)",
                       " ".join(first_screen().split()))
    assert quoted, "the first screen no longer quotes the three RMS figures"
    page = (ROOT / "docs" / "scenarios.md").read_text()
    for law, figure in zip(("none", "gradient", "composite"), quoted.groups()):
        assert re.search(rf"^\| {law} \| {re.escape(figure)} \|", page, re.MULTILINE), \
            f"docs/scenarios.md's Table 4 gives another figure for {law} than {figure}"


def test_the_variants_listed_are_the_archives(freefloat_ssp: Path):
    rows = re.findall(r"^\| (`\w+`(?:, `\w+`)*)(?: \(default\))? \|", first_screen(), re.MULTILINE)
    listed = [name for row in rows for name in re.findall(r"`(\w+)`", row)]
    with zipfile.ZipFile(freefloat_ssp) as z:
        ssds = {Path(n).stem for n in z.namelist() if n.endswith(".ssd") and "/" not in n}
    assert sorted(listed) == sorted(ssds)
    assert "| `SystemStructure` (default) |" in first_screen()
    from freefloat.cosim.loading.archive import ALIASES
    by_law = dict(re.findall(r"^\| `(\w+)`(?: \(default\))? \| `(\w+)` \|", first_screen(),
                             re.MULTILINE))
    assert by_law == {v: a for a, v in ALIASES.items()}, "the law column is the master's aliases"


def run_line(user_dir: Path) -> subprocess.CompletedProcess:
    (words,) = [w for w in shell_commands(first_screen()) if Path(w[0]).name == "freefloat"]
    p = subprocess.run(freefloat_argv(words), cwd=user_dir, capture_output=True, text=True,
                       timeout=600)
    assert p.returncode == 0, f"{shlex.join(words)}: exit {p.returncode}\n{p.stderr}"
    return p


def python_lines(user_dir: Path) -> subprocess.CompletedProcess:
    (code,) = blocks(first_screen(), "python")
    p = subprocess.run([sys.executable, "-c", code], cwd=user_dir, capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, f"the README's Python lines failed:\n{p.stderr}"
    return p


def test_the_run_line_prints_its_rms_and_writes_the_files_named(user_dir: Path):
    p = run_line(user_dir)
    rms = re.search(r"position RMS error[^:]*: ([0-9.e+-]+) m", p.stdout)
    assert rms, f"no position RMS error printed:\n{p.stdout}"
    assert 0 < float(rms.group(1)) < math.inf
    text = " ".join(first_screen().split())
    after = text[text.index("--out out/run"):]
    named = re.findall(r"`(out/run/[\w.]+)`", after[:after.index("The same from Python")])
    assert len(named) >= 2, "the text after the run line names the files it writes"
    for name in named:
        assert (user_dir / name).is_file(), f"{name} not written: {sorted(user_dir.rglob('*'))}"
    assert "and plots" in after and list((user_dir / "out" / "run").glob("*.png")), "no plots"


def test_the_python_lines_print_the_run_lines_largest_error(user_dir: Path):
    """The three lines run the same case as the run line (the Composite variant, a 50 kg target,
    5 s): the figure they print is the largest |e_p[1]| of the run line's result, exactly (both
    go through the same master, and a streamed result holds the in-memory rows bit for bit)."""
    printed = python_lines(user_dir).stdout.split()
    assert len(printed) == 1, f"the Python lines print one figure, not {printed}"
    figure = float(printed[0])
    run_line(user_dir)
    e_p1 = pq.read_table(user_dir / "out" / "run" / "result.parquet",
                         columns=["controller.e_p[1]"]).column(0).to_numpy()
    assert figure == float(abs(e_p1).max())
    # The composite law's |e_p| peaks at 0.75 mm with the chapter's 87.5 kg target
    # (docs/scenarios.md) and the error grows with the target's mass (docs/studies.md), so the
    # 50 kg target stays below it; without adaptation the same 5 s reach about 1.9 mm in x.
    assert 0 < figure < 0.75e-3
