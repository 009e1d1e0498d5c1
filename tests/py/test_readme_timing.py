"""Timing figures live in bench/README.md only, with the date, the machine and the script that
prints them; the README and the guide's pages (docs/*.md) link there. A figure of wall or CPU
time, a rate, a speed ratio or a machine's load in those pages fails here.

What counts as a timing figure (TIMING): durations in µs or ns (nothing simulated is that short
in this project's text: steps are 1 ms or 0.5 ms, written in ms); rates (steps/s, runs/min,
MB/s, ...); core-seconds and core-hours; durations in minutes or hours (simulated time is
written in s); a number followed by × or x (a ratio: "1.29×", "1.18x"), and "times faster";
seconds followed by wall, CPU, loop or stepping ("3 s of loop"); wall or CPU followed by a
number; the machine's load ("load ≈ 1.5"); "in 46 s on 2 workers"; "takes 3 s"; "loops of".
Simulated time ("0 to 20 s", "at t = 1 s", "within 3 s", "every 5 s", "1 ms step") and sizes
(MB, GB) are not timing figures and must not match."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

TIMING = re.compile("|".join([
    r"\d\s*(?:µs|us|ns)\b",
    r"\b(?:steps|runs|rows|calls)\s*/\s*(?:s|min|h)\b",
    r"\b[KMG]i?B\s*/\s*s\b",
    r"\d\s*(?:core-s|core-hours?)\b",
    r"\d\s*(?:min|h)\b",
    r"\d\s?[×x](?=[\s,;:.)|]|$)",
    r"\b(?:times|×)\s+(?:faster|slower|quicker)\b",
    r"\d\s*m?s\s+(?:of\s+)?(?:wall|CPU|cpu|client CPU|loop|stepping)\b",
    r"\b(?:wall|CPU|cpu)(?:[- ](?:time|clock))?\s*(?:\[s\])?\s*(?:of|:|=)?\s*\d",
    r"\bload\s*(?:≈|~|=|of)?\s*\d",
    r"\bin\s+\d+(?:\.\d+)?\s*m?s\s+on\b",
    r"\btak(?:es|e|ing|en)\s+(?:about\s+|some\s+)?\d+(?:\.\d+)?\s*(?:m?s|min|h)\b",
    r"\bloops?\s+of\s+\d",
]))


def timing_figures(text: str) -> list[tuple[int, str]]:
    """(line, the match) for every timing figure of a text."""
    return [(text.count("\n", 0, m.start()) + 1, " ".join(m.group().split()))
            for m in TIMING.finditer(text)]


def guide_pages() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def test_the_readme_and_the_guide_hold_no_timing_figure():
    pages = guide_pages()
    assert len(pages) >= 10, f"the guide's pages are missing: {pages}"
    found = [f"{p.relative_to(ROOT)}:{line}: {m}" for p in pages
             for line, m in timing_figures(p.read_text(encoding="utf-8"))]
    assert not found, ("timing figures belong in bench/README.md (with the date, the machine "
                       "and the script), the pages link there:\n" + "\n".join(found))


# Sentences of the README before the figures moved (each held a timing figure).
TIMED = [
    "| freefloat (Gauss–Seidel) | 0.415 | 0.55 (with loading) | 48215 | 1.00× | 0.003606846 |",
    "it costs about 2 µs per macro step where the Python loop cost 30–40",
    "1 worker 237 runs/min whole, 1168 steady",
    "(195 runs in 46 s on 2 worker processes of the nearly idle development machine",
    "`g++-mingw-w64-x86-64-win32` and `wine64` with their dependencies, about 2 min of",
    "a fresh clone's whole `.ci/run` took 3 min 6 s",
    "pytest suite takes about 140 s with that cache empty",
    "20 s run at 1 ms with the controller isolated takes about 3 s of loop instead of 0.25",
    "| work | 4.5·10⁵ core-s = 125 core-hours | 1.3·10⁴ core-s = 3.6 core-hours |",
    "One run on the two cores of the development machine, nearly idle (load ≈ 1.5)",
    "the client process spends about 1.2 ms of CPU a run",
    "loops of 0.377 s (`dist/`), 0.384 s (chapter)",
    "ours 0.516 s wall but 0.69 s CPU against the monolithic loop's 0.438 / 0.44 (1.18x wall",
    "writing the 14 MB CSV at 12 MB/s",
    "the C loop is three times faster",
    "Composite.ssd: 5000 steps of 0.001 s to t = 5 s in 0.08 s (61069 steps/s)",
]

# Sentences of the guide that name simulated time, settings and sizes, not timings.
UNTIMED = [
    "the motion of DESIGN §7 (0 to 20 s, 1 ms communication step) once per adaptation law",
    "The composite law drives the mass estimate to the true 87.5 kg within 3 s",
    "base thrusters: 20 N along base x from 3 to 3.25 s, −20 N to 3.5 s (5 N s given and back)",
    "| `timeout` | s per run (default 3600): a run that takes longer becomes an error row |",
    "`DIR/.parts/` gets at most one part every 5 s, of at most 10 000 rows",
    "then 1 s over the median run time of the latest 256 rows",
    "Study targets.toml: 65 cases × 3 variants, 0 to 20 s, step 1 ms",
    "the deviation magnified ×10 (dotted)",
    "one self-contained file (1.3 MB for the three 20 s runs of Table 4, of which 0.8 MB",
    "`fmi2DoStep` at t = 1 s (killed by SIGSEGV, in its own process)",
    "its filter lags W by 1/λ = 8 ms, against the 3 s in which the mass is identified",
    "none about 2.3 times gradient, gradient about 10 times composite",
    "`--real-time [FACTOR]` | sleep between steps so that simulated time follows the wall clock",
    "the 2000 s run within 1.2 times the 20 s run's peak",
]


@pytest.mark.parametrize("sentence", TIMED)
def test_a_timing_figure_is_found(sentence: str):
    assert timing_figures(sentence), sentence


@pytest.mark.parametrize("sentence", UNTIMED)
def test_simulated_time_and_sizes_are_not_timing_figures(sentence: str):
    assert not timing_figures(sentence)


def test_the_figures_are_in_bench_readme_with_their_date_machine_and_script():
    """bench/README.md holds the figures (the pattern finds them there: it matches the real
    text, not only the examples above), says when and where they were measured, and names
    every script `make bench` runs."""
    text = (ROOT / "bench" / "README.md").read_text(encoding="utf-8")
    assert len(timing_figures(text)) >= 30
    assert "December 2026" in text and "2 cores, Debian bookworm" in text
    scripts = sorted(p.name for p in (ROOT / "bench").glob("*.py"))
    assert scripts and not [s for s in scripts if f"`bench/{s}`" not in text]
