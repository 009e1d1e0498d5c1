"""DESIGN.md is the contract the code cites as "DESIGN §n": every such citation in a tracked file
must name a section the document has, and the document numbers its sections 1..N in order, so
that a section renumbered or removed shows up here with every file:line that still cites it."""

import pathlib
import re
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SECTION = "\u00a7"  # written as an escape so that the made-up citations below cite nothing

# Between two parts of a citation: spaces and line breaks, and the comment markers a wrapped
# comment repeats at the start of its next line (# Python, CMake, TOML; // and * C and C++).
_GAP = r"(?:\s|#|//|\*)*"
# A number after the sign: "§8"; more of them: "§8, §15", "§2 and §7"; a range: "§2–§3",
# "§5-6" (the sign optional after the dash only: after a comma a bare number is prose).
_MORE = rf"{_GAP}(?:(?:,|\band\b){_GAP}{SECTION}|[-\u2013]{_GAP}{SECTION}?)\s*\d+"
CITATION = re.compile(
    rf"(?<![A-Za-z_])DESIGN(?:\.md)?{_GAP}{SECTION}\s*\d+(?:{_MORE})*")
_NUMBER = re.compile(rf"([-\u2013]?){_GAP}{SECTION}?\s*(\d+)")
HEADING = re.compile(r"^## (?:(\d+)\. )?(.*)$", re.MULTILINE)


def cited_sections(citation: str) -> list[int]:
    """The section numbers of one citation, a range expanded ("§2–§4" is 2, 3, 4)."""
    out: list[int] = []
    for dash, number in _NUMBER.findall(citation[citation.index(SECTION):]):
        n = int(number)
        out += range(out[-1] + 1, n + 1) if dash and out and n > out[-1] else [n]
    return out


def citations(text: str) -> list[tuple[int, str, list[int]]]:
    """(line, the citation as written, its section numbers) for every DESIGN citation of a text;
    the line is the one where the citation starts."""
    return [(text.count("\n", 0, m.start()) + 1, " ".join(m.group().split()),
             cited_sections(m.group())) for m in CITATION.finditer(text)]


def unresolved(files: dict[str, str], sections: set[int]) -> list[str]:
    """'file:line: citation (no §n)' for every citation naming a section outside `sections`."""
    return [f"{name}:{line}: {cited} (no {', '.join(f'{SECTION}{n}' for n in missing)})"
            for name, text in sorted(files.items())
            for line, cited, numbers in citations(text)
            if (missing := [n for n in numbers if n not in sections])]


def tracked_texts() -> dict[str, str]:
    """Every tracked file of the checkout that is UTF-8 text, by its path in the repository."""
    listed = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, text=True)
    assert listed.returncode == 0, f"git ls-files failed (not a checkout?): {listed.stderr}"
    out = {}
    for name in filter(None, listed.stdout.split("\0")):
        path = ROOT / name
        if not path.is_file():
            continue  # deleted in the work tree, not yet committed
        try:
            out[name] = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue  # a binary file (images, archives) holds no citation
    return out


def design_headings() -> list[tuple[int | None, str]]:
    """(number or None, title) of every '## ' heading of DESIGN.md, in order."""
    text = (ROOT / "DESIGN.md").read_text(encoding="utf-8")
    return [(int(n) if n else None, title) for n, title in HEADING.findall(text)]


def test_design_numbers_its_sections_1_to_n_in_order():
    headings = design_headings()
    unnumbered = [title for n, title in headings if n is None]
    assert not unnumbered, f"DESIGN.md: '## ' headings without a number: {unnumbered}"
    numbers = [n for n, _ in headings]
    # §17-19 (the capture, trees, FMI 3.0) are the shared contract's numbers and are written as
    # each lands, so one may come before another: past §16, increasing with no other number.
    core = [n for n in numbers if n <= 16]
    later = [n for n in numbers if n > 16]
    assert core == list(range(1, 17)) and numbers == core + later, f"DESIGN.md: {numbers}"
    assert later == sorted(set(later)) and set(later) <= {17, 18, 19}, f"DESIGN.md: {numbers}"
    assert len(numbers) >= 16, "DESIGN.md has fewer sections than the code has long cited"


def test_every_design_citation_resolves_to_a_section():
    sections = {n for n, _ in design_headings()}
    files = tracked_texts()
    found = sum(len(citations(text)) for text in files.values())
    # The repository cites DESIGN some 230 times; finding far fewer means the pattern broke
    # (a scan that matches nothing would pass every check below).
    assert found > 100, f"only {found} DESIGN citations found in {len(files)} tracked files"
    bad = unresolved(files, sections)
    assert not bad, "citations of sections DESIGN.md does not have:\n" + "\n".join(bad)


@pytest.mark.parametrize("text, numbers", [
    ("(DESIGN §4)", [4]),
    ("DESIGN §8, §15).", [8, 15]),
    ("DESIGN §1, §5, §7", [1, 5, 7]),
    ("DESIGN §2 and §7", [2, 7]),
    ("DESIGN §2–§4", [2, 3, 4]),
    ("DESIGN §5-6): dist/controller.fmu", [5, 6]),
    ("DESIGN.md §13", [13]),
    ("the core's convention, DESIGN\n  §13); fixed", [13]),
    ("# wired (DESIGN §5,\n# §11): more", [5, 11]),
    ("DESIGN §7, 20 s at 1 ms", [7]),
    ("DESIGN §5, m, world", [5]),
])
def test_the_parser_reads_each_form_of_citation(text, numbers):
    assert [n for _, _, n in citations(text)] == [numbers]


def test_the_parser_reports_a_citation_of_a_missing_section():
    """A made-up file citing a section that does not exist is reported with its file:line, and
    prose that merely names DESIGN is no citation."""
    files = {"fmu/x/src/x.cpp": f"// fine (DESIGN {SECTION}3)\n// gone (DESIGN {SECTION}5, "
                                f"{SECTION}42)\n",
             "README.md": f"where each DESIGN section lives\nREDESIGN {SECTION}99\n"}
    assert unresolved(files, set(range(1, 17))) == [
        f"fmu/x/src/x.cpp:2: DESIGN {SECTION}5, {SECTION}42 (no {SECTION}42)"]


# A repository path written in backquotes in a document: `fmu/plant/README.md`, `freefloat/cosim/`.
PATH = re.compile(r"`([A-Za-z0-9_.\-]+(?:/[A-Za-z0-9_.\-]+)+/?)`")


def cited_paths(text: str, tops: set[str]) -> list[tuple[int, str]]:
    """(line, path) of every backquoted path of a text that starts at a top-level folder of the
    repository (others, such as `include/...` in a folder's README, are relative to it)."""
    return [(text.count("\n", 0, m.start()) + 1, m.group(1).rstrip("/"))
            for m in PATH.finditer(text) if m.group(1).split("/")[0] in tops]


def test_the_documents_name_only_paths_that_exist(build_dir):
    """DESIGN.md, ARCHITECTURE.md and the READMEs name files and folders a reader will look for:
    each is in the repository, or is made by the set-up (git-ignored: freefloat/view/vendor)
    or by the build (a program in the build directory, such as tests/fuzz/fmi_fuzz)."""
    tracked = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                             check=True).stdout.split()
    known = set(tracked) | {str(d) for p in tracked for d in pathlib.PurePath(p).parents}
    tops = {p.split("/")[0] for p in tracked if "/" in p}
    docs = sorted({"DESIGN.md", "ARCHITECTURE.md", *guide_pages()}
                  | {p for p in tracked if p.endswith("README.md")})
    missing = []
    for doc in docs:
        for line, path in cited_paths((ROOT / doc).read_text(), tops):
            if path in known or (build_dir / path).exists():
                continue
            ignored = subprocess.run(["git", "check-ignore", "-q", path], cwd=ROOT).returncode
            if ignored != 0:
                missing.append(f"{doc}:{line}: {path}")
    assert not missing, "\n".join(missing)


def guide_pages() -> list[str]:
    """The user's guide: README.md and the pages of docs/ (on disk, committed or not)."""
    return ["README.md", *sorted(f"docs/{p.name}" for p in (ROOT / "docs").glob("*.md"))]


# A Markdown link or image: [text](target) or ![alt](target); the target up to a space or ")".
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")


def slug(heading: str) -> str:
    """The anchor GitHub gives a heading: lower case, punctuation dropped, spaces to '-'."""
    text = re.sub(r"[`*]", "", heading.strip().lower())
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def anchors(text: str) -> set[str]:
    """The anchors of a Markdown text's headings (outside code blocks)."""
    text = re.sub(r"^```.*?^```", "", text, flags=re.MULTILINE | re.DOTALL)
    return {slug(h) for h in re.findall(r"^#{1,6} (.+)$", text, re.MULTILINE)}


def broken_links(doc: str, text: str) -> list[str]:
    """'doc:line: target' for every relative link of a document whose file (relative to the
    document) or heading anchor does not exist; links with a scheme (https:, mailto:) are not
    followed."""
    bad = []
    for m in LINK.finditer(text):
        target = m.group(1)
        if re.match(r"[a-z][a-z0-9+.-]*:", target):
            continue
        path, _, fragment = target.partition("#")
        file = (ROOT / doc).parent / path if path else ROOT / doc
        ok = file.exists()
        if ok and fragment and file.suffix == ".md":
            ok = fragment in anchors(file.read_text(encoding="utf-8"))
        if not ok:
            bad.append(f"{doc}:{text.count(chr(10), 0, m.start()) + 1}: {target}")
    return bad


def test_every_relative_link_of_the_guide_resolves():
    """README.md, docs/*.md and bench/README.md link each other: every relative link names a
    file that exists, and a '#anchor' one of that page's headings."""
    docs = [*guide_pages(), "bench/README.md"]
    assert len(docs) >= 10, docs
    texts = {doc: (ROOT / doc).read_text(encoding="utf-8") for doc in docs}
    assert sum(len(LINK.findall(t)) for t in texts.values()) > 30, "the link pattern broke"
    bad = [b for doc, text in texts.items() for b in broken_links(doc, text)]
    assert not bad, "links to nothing:\n" + "\n".join(bad)


def test_a_broken_link_is_reported():
    text = ("[ok](scenarios.md#scripted-scenarios) ![pic](replay_table4.png) [here](#table-4)\n"
            "[gone](nowhere.md) [bad anchor](scenarios.md#no-such-heading) "
            "[web](https://example.org/x.md) [not here](#no-such-heading)")
    assert broken_links("docs/scenarios.md", text) == [
        "docs/scenarios.md:2: nowhere.md", "docs/scenarios.md:2: scenarios.md#no-such-heading",
        "docs/scenarios.md:2: #no-such-heading"]
    assert slug("Isolating an FMU from its crashes (`--isolate`)") == \
        "isolating-an-fmu-from-its-crashes---isolate"


def test_a_path_that_is_not_there_is_reported():
    text = "see `fmu/plant/README.md` and\n`fmu/nowhere/x.cpp`, `include/a.hpp`"
    assert cited_paths(text, {"fmu"}) == [(1, "fmu/plant/README.md"), (2, "fmu/nowhere/x.cpp")]
