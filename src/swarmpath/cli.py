"""The ``swarmpath`` command: thin over the library.

Each sub-command lives in ``swarmpath.commands.<name>`` with ``add_parser(subparsers)``
and ``run(args) -> int``; heavy imports happen inside ``run`` so ``--help`` stays fast.
"""

from __future__ import annotations

import argparse
import importlib
import sys

COMMANDS = ["plan", "scenarios", "fly", "bench", "report", "export"]


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) and exit status 2."""

    def error(self, message: str):  # noqa: D401 - argparse API
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    from swarmpath import __version__

    parser = _Parser(
        prog="swarmpath",
        description="Plan safe, short, smooth 3D drone paths with swarm-intelligence optimizers.",
    )
    parser.add_argument("--version", action="version", version=f"swarmpath {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        importlib.import_module(f"swarmpath.commands.{name}").add_parser(sub)
    return parser


def main(argv: "list[str] | None" = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help()
        return 2
    from swarmpath.errors import UserError

    try:
        return int(args.run(args) or 0)
    except UserError as exc:
        print(f"swarmpath {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"swarmpath {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
