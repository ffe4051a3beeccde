"""Fuzz: built-in scenario TOMLs with numbers replaced by extreme finite values or keys dropped.

Every mutated file either stops ``swarmpath plan`` with one line naming the file (exit 2,
nothing written) or gives a plan whose JSON is strict (no NaN, no Infinity) and finite.
The examples are derandomized, so the suite sees the same ones on every run;
``SWARMPATH_FUZZ_EXAMPLES=1000`` runs a longer search.
"""

from __future__ import annotations

import json
import math
import os
import re

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from swarmpath.cli import main
from swarmpath.scenario import builtin_names, builtin_text

NUMBER = re.compile(r"(?<![\w.])[-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?(?![\w.])")

HUGE = [1e15, 1e100, 1e300, 1e308, 1.7976931348623157e308]  # absurd but finite: what overflowed (issue 12)
EXTREMES = [0, -1, 1e-300, 5e-324, -1e-300, -1e15, -1e100, -1e308, 9007199254740993, 0.5, 2.5]


def _lines(name: str) -> list[str]:
    """The built-in's lines without comments."""
    return [line.split("#", 1)[0].rstrip() for line in builtin_text(name).splitlines()]


def _number_slots(lines: list[str]) -> list[tuple[int, int, int]]:
    """(line, start, end) of every number in a value (names and descriptions skipped)."""
    slots = []
    for i, line in enumerate(lines):
        if "=" not in line or line.lstrip().startswith(("name", "description")):
            continue
        offset = line.index("=") + 1
        slots += [(i, offset + m.start(), offset + m.end()) for m in NUMBER.finditer(line[offset:])]
    return slots


def _key_lines(lines: list[str]) -> list[int]:
    return [i for i, line in enumerate(lines) if "=" in line and not line.lstrip().startswith(("name", "["))]


def _literal(value) -> str:
    return repr(value) if isinstance(value, int) else repr(float(value))


@st.composite
def mutated_scenarios(draw):
    name = draw(st.sampled_from(builtin_names()))
    lines = _lines(name)
    slots = _number_slots(lines)
    value = st.one_of(st.sampled_from(HUGE), st.sampled_from(EXTREMES), st.floats(allow_nan=False, allow_infinity=False))
    edits = draw(st.lists(st.tuples(st.sampled_from(["number"] * 4 + ["drop"]), st.integers(0, 10**6), value),
                          min_size=1, max_size=2))
    replace = {}
    drop = set()
    keys = _key_lines(lines)
    for kind, index, value in edits:
        if kind == "drop":
            drop.add(keys[index % len(keys)])
        else:
            replace[slots[index % len(slots)]] = value
    for (i, a, b), value in sorted(replace.items(), key=lambda kv: (kv[0][0], -kv[0][1])):
        lines[i] = lines[i][:a] + _literal(value) + lines[i][b:]
    text = "\n".join(line for i, line in enumerate(lines) if i not in drop) + "\n"
    return name, text


def _strict_constant(token):
    raise ValueError(f"non-standard JSON constant {token}")


def _finite_float(token: str) -> float:
    value = float(token)
    if not math.isfinite(value):
        raise ValueError(f"number {token} overflows a double")
    return value


@settings(max_examples=int(os.environ.get("SWARMPATH_FUZZ_EXAMPLES", "200")), deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(case=mutated_scenarios())
def test_mutated_builtin_scenario_is_refused_in_one_line_or_planned_finite(case, tmp_path_factory, capsys):
    name, text = case
    folder = tmp_path_factory.mktemp("fuzz")
    toml = folder / f"{name}.toml"
    toml.write_text(text)
    out = folder / "out"
    code = main(["plan", str(toml), "-a", "pso", "-N", "4", "-T", "2", "-n", "2", "--no-figure", "--out", str(out)])
    captured = capsys.readouterr()
    if code == 2:
        lines = captured.err.strip().splitlines()
        assert len(lines) == 1 and str(toml) in lines[0], captured.err
        assert not out.exists()
        return
    assert code in (0, 3), captured.err
    data = json.loads((out / "plan.json").read_text(), parse_constant=_strict_constant, parse_float=_finite_float)
    assert data["feasible"] == (code == 0)
    assert all(math.isfinite(v) for v in data["cost"].values())


def test_mutations_change_the_text():
    # The mutator finds the numbers of every built-in and writes literals TOML reads back.
    import tomllib

    for name in builtin_names():
        lines = _lines(name)
        slots = _number_slots(lines)
        assert len(slots) > 10
        i, a, b = slots[0]
        # bounds.x[0] (SPSO's map starts at x = 1), or the origin's latitude
        assert lines[i][a:b] in ("0", "1", "47.397742", "-10.479652", "60.171634")
        for value in HUGE + EXTREMES:
            assert tomllib.loads(f"v = {_literal(value)}")["v"] == value


def test_the_issue_finding_is_a_one_line_error_before_planning(tmp_path, capsys):
    # safety_distance = 1e308 used to load and give "total": Infinity in plan.json.
    text = builtin_text("static-3").replace("safety_distance = 10.0", "safety_distance = 1e308", 1)
    assert "1e308" in text
    toml = tmp_path / "s.toml"
    toml.write_text(text)
    assert main(["plan", str(toml), "-a", "pso", "-N", "4", "-T", "2", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err == (f"swarmpath plan: error: {toml}: drone.safety_distance: must be at most the map's diagonal "
                   f"(1428.29 m), got 1e+308\n")
    assert not (tmp_path / "o").exists()
