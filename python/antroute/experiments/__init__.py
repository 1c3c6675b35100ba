"""Experiments over many runs: comparing planners (:mod:`~antroute.experiments.compare`),
parameter sweeps (:mod:`~antroute.experiments.sweep`, summarised by
:mod:`~antroute.experiments.sweep_summary`, run on :mod:`~antroute.experiments.pools`), their
statistics (:mod:`~antroute.experiments.stats`) and tables (:mod:`~antroute.experiments.tables`),
the benchmark (:mod:`~antroute.experiments.bench`) and the paper's reproduction
(:mod:`~antroute.experiments.reproduce` and its sections)."""
