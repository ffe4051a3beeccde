"""``swarmpath bench``: a benchmark campaign (scenarios x algorithms x runs), resumable."""

from __future__ import annotations

from swarmpath._defaults import ENCODINGS
from swarmpath.commands.common import add_output_folder, non_negative_int, positive_int
from swarmpath.words import noun


def add_parser(sub) -> None:
    p = sub.add_parser(
        "bench",
        help="run a benchmark campaign (every scenario x algorithm x run), resumable",
        description="Run every (scenario, algorithm, run) and store each finished run in DIR/runs.sqlite; "
        "then write DIR/summary.md, summary.csv, stats.md and figures. Re-running the same command "
        "resumes: stored runs are skipped. Exit status 0: the campaign is complete (failed runs are stored and "
        "counted); 130: interrupted; 2: bad input, nothing run (docs/cli.md).",
    )
    p.add_argument("--scenarios", default=None,
                   help="comma-separated built-in names or TOML files (default: static-1,static-2,static-3; "
                   "with --dynamic: dynamic-multi-target,dynamic-same-target)")
    p.add_argument("--algorithms", default="all",
                   help="comma-separated algorithm names (auto, pso, boa, iboa, hpsoboa, hpsba, ipsoboa), or "
                   "'all', the paper's six (default: %(default)s); with --dynamic, "
                   "combinations PLANNER-dwa, PLANNER-idwa or PLANNER-idwa-formula, 'all' being the paper's six "
                   "plus the ablations ipsoboa-dwa and ipsoboa-idwa-formula")
    p.add_argument("--dynamic", action="store_true",
                   help="the dynamic comparison (paper Table 4): global plans + DWA/IDWA flights of every drone; "
                   "rows in the table dynamic_runs, summary in DIR/dynamic_summary.md (docs/dynamic.md)")
    p.add_argument("--suite", choices=("metabox-uav", "metabox-uav-standard"), default=None,
                   help="MetaBox's UAV set at MetaBox's budget: every algorithm gets --evaluations (default 2,500) "
                   "on MetaBox's vector (--encoding spherical-metabox; auto: its waypoints); 'all' is the six, spso, "
                   "auto and MetaBox's metabox-de, metabox-pso, metabox-cmaes; metabox-uav-standard: the instances "
                   "of $SWARMPATH_METABOX_MODELS (docs/metabox.md)")
    p.add_argument("--runs", type=positive_int, default=10, help="runs per scenario and algorithm (default: %(default)s)")
    p.add_argument("--population", "-N", type=positive_int, default=30, help="population size (default: %(default)s)")
    p.add_argument("--iterations", "-T", type=positive_int, default=200, help="iterations (default: %(default)s)")
    p.add_argument("--waypoints", "-n", type=positive_int, default=10, help="free waypoints (default: %(default)s)")
    p.add_argument("--evaluations", "-E", type=positive_int, default=None,
                   help="cost evaluations of each auto run (default: auto's, 1000)")
    p.add_argument("--encoding", choices=ENCODINGS, default="cartesian",
                   help="the optimizers' decision vector (default: %(default)s; docs/model.md §2.1.2)")
    p.add_argument("--warm-start", action="store_true",
                   help="the six optimizers start from auto's route seeds (docs/model.md §8.3)")
    p.add_argument("--seed", type=non_negative_int, default=0, help="root seed of the campaign (default: %(default)s)")
    add_output_folder(p, "results", "results folder, resumed when it holds runs.sqlite")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", "-j", type=positive_int, default=None,
                       help="local worker processes (default: all cores; 1 runs in this process)")
    where.add_argument("--scheduler", metavar="tcp://HOST:PORT", default=None,
                       help="run on an existing Dask distributed scheduler (see docs/campaigns.md)")
    where.add_argument("--dask-local", type=positive_int, metavar="N", default=None,
                       help="start a Dask LocalCluster with N worker processes in this process")
    p.add_argument("--decision-frame", choices=["absolute", "centred"], default="absolute",
                   help="absolute: the optimizers see the scenario's coordinates (default); centred: a named "
                   "reading, coordinates measured from the centre of the search box (docs/model.md §2.1.1)")
    p.add_argument("--retry-failed", action="store_true", help="run again the runs stored as failed")
    p.add_argument("--no-figures", action="store_true", help="write the tables only")
    p.add_argument("--html", metavar="FILE", help="also write an interactive campaign page (see `swarmpath report`)")
    from swarmpath.commands.report import add_plotly_js_option

    add_plotly_js_option(p)
    p.set_defaults(run=run)


class _Progress:
    """runs done / total, elapsed, ETA on stderr (one updating line on a terminal)."""

    def __init__(self, stream, skipped: int, total: int) -> None:
        import time

        self.stream, self.skipped, self.total = stream, skipped, total
        self.start = time.monotonic()
        self.tty = stream.isatty()
        self.last_print = -1.0

    @staticmethod
    def _clock(s: float) -> str:
        s = int(round(s))
        return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}"

    def __call__(self, done: int, todo: int, failed: int) -> None:
        import time

        now = time.monotonic() - self.start
        if done and done < todo:
            eta = self._clock(now / done * (todo - done))
        else:
            eta = "-" if done < todo else "0:00:00"
        stored = self.skipped + done
        width = 30
        fill = int(width * stored / max(self.total, 1))
        bar = "#" * fill + "." * (width - fill)
        text = (f"[{bar}] {stored}/{self.total} {noun(self.total, 'run')}  elapsed {self._clock(now)}  ETA {eta}"
                + (f"  failed {failed}" if failed else ""))
        if self.tty:
            self.width = max(getattr(self, "width", 0), len(text))
            self.stream.write("\r" + text.ljust(self.width) + ("\n" if done == todo else ""))
            self.stream.flush()
        elif done == todo or done == 0 or now - self.last_print >= 5.0:
            self.stream.write(text + "\n")
            self.stream.flush()
            self.last_print = now


def _resume_command() -> str:
    import shlex
    import sys

    argv = sys.argv[1:]
    if "bench" in argv:
        argv = argv[argv.index("bench") + 1:]
    return "swarmpath bench " + shlex.join(argv)


def run(args) -> int:
    import argparse
    import signal
    import sys

    import swarmpath.bench.dynamic  # noqa: F401  (registers the dynamic runner)
    from swarmpath.bench.campaign import (
        RUNNERS, DaskExecutor, PoolExecutor, SerialExecutor, make_tasks, run_campaign, settings_hash,
    )
    from swarmpath.bench.storage import DB_NAME, CampaignDB, read_runs
    from swarmpath.commands.common import make_solver
    from swarmpath.errors import UserError
    from swarmpath.io import check_distinct, check_output_file, check_output_folder, outputs
    from swarmpath.optimizers import PAPER_ALGORITHMS, available
    from swarmpath.scenario import load_scenario
    from swarmpath.words import plural

    suite_algorithms = None
    if args.suite:  # MetaBox's UAV set (docs/metabox.md): its runner, instances, budget and vector
        from swarmpath.metabox.bench import configure_suite

        runner, default_scenarios, suite_algorithms = configure_suite(args)
    elif args.dynamic:
        from swarmpath.bench.dynamic import DEFAULT_SCENARIOS
        from swarmpath.dynamic.bench import DYNAMIC_COMBOS, parse_combo

        runner = RUNNERS["dynamic"]
        default_scenarios = ",".join(DEFAULT_SCENARIOS)
    else:
        runner = RUNNERS["static"]
        default_scenarios = "static-1,static-2,static-3"
    # Validate everything before any work or any write.
    scenarios: dict[str, str] = {}
    loaded = {}
    for spec in [s.strip() for s in (args.scenarios or default_scenarios).split(",") if s.strip()]:
        sc = load_scenario(spec)
        if sc.name in scenarios:
            raise UserError(f"--scenarios: two scenarios are named {sc.name!r}")
        scenarios[sc.name] = sc.to_toml()
        loaded[sc.name] = sc
    if not scenarios:
        raise UserError("--scenarios: give at least one scenario")
    if suite_algorithms is not None:
        algorithms = suite_algorithms  # validated by configure_suite
    elif args.algorithms.strip() == "all":
        algorithms = list(DYNAMIC_COMBOS) if args.dynamic else list(PAPER_ALGORITHMS)
    else:
        algorithms = list(dict.fromkeys(a.strip() for a in args.algorithms.split(",") if a.strip()))
        if not algorithms:
            raise UserError("--algorithms: give at least one algorithm, or 'all'")
    for a in [] if args.suite else algorithms:
        if args.dynamic:
            try:
                a = parse_combo(a)[0]
            except ValueError as exc:
                raise UserError(f"--algorithms: {exc}") from None
        if a == "auto":  # its budget is --evaluations; warm starts are for the six
            make_solver(argparse.Namespace(**{**vars(args), "warm_start": False}), a)
        else:
            make_solver(argparse.Namespace(**{**vars(args), "evaluations": None}), a)
    if not args.suite and args.evaluations is not None and "auto" not in [a.split("-")[0] for a in algorithms]:
        raise UserError("--evaluations is the budget of auto, which is not among --algorithms")
    if args.decision_frame != "absolute" and (args.encoding != "cartesian" or args.warm_start or "auto" in algorithms):
        raise UserError("--decision-frame centred is a reading of the six optimizers' Cartesian decision vector; "
                        "it does not combine with auto, --encoding or --warm-start")
    if args.dynamic:
        if args.decision_frame != "absolute":
            raise UserError("--decision-frame: only the static campaign has the centred reading")

    out = check_output_folder(args.out, "--out")
    if args.html:
        from swarmpath.commands.report import check_plotly_js

        check_output_file(args.html, "--html")
        js = check_plotly_js(args.html, args.plotly_js, "--html")
        check_distinct({"the database": out / DB_NAME, "--html": args.html, **({"plotly.js": js} if js else {})})

    settings = {"runner": runner.name, "population": args.population, "iterations": args.iterations,
                "waypoints": args.waypoints, "seed": args.seed}
    # optional settings only when they differ from the paper's protocol, so its hash stays as it was
    if args.decision_frame != "absolute":
        settings["frame"] = args.decision_frame
    if args.suite or any(a.split("-")[0] == "auto" for a in algorithms):
        from swarmpath._defaults import AUTO_EVALUATIONS

        settings["evaluations"] = args.evaluations or AUTO_EVALUATIONS
    if args.encoding != "cartesian":
        settings["encoding"] = args.encoding
    if args.warm_start:
        settings["warm_start"] = True
    tasks = make_tasks(scenarios, algorithms, args.runs)
    if args.scheduler:
        executor = DaskExecutor(address=args.scheduler)
    elif args.dask_local:
        executor = DaskExecutor(local_workers=args.dask_local)
    elif args.workers == 1:
        executor = SerialExecutor()
    else:
        executor = PoolExecutor(args.workers)
    if isinstance(executor, DaskExecutor):
        executor.start()
        if executor.dashboard_link:
            print(f"Dask dashboard: {executor.dashboard_link}", file=sys.stderr)

    db_file = out / DB_NAME

    def _terminate(signum, frame):  # SIGTERM stops like Ctrl-C
        raise KeyboardInterrupt

    old_term = signal.signal(signal.SIGTERM, _terminate)
    try:
        with CampaignDB(db_file, runner.table) as db:
            have = len({t.key for t in tasks} & db.finished(settings_hash(settings),
                                                            include_failed=not args.retry_failed))
            print(f"campaign: {plural(len(scenarios), 'scenario')} x {plural(len(algorithms), 'algorithm')} x "
                  f"{plural(args.runs, 'run')} = {plural(len(tasks), 'run')}, {have} already in {db_file}; "
                  f"{executor.description}", file=sys.stderr)
            progress = _Progress(sys.stderr, have, len(tasks))
            result = run_campaign(db, runner, tasks, settings, args.seed, executor=executor,
                                  retry_failed=args.retry_failed, progress=progress)
    finally:
        signal.signal(signal.SIGTERM, old_term)
        if isinstance(executor, DaskExecutor):
            executor.close()
    if result.interrupted:
        stored = result.skipped + result.done
        print(f"\nswarmpath bench: interrupted; {stored} of {plural(result.total, 'run')} "
              f"{'is' if stored == 1 else 'are'} stored in {db_file}. "
              f"Re-run the same command to resume (stored runs are skipped):\n  {_resume_command()}",
              file=sys.stderr)
        return 130

    wanted = {t.key for t in tasks}
    rows = [r for r in read_runs(db_file, runner.table, settings_hash=settings_hash(settings))
            if (r["scenario"], r["algorithm"], r["run"]) in wanted]
    failed = sum(r["status"] != "ok" for r in rows)
    print(f"campaign finished: {plural(result.done, 'run')} computed in {result.seconds:.1f} s, "
          f"{result.skipped} found in the database, {failed} failed", file=sys.stderr)
    with outputs() as written:  # the tables, figures and page together, or none of them
        if runner.report:
            runner.report(out, rows, loaded, settings, figures=not args.no_figures)
        if args.html:
            from swarmpath.report import write_report

            write_report("campaign", out, args.html, plotly_js=args.plotly_js)
    tables = [p for p in written.written if p.name == "summary.md"]
    if tables:
        print(tables[0].read_text(encoding="utf-8"))
    for p in written.written:
        print(f"wrote {p}", file=sys.stderr)
    return 0
