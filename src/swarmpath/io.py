"""Writing outputs safely: atomic files, files written together, output checks, strict JSON.

* :func:`atomic_path` writes to a temporary file in the target folder, then renames it:
  a crash or an error half-way never leaves a half-written file, and an existing file is
  replaced only by a complete new one.
* :func:`outputs` makes every file written inside its block appear together or not at
  all: each :func:`atomic_path` (so :func:`write_text`, :func:`write_json`, the figure
  writers) stages its temporary file, and the renames happen only when the block ends
  without an error; otherwise the temporary files and any folder made for them go.
* :func:`check_output_folder` and :func:`check_output_file` check an output location
  before any work starts (it is, or can become, a folder one can write in).
* :func:`write_json` writes strict JSON: a NaN or an infinity is refused with the field
  that holds it (a browser's ``JSON.parse`` rejects ``Infinity``); writers turn values that
  are legitimately infinite into ``null`` first (see docs/plan-format.md).
"""

from __future__ import annotations

import contextlib
import contextvars
import json
import math
import os
import tempfile
from pathlib import Path
from typing import Iterator

from swarmpath.errors import UserError

__all__ = [
    "atomic_path", "outputs", "Outputs", "pending", "check_output_folder", "check_output_file", "check_distinct",
    "write_text", "write_json", "dumps_strict", "read_json", "NonFiniteError", "finite_or_none",
]


class Outputs:
    """The files staged inside one :func:`outputs` block (see there)."""

    def __init__(self) -> None:
        self._staged: dict[Path, tuple[Path, Path]] = {}  # absolute target -> (temporary file, target)
        self._made: list[Path] = []  # folders created for the staged files, outermost first
        self.written: list[Path] = []  # the targets as given, once committed

    def _stage(self, tmp: Path, target: Path) -> None:
        key = Path(os.path.abspath(target))
        old = self._staged.pop(key, None)
        if old is not None:  # written twice in one block: the last version wins
            old[0].unlink(missing_ok=True)
        self._staged[key] = (tmp, target)

    def _pending(self, target: Path) -> "Path | None":
        staged = self._staged.get(Path(os.path.abspath(target)))
        return staged[0] if staged else None

    def _commit(self) -> None:
        pending = list(self._staged.values())
        try:
            while pending:
                tmp, target = pending[0]
                os.replace(tmp, target)
                pending.pop(0)
                self.written.append(target)
        finally:
            for tmp, _ in pending:
                tmp.unlink(missing_ok=True)
            if pending:
                _remove_empty(self._made)

    def _rollback(self) -> None:
        for tmp, _ in self._staged.values():
            tmp.unlink(missing_ok=True)
        self._staged.clear()
        _remove_empty(self._made)


_ACTIVE: contextvars.ContextVar["Outputs | None"] = contextvars.ContextVar("swarmpath_outputs", default=None)


@contextlib.contextmanager
def outputs() -> Iterator[Outputs]:
    """Every file written through :func:`atomic_path` inside the block appears at its end, together.

    On an error (or Ctrl-C) inside the block, no target is touched: the temporary files are
    removed, and so are the folders made for them. ``Outputs.written`` lists the targets
    after the block. A block inside another block joins the outer one.
    """
    active = _ACTIVE.get()
    if active is not None:
        yield active
        return
    tx = Outputs()
    token = _ACTIVE.set(tx)
    try:
        yield tx
    except BaseException:
        _ACTIVE.reset(token)
        tx._rollback()
        raise
    _ACTIVE.reset(token)
    tx._commit()


def pending(target: "str | Path") -> Path:
    """Where the content of ``target`` is now: inside an :func:`outputs` block, the temporary
    file staged for it (when there is one), so a reader sees what the block has written."""
    target = Path(target)
    tx = _ACTIVE.get()
    staged = tx._pending(target) if tx is not None else None
    return staged or target


@contextlib.contextmanager
def atomic_path(target: "str | Path") -> Iterator[Path]:
    """Yield a temporary path next to ``target``; on success it is renamed onto ``target``.

    Missing parent folders are created (and removed again if the write fails). Inside an
    :func:`outputs` block the rename waits for the end of the block.
    """
    target = Path(target)
    made = _make_folders(target.parent)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=target.suffix or ".tmp", dir=target.parent)
    except BaseException:
        _remove_empty(made)
        raise
    os.close(fd)
    tmp_path = Path(tmp)
    # mkstemp creates the file 0600; give it the mode an ordinary open() would.
    os.chmod(tmp_path, 0o666 & ~_umask())
    tx = _ACTIVE.get()
    if tx is not None:
        tx._made.extend(made)
        try:
            yield tmp_path
        except BaseException:
            tmp_path.unlink(missing_ok=True)
            raise
        tx._stage(tmp_path, target)
        return
    done = False
    try:
        yield tmp_path
        os.replace(tmp_path, target)
        done = True
    finally:
        if tmp_path.exists():
            tmp_path.unlink()
        if not done:
            _remove_empty(made)


def _make_folders(folder: Path) -> list[Path]:
    """Create ``folder`` and missing parents; return the ones created, outermost first."""
    missing = []
    p = folder
    while not p.exists() and p != p.parent:
        missing.append(p)
        p = p.parent
    folder.mkdir(parents=True, exist_ok=True)
    return missing[::-1]


def _remove_empty(folders: list[Path]) -> None:
    """Remove the folders this module created, innermost first, where they are empty again."""
    for f in reversed(folders):
        try:
            f.rmdir()
        except OSError:
            pass


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


# --------------------------------------------------------------------------- output checks


def check_output_folder(path: "str | Path", option: str) -> Path:
    """Check that files can be written in folder ``path`` (existing, or created later).

    Raises :class:`UserError` ``"OPTION PATH: problem"`` when ``path`` (or one of its
    parents) is a file, or the nearest existing folder cannot be written in. Nothing is
    left behind: the probe file is removed and no folder is created.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise UserError(f"{option} {path}: exists and is not a folder")
    _check_writable(path, option, path)
    return path


def check_output_file(path: "str | Path", option: str) -> Path:
    """Check that file ``path`` can be written (its folder exists or can be made, is writable)."""
    text = os.fspath(path)
    path = Path(path)
    if path.is_dir() or text.endswith(os.sep) or (os.altsep and text.endswith(os.altsep)):
        raise UserError(f"{option} {text}: is a folder; give the file to write")
    _check_writable(path.parent, option, path)
    return path


def _check_writable(folder: Path, option: str, shown: Path) -> None:
    existing = folder
    while not os.path.lexists(existing) and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        what = "is not a folder" if existing.exists() else "is a broken link"
        raise UserError(f"{option} {shown}: {existing} {what}")
    try:
        fd, probe = tempfile.mkstemp(prefix=".swarmpath-check-", dir=existing)
    except OSError as exc:
        raise UserError(f"{option} {shown}: cannot write in {existing} ({exc.strerror or exc})") from None
    os.close(fd)
    os.unlink(probe)


def check_distinct(paths: "dict[str, str | Path]") -> None:
    """Two outputs of one command must not be one file: ``{what it is: path}``, the options last."""
    seen: dict[Path, str] = {}
    for what, p in paths.items():
        key = Path(os.path.realpath(p))
        if key in seen:
            raise UserError(f"{what} {p}: is also {seen[key]}; give another file")
        seen[key] = what


# --------------------------------------------------------------------------- writing and reading


def write_text(target: "str | Path", text: str) -> Path:
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(target)


class NonFiniteError(UserError, ValueError):
    """A NaN or infinity on its way into a JSON file (strict JSON has no such numbers)."""


def finite_or_none(value: float) -> "float | None":
    """``value``, or ``None`` (JSON ``null``) where it is infinite or NaN."""
    return value if math.isfinite(value) else None


def _find_non_finite(data, where: str = "") -> "str | None":
    if isinstance(data, float):
        return None if math.isfinite(data) else f"{where or '(top)'} = {data}"
    if isinstance(data, dict):
        items = ((f"{where}.{k}" if where else str(k), v) for k, v in data.items())
    elif isinstance(data, (list, tuple)):
        items = ((f"{where}[{i}]", v) for i, v in enumerate(data))
    else:
        return None
    for key, v in items:
        found = _find_non_finite(v, key)
        if found:
            return found
    return None


def dumps_strict(data, target: "str | Path" = "<json>", **kwargs) -> str:
    """``json.dumps`` that refuses NaN and infinities, naming the field (:class:`NonFiniteError`)."""
    try:
        return json.dumps(data, allow_nan=False, **kwargs)
    except ValueError as exc:
        found = _find_non_finite(data)
        if found is None:
            raise
        raise NonFiniteError(f"{target}: {found} is not a finite number; strict JSON cannot hold it") from None


def write_json(target: "str | Path", data) -> Path:
    """Write ``data`` as strict JSON (no NaN, no Infinity), atomically."""
    return write_text(target, dumps_strict(data, target, indent=2) + "\n")


def read_json(path: "str | Path", error=ValueError):
    """Decode a JSON file; a missing, unreadable or malformed file raises ``error("PATH: problem")``."""
    path = Path(path)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise error(f"{path}: no such file") from None
    except IsADirectoryError:
        raise error(f"{path}: is a folder, expected a JSON file") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise error(f"{path}: not valid JSON ({exc})") from None
