"""``mmdyn track``: :func:`~.track.track` (the run, figures, report) and :mod:`.cli` (the subcommand)."""
