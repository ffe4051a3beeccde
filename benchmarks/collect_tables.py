"""Concatenate summary.md and stats.md of campaign folders into one page (docs/reproduction-tables.md).

    python benchmarks/collect_tables.py results/ results/centred/ > docs/reproduction-tables.md

Each folder's headings are pushed down one level under a heading naming the folder.
"""

from __future__ import annotations

import sys
from pathlib import Path


def main() -> None:
    folders = [Path(a) for a in sys.argv[1:]] or [Path("results")]
    print("# Full tables of the reproduction campaigns\n")
    print("Written by `python benchmarks/collect_tables.py " + " ".join(sys.argv[1:]) + "` from the "
          "campaigns of `docs/reproduction.md`; each section is that folder's summary.md and stats.md.\n")
    for folder in folders:
        print(f"## `{folder.as_posix().rstrip('/')}/`\n")
        for name in ("summary.md", "stats.md"):
            for line in (folder / name).read_text(encoding="utf-8").splitlines():
                print("##" + line if line.startswith("#") else line)
            print()


if __name__ == "__main__":
    main()
