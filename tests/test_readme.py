"""The README's commands write only under out/ or results/, which git ignores.

Every shell line of the README that runs ``swarmpath`` is parsed: the paths given to an
output option (``--out``/``-d``, ``--output``/``-o``, ``--html``, ``--animate``), a shell
redirection, and the defaults a command falls back to without them; ``result.save(...)``
in the Python blocks likewise. Following the README on a fresh clone then leaves
``git status`` clean.
"""

from __future__ import annotations

import re
import shlex
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
ALLOWED = ("out/", "results/")
OUTPUT_OPTIONS = {"--out", "-d", "--output", "-o", "--html", "--animate"}
DEFAULTS = {"plan": "out", "fly": "out", "bench": "results"}  # the default --out of folder commands


def code_blocks(text: str, language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", text, flags=re.S)


def swarmpath_commands(text: str) -> list[list[str]]:
    """The README's ``swarmpath`` command lines as argument lists (comments dropped)."""
    commands = []
    for block in code_blocks(text, "sh"):
        for line in block.splitlines():
            words = shlex.split(line, comments=True)
            if words and Path(words[0]).name == "swarmpath":
                commands.append(words[1:])
    return commands


def written_paths(args: list[str]) -> list[str]:
    """Where one command writes (its output options, a redirection, or its default place)."""
    paths, given = [], set()
    for i, word in enumerate(args):
        option, _, inline = word.partition("=")
        if option in OUTPUT_OPTIONS and word.startswith("-"):
            paths.append(inline or args[i + 1])
            given.add(option)
        elif word in (">", ">>") or word.startswith(">"):
            paths.append(word.lstrip(">") or args[i + 1])
    if not args or "--help" in args:
        return paths
    command = args[0]
    if command in DEFAULTS and not given & {"--out", "-d"}:
        paths.append(DEFAULTS[command] + "/")
    if command in ("export", "report") and not given & {"--output", "-o"}:
        paths.append(args[1])  # the output goes next to the input
    return paths


def outside(paths: list[str]) -> list[str]:
    return [p for p in paths if not (p.rstrip("/") + "/").startswith(ALLOWED)]


def test_every_readme_command_writes_under_out_or_results():
    text = README.read_text(encoding="utf-8")
    commands = swarmpath_commands(text)
    assert len(commands) >= 12  # the parser sees the README's commands
    assert ["plan", "static-3", "--html", "out/plan.html"] in commands
    offending = {" ".join(c): outside(written_paths(c)) for c in commands if outside(written_paths(c))}
    assert offending == {}
    saved = re.findall(r"\.save\(\"([^\"]+)\"\)", "".join(code_blocks(text, "python")))
    assert saved and outside(saved) == []


def test_the_check_catches_what_the_old_readme_did():
    old = ("```sh\n.venv/bin/swarmpath report out/plan.json -o plan.html   # a plan\n"
           ".venv/bin/swarmpath scenarios show static-3 > my.toml\n"
           ".venv/bin/swarmpath plan my.toml --html=page.html\n"
           ".venv/bin/swarmpath fly dynamic-multi-target --out out/\n```\n")
    found = [outside(written_paths(c)) for c in swarmpath_commands(old)]
    assert found == [["plan.html"], ["my.toml"], ["page.html"], []]


@pytest.mark.skipif(shutil.which("git") is None or not (ROOT / ".git").exists(), reason="needs a git checkout")
def test_generated_files_are_ignored_by_git():
    paths = ["out/plan.json", "out/my.toml", "results/runs.sqlite", "results/dynamic/summary.md", "plan.html",
             "flight.gif", "my.toml"]
    r = subprocess.run(["git", "check-ignore", "--no-index", *paths], cwd=ROOT, capture_output=True, text=True)
    assert sorted(r.stdout.split()) == sorted(paths)
    r = subprocess.run(["git", "check-ignore", "--no-index", "README.md", "docs/img/demo-plan.png"], cwd=ROOT,
                       capture_output=True, text=True)
    assert r.stdout == ""
