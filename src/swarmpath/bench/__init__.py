"""Benchmark campaigns: many (scenario, algorithm, run) plans, stored in SQLite, summarised.

    >>> from swarmpath.bench.storage import read_runs, read_scenarios
    >>> rows = read_runs("results/")          # doctest: +SKIP
    >>> scenarios = read_scenarios("results/")  # doctest: +SKIP

``swarmpath.bench.campaign`` runs campaigns (``run_campaign``, executors, runners),
``swarmpath.bench.storage`` is the database, ``swarmpath.bench.stats`` the statistics and
``swarmpath.bench.report`` the tables; figures are in ``swarmpath.viz.bench``.
"""
