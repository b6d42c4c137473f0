"""``mmdyn mpc``: :func:`~.mpc.run_mpc` (the cases' runs, figures, report) and :mod:`.cli` (the subcommand)."""
