"""The ``swarmpath`` command: thin over the library.

Each sub-command lives in ``swarmpath.commands.<name>`` with ``add_parser(subparsers)``
and ``run(args) -> int``; heavy imports happen inside ``run`` so ``--help`` stays fast.
"""

from __future__ import annotations

import argparse
import importlib
import sys

COMMANDS = ["plan", "scenarios", "fly", "bench", "report", "export", "check", "reroute"]


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) and exit status 2."""

    def error(self, message: str):  # noqa: D401 - argparse API
        self.exit(2, f"{self.prog}: error: {message}\n")


class _Version(argparse.Action):
    """``--version``, looking the version up only when asked (importlib.metadata is slow)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0,
                         help=help or "show program's version number and exit")

    def __call__(self, parser, namespace, values, option_string=None):
        from swarmpath import __version__

        print(f"swarmpath {__version__}")
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="swarmpath",
        description="Plan safe, short, smooth 3D drone paths with swarm-intelligence optimizers.",
    )
    parser.add_argument("--version", action=_Version)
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
    from swarmpath.errors import EXIT_BAD_INPUT, EXIT_INTERRUPTED, UserError

    _one_line_warnings(args.command)
    try:
        return int(args.run(args) or 0)
    except UserError as exc:
        print(f"swarmpath {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"swarmpath {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # the reader of stdout went away (`swarmpath ... | head`): stop without a traceback;
        # stdout goes to devnull so that Python's flush at exit does not fail again
        import os

        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1


def _one_line_warnings(command: str) -> None:
    """A scenario's warnings (``ScenarioWarning``: a source with nothing inside the bounds, an
    approximation an importer made) as one ``swarmpath CMD: warning: ...`` line each on stderr;
    other warnings as Python prints them."""
    import warnings

    default = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        if category.__name__ == "ScenarioWarning":  # by name: importing scenario here would slow --help
            print(f"swarmpath {command}: warning: {message}", file=sys.stderr)
        else:
            default(message, category, filename, lineno, file, line)

    warnings.showwarning = show


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
