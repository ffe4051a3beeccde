"""Atomic writes: complete file or none, ordinary permissions, no temporary left behind."""

import math
import os

import pytest

from swarmpath.errors import UserError
from swarmpath.io import (
    NonFiniteError, atomic_path, check_distinct, check_output_file, check_output_folder, finite_or_none, outputs,
    pending, write_json, write_text,
)


def test_write_text_replaces_whole_file_with_ordinary_mode(tmp_path):
    target = tmp_path / "a" / "plan.json"
    write_text(target, "old")
    write_json(target, {"x": 1})
    assert target.read_text() == '{\n  "x": 1\n}\n'
    mask = os.umask(0)
    os.umask(mask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~mask
    assert [p.name for p in target.parent.iterdir()] == ["plan.json"]


def test_failure_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "plan.json"
    target.write_text("complete")
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("crash half-way")
    assert target.read_text() == "complete"
    assert [p.name for p in tmp_path.iterdir()] == ["plan.json"]


# --------------------------------------------------------------------------- files written together


def test_outputs_appear_together_at_the_end_of_the_block(tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "new" / "deeper" / "b.txt"
    with outputs() as written:
        write_json(a, {"x": 1})
        write_text(b, "two")
        assert not a.exists() and not b.exists()  # staged, not yet in place
        assert pending(b).read_text() == "two" and pending(tmp_path / "c") == tmp_path / "c"
    assert written.written == [a, b]
    assert a.read_text() == '{\n  "x": 1\n}\n' and b.read_text() == "two"
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["a.json", "b.txt", "deeper", "new"]


def test_an_error_in_the_block_writes_nothing_and_removes_made_folders(tmp_path):
    old = tmp_path / "plan.json"
    old.write_text("complete")
    with pytest.raises(RuntimeError):
        with outputs():
            write_text(old, "new")
            write_text(tmp_path / "made" / "sub" / "plan.png", "png")
            raise RuntimeError("the figure failed")
    assert old.read_text() == "complete"
    assert [p.name for p in tmp_path.iterdir()] == ["plan.json"]  # no temporaries, no made folders


def test_a_file_written_twice_in_a_block_keeps_the_last_version(tmp_path):
    with outputs() as written:
        write_text(tmp_path / "f", "first")
        write_text(tmp_path / "./f", "second")
    assert written.written == [tmp_path / "./f"] and (tmp_path / "f").read_text() == "second"
    assert [p.name for p in tmp_path.iterdir()] == ["f"]


def test_a_failed_write_outside_a_block_removes_the_folders_it_made(tmp_path):
    with pytest.raises(RuntimeError):
        with atomic_path(tmp_path / "a" / "b" / "f.txt") as tmp:
            tmp.write_text("half")
            raise RuntimeError
    assert list(tmp_path.iterdir()) == []


# --------------------------------------------------------------------------- output checks


def _unwritable_folder(tmp_path):
    if os.geteuid() == 0:
        pytest.skip("root writes in read-only folders")
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    return ro


def test_output_folder_checks(tmp_path):
    (tmp_path / "my.toml").write_text("x")
    with pytest.raises(UserError, match=r"^--out .*my\.toml/sub: .*my\.toml is not a folder$"):
        check_output_folder(tmp_path / "my.toml" / "sub", "--out")
    with pytest.raises(UserError, match=r"^--out .*my\.toml: exists and is not a folder$"):
        check_output_folder(tmp_path / "my.toml", "--out")
    # A folder that does not exist yet is fine and is not created by the check.
    assert check_output_folder(tmp_path / "new" / "deeper", "--out") == tmp_path / "new" / "deeper"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["my.toml"]  # the probe file is gone too


def test_output_folder_that_cannot_be_written(tmp_path):
    ro = _unwritable_folder(tmp_path)
    with pytest.raises(UserError, match=r"^-d .*ro/x: cannot write in .*ro \(Permission denied\)$"):
        check_output_folder(ro / "x", "-d")


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs Linux /proc")
def test_output_under_proc_is_refused():
    with pytest.raises(UserError, match=r"^--out /proc/forbidden: cannot write in /proc "):
        check_output_folder("/proc/forbidden", "--out")
    with pytest.raises(UserError, match=r"^--output /proc/x\.plan: cannot write in /proc "):
        check_output_file("/proc/x.plan", "--output")


def test_output_file_checks(tmp_path):
    with pytest.raises(UserError, match="is a folder; give the file to write"):
        check_output_file(tmp_path, "--html")
    with pytest.raises(UserError, match="is a folder; give the file to write"):
        check_output_file(f"{tmp_path}/not-yet/", "--html")
    (tmp_path / "f").write_text("x")
    with pytest.raises(UserError, match=r"f/page\.html: .*f is not a folder"):
        check_output_file(tmp_path / "f" / "page.html", "--html")
    assert check_output_file(tmp_path / "a" / "page.html", "--html") == tmp_path / "a" / "page.html"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f"]
    with pytest.raises(UserError, match=r"^--html .*out/plan\.json: is also the plan JSON; give another file$"):
        check_distinct({"the plan JSON": tmp_path / "out" / "plan.json", "--html": f"{tmp_path}/out/../out/plan.json"})


# --------------------------------------------------------------------------- strict JSON


def test_write_json_refuses_non_finite_numbers_and_names_the_field(tmp_path):
    target = tmp_path / "plan.json"
    target.write_text("complete")
    with pytest.raises(NonFiniteError, match=r"plan\.json: cost\.curve\[2\] = inf is not a finite number"):
        write_json(target, {"cost": {"total": 1.0, "curve": [3.0, 2.0, math.inf]}})
    with pytest.raises(NonFiniteError, match=r"= nan is not"):
        write_json(target, [math.nan])
    assert target.read_text() == "complete" and [p.name for p in tmp_path.iterdir()] == ["plan.json"]
    assert finite_or_none(math.inf) is None and finite_or_none(-2.5) == -2.5
