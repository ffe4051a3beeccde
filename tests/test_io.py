"""Atomic writes: complete file or none, ordinary permissions, no temporary left behind."""

import os

import pytest

from swarmpath.io import atomic_path, write_json, write_text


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
