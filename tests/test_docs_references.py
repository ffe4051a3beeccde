"""No file of the repository refers to a document that is not in it.

Scans README.md, docs/, src/, benchmarks/ and tests/ for

* citations of a design document kept outside the repository (the old "S-P-E-C" file, its
  "section N.N" numbers, the shared folder beside the repository, the paper's text file);
* names of Markdown files (``docs/model.md``, ``reproduction.md``): each must be a file of
  the repository (or one of the files ``swarmpath bench`` writes into its results folder);
* citations ``model.md §N.N``: each section must be a numbered heading of docs/model.md;
* relative Markdown links and images in every ``.md`` file: each target must exist, and an
  anchor (``model.md#26-total-cost-and-infeasibility``) must be a heading of its file.

The checker is also run on a small made-up tree with one defect of each kind, so a checker
that finds nothing cannot pass. (This file, whose made-up tree is all deliberate defects, is
left out of the scan of the real one.)
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCANNED = ("README.md", "docs", "src", "benchmarks", "tests")
TEXT_SUFFIXES = {".md", ".py", ".toml", ".txt", ".cfg", ".ini", ".json", ".yaml", ".yml", ".html", ".js"}
SKIPPED_DIRS = {"__pycache__", ".pytest_cache", ".hypothesis"}
OUTPUTS = {"summary.md", "stats.md", "dynamic_summary.md"}
"""Markdown files that ``swarmpath bench`` writes into its results folder (not repo documents)."""

OUTSIDE = (
    (re.compile(r"\bSPEC\b"), "cites the design document kept outside the repository"),
    (re.compile(r"\.\./shared"), "points outside the repository"),
    (re.compile(r"(?<![\w/])shared/(?:seed|data|SPEC)"), "points outside the repository"),
    (re.compile(r"ipsoboa-paper\.txt"), "points to the paper's text, which is not in the repository"),
)
MD_NAME = re.compile(r"(?<![\w./-])((?:[\w.-]+/)*[\w.-]+\.md)(?![\w-])")
LINK = re.compile(r"!?\[(?:[^\]\n]*)\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
MODEL_CITATION = re.compile(r"model\.md[`\])]*\s*§\s*(\d+(?:\.\d+)*)")
HEADING = re.compile(r"^(#{1,6})\s+(.+?)\s*#*\s*$")
FENCE = re.compile(r"^(```|~~~).*?^\1", re.S | re.M)
INLINE_CODE = re.compile(r"`[^`\n]*`")


def text_files(root: Path):
    """The scanned text files under ``root``, as paths."""
    for top in SCANNED:
        p = root / top
        if p.is_file():
            yield p
        elif p.is_dir():
            for f in sorted(p.rglob("*")):
                parts = set(f.relative_to(root).parts)
                if (f.is_file() and f.suffix in TEXT_SUFFIXES and not parts & SKIPPED_DIRS
                        and not any(x.endswith(".egg-info") for x in parts)):
                    yield f


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: markup dropped, lower case, punctuation removed, spaces to '-'."""
    text = re.sub(r"[`*_]", "", heading)
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)  # a link in a heading keeps its text
    text = re.sub(r"[^\w\- ]", "", text.lower())
    return text.replace(" ", "-")


def anchors(md: Path) -> set[str]:
    """Every heading anchor of a Markdown file (repeated headings get -1, -2, ... as on GitHub)."""
    seen: dict[str, int] = {}
    out = set()
    for line in FENCE.sub("", md.read_text(encoding="utf-8")).splitlines():
        m = HEADING.match(line)
        if m:
            s = slug(m.group(2))
            n = seen.get(s, 0)
            seen[s] = n + 1
            out.add(s if n == 0 else f"{s}-{n}")
    return out


def model_sections(model: Path) -> set[str]:
    """Section numbers of docs/model.md's numbered headings: '2', '2.6', '2.1.1', ..."""
    out = set()
    for line in model.read_text(encoding="utf-8").splitlines():
        m = re.match(r"^#{2,6}\s+(\d+(?:\.\d+)*)\.?\s", line)
        if m:
            out.add(m.group(1))
    return out


def _line(text: str, pos: int) -> int:
    return text.count("\n", 0, pos) + 1


def reference_problems(root: Path, skip=()) -> list[str]:
    """One line per broken or outside reference under ``root`` (files in ``skip`` left out)."""
    problems = []
    model = root / "docs" / "model.md"
    sections = model_sections(model) if model.is_file() else set()
    anchor_cache: dict[Path, set[str]] = {}
    for f in text_files(root):
        if f.resolve() in skip:
            continue
        rel = f.relative_to(root).as_posix()
        try:
            text = f.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        for pattern, what in OUTSIDE:
            for m in pattern.finditer(text):
                problems.append(f"{rel}:{_line(text, m.start())}: {m.group(0)!r} {what}")
        for m in MD_NAME.finditer(text):
            name = m.group(1)
            candidates = (f.parent / name, root / name, root / "docs" / name)
            if Path(name).name not in OUTPUTS and not any(c.is_file() for c in candidates):
                problems.append(f"{rel}:{_line(text, m.start())}: {name} is not a file of the repository")
        for m in MODEL_CITATION.finditer(text):
            if m.group(1) not in sections:
                problems.append(f"{rel}:{_line(text, m.start())}: docs/model.md has no section §{m.group(1)}")
        if f.suffix != ".md":
            continue
        prose = INLINE_CODE.sub("", FENCE.sub(lambda b: "\n" * b.group(0).count("\n"), text))
        for m in LINK.finditer(prose):
            target = m.group(1)
            if re.match(r"^[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
                continue
            path, _, frag = target.partition("#")
            dest = (f.parent / path).resolve() if path else f
            where = f"{rel}:{_line(prose, m.start())}"
            if not dest.exists():
                problems.append(f"{where}: link to {target}: no such file")
            elif frag and dest.suffix == ".md":
                if dest not in anchor_cache:
                    anchor_cache[dest] = anchors(dest)
                if frag not in anchor_cache[dest]:
                    problems.append(f"{where}: link to {target}: no such heading")
    return problems


def test_the_repository_refers_only_to_documents_it_has():
    problems = reference_problems(ROOT, skip={Path(__file__).resolve()})
    assert problems == [], "\n".join(problems)


def test_the_check_scans_what_the_repository_has():
    # The real tree: the model reference exists, is cited, and has the sections 1-5.
    files = [f.relative_to(ROOT).as_posix() for f in text_files(ROOT)]
    assert "README.md" in files and "docs/model.md" in files and "src/swarmpath/cost.py" in files
    assert {"1", "2", "2.6", "3", "3.7", "4", "4.4", "5"} <= model_sections(ROOT / "docs" / "model.md")
    cited = {m.group(1) for f in text_files(ROOT) for m in MODEL_CITATION.finditer(f.read_text(encoding="utf-8"))}
    assert {"2.6", "3", "4"} <= cited


def test_slug_matches_github_anchors():
    assert slug("2.6 Total cost and infeasibility") == "26-total-cost-and-infeasibility"
    assert slug("4. Dynamic environment: DWA and IDWA") == "4-dynamic-environment-dwa-and-idwa"
    assert slug("A named reading: `--decision-frame centred`") == "a-named-reading---decision-frame-centred"
    assert slug("PSO: `pso`") == "pso-pso"


def test_the_check_finds_each_kind_of_broken_reference(tmp_path):
    (tmp_path / "docs" / "img").mkdir(parents=True)
    (tmp_path / "src").mkdir()
    (tmp_path / "docs" / "img" / "ok.png").write_bytes(b"")
    (tmp_path / "docs" / "model.md").write_text(
        "# Model\n\n## 1. Scenario\n\n### 1.2 Built-in scenarios\n\n## 2. Cost\n\n### 2.6 Total\n", encoding="utf-8")
    (tmp_path / "docs" / "guide.md").write_text(
        "See [the model](model.md#26-total), [§1.2](model.md#12-built-in-scenarios) and ![ok](img/ok.png).\n"
        "Broken: [gone](missing.md), ![no](img/none.png), [bad anchor](model.md#27-nothing).\n"
        "`[in code](img/not-checked.png)` is code; so is\n```\n[fenced](also-not-checked.png)\n```\n"
        "A summary.md of a campaign is an output, not a document.\n",
        encoding="utf-8")
    (tmp_path / "README.md").write_text(
        "Formulas: `docs/model.md` §2.6 and docs/model.md §9.1; also docs/absent.md.\n"
        "Old: SPEC 2.6, SPEC.md and ../shared/x.\n",
        encoding="utf-8")
    (tmp_path / "src" / "code.py").write_text(
        '"""The cost of docs/model.md §2, see docs/model.md §2.6 (SPEC section 2)."""\n', encoding="utf-8")

    found = reference_problems(tmp_path)
    text = "\n".join(found)
    assert "docs/guide.md:2: link to missing.md: no such file" in found
    assert "docs/guide.md:2: link to img/none.png: no such file" in found
    assert "docs/guide.md:2: link to model.md#27-nothing: no such heading" in found
    assert "docs/guide.md:2: missing.md is not a file of the repository" in found
    assert "README.md:1: docs/model.md has no section §9.1" in found
    assert "README.md:1: docs/absent.md is not a file of the repository" in found
    assert "README.md:2: '../shared' points outside the repository" in found
    assert "README.md:2: SPEC.md is not a file of the repository" in found
    assert sum(p.startswith("README.md:2:") and "design document" in p for p in found) == 2
    assert "src/code.py:1:" in text and sum("design document" in p for p in found) == 3
    assert "not-checked" not in text and "also-not-checked" not in text and "summary.md" not in text
    assert "guide.md:1" not in text  # good links and citations pass
    assert len(found) == 11, text
