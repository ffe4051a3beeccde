"""Argument helpers shared by sub-commands."""

from __future__ import annotations

import argparse

from swarmpath.errors import UserError


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {value}")
    return value


def non_negative_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def make_optimizer(name: str, population: int, iterations: int, **params):
    """An optimizer from the registry, with construction errors turned into one-line user errors."""
    from swarmpath.optimizers import get_optimizer

    try:
        return get_optimizer(name, population=population, iterations=iterations, **params)
    except (ValueError, TypeError) as exc:
        raise UserError(str(exc)) from None


def add_optimizer_arguments(p: argparse.ArgumentParser, default_algorithm: str = "ipsoboa") -> None:
    p.add_argument("--algorithm", "-a", default=default_algorithm,
                   help="pso, boa, iboa, hpsoboa, hpsba or ipsoboa (default: %(default)s)")
    p.add_argument("--population", "-N", type=int, default=30, help="population size (default: %(default)s)")
    p.add_argument("--iterations", "-T", type=int, default=200, help="iterations (default: %(default)s)")
    p.add_argument("--waypoints", "-n", type=int, default=10, help="free waypoints (default: %(default)s)")
    p.add_argument("--seed", type=non_negative_int, default=0, help="random seed (default: %(default)s)")


class _FolderNotFile(argparse.Action):
    """``-o``/``--output`` on a command that writes into a folder: say which option to use."""

    def __call__(self, parser, namespace, values, option_string=None):
        parser.error(f"{option_string}: {parser.prog} writes into a folder: give it with --out DIR (-d); "
                     "-o/--output FILE names an output file (export, report)")


def add_output_folder(p: argparse.ArgumentParser, default: str, what: str = "output folder") -> None:
    """``--out DIR`` (``-d``): where a command writes its files (docs/cli.md)."""
    p.add_argument("--out", "-d", metavar="DIR", default=default, help=f"{what} (default: %(default)s)")
    p.add_argument("-o", "--output", nargs="?", action=_FolderNotFile, help=argparse.SUPPRESS)


def add_output_file(p: argparse.ArgumentParser, help: str) -> None:
    """``--output FILE`` (``-o``): the one file a command writes (docs/cli.md)."""
    p.add_argument("--output", "-o", metavar="FILE", help=help)


def wrote(paths, stream=None) -> None:
    """One ``wrote PATH`` line per file, on stdout."""
    for p in paths:
        print(f"wrote {p}", file=stream)
