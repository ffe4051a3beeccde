"""Argument helpers shared by sub-commands."""

from __future__ import annotations

import argparse

from swarmpath._defaults import AUTO_EVALUATIONS as DEFAULT_EVALUATIONS
from swarmpath._defaults import ENCODINGS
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


def make_solver(args, algorithm: str):
    """The planner the options name (``auto`` or one of the six), validated; one-line errors."""
    from swarmpath.planner import make_solver as build

    evaluations = getattr(args, "evaluations", None)
    if algorithm == "auto" and getattr(args, "warm_start", False):
        raise UserError("--warm-start is for the six optimizers; auto always starts from the route seeds")
    if getattr(args, "encoding", None) not in (None, *ENCODINGS):
        raise UserError(f"--encoding: choose from {', '.join(ENCODINGS)}")
    try:
        return build(algorithm, args.population, args.iterations, evaluations)
    except (ValueError, TypeError) as exc:
        raise UserError(str(exc)) from None


ALGORITHM_HELP = ("auto (the recommended planner: route seeding + CMA-ES, --evaluations budget), one "
                  "of the paper's optimizers pso, boa, iboa, hpsoboa, hpsba, ipsoboa (--population x "
                  "--iterations, or an --evaluations budget), or spso (SPSO's own swarm, 500 x 200 on its "
                  "spherical encoding)")


def add_optimizer_arguments(p: argparse.ArgumentParser, default_algorithm: str = "auto",
                            flag: str = "--algorithm") -> None:
    p.add_argument(flag, "-a", default=default_algorithm, dest="algorithm",
                   help=f"{ALGORITHM_HELP} (default: %(default)s)")
    p.add_argument("--evaluations", "-E", type=positive_int, default=None,
                   help=f"the run's budget of cost evaluations, never exceeded: auto's (default: "
                   f"{DEFAULT_EVALUATIONS}); the six and spso stop when it is spent, and without --iterations run "
                   "as many iterations as it pays for (default for them: no budget, population x iterations)")
    p.add_argument("--population", "-N", type=int, default=None,
                   help="population size of the six and spso (default: 30; spso: 500)")
    p.add_argument("--iterations", "-T", type=int, default=None,
                   help="iterations of the six and spso (default: 200, or what --evaluations pays for)")
    p.add_argument("--encoding", default=None, choices=ENCODINGS,
                   help="what the optimizer's coordinates are: waypoints (cartesian, the default), steps "
                   "(r, elevation, azimuth) from the previous point (spherical), or SPSO's form of them "
                   "(spherical-spso, spso's default); docs/model.md 2.1.2")
    p.add_argument("--warm-start", action="store_true",
                   help="the six optimizers: put auto's route seeds into the initial population")
    p.add_argument("--waypoints", "-n", type=int, default=None,
                   help="free waypoints (default: 10; auto takes more when its shortest route turns more often)")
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
