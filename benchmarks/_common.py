"""Shared helpers of the benchmark scripts: the machine line, timing, Markdown tables."""

from __future__ import annotations

import os
import platform
import statistics
import time


def machine() -> str:
    """CPU model (from /proc/cpuinfo where there is one), cores, Python and numpy versions."""
    import numpy as np

    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return (
        f"{model}, {os.cpu_count()} cores, Python {platform.python_version()}, numpy {np.__version__}"
    )


def optional(module: str):
    """The imported module, or None when it is not installed (peers are optional)."""
    import importlib

    try:
        return importlib.import_module(module)
    except Exception:  # noqa: BLE001 - a broken peer install is reported as missing
        return None


def timed(fn, *args, **kwargs):
    t0 = time.perf_counter()
    out = fn(*args, **kwargs)
    return time.perf_counter() - t0, out


def stats_ms(ts: list[float]) -> tuple[float, float, float]:
    return 1e3 * statistics.median(ts), 1e3 * min(ts), 1e3 * max(ts)


def table(header: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)
