"""mmdyn's applications beside ``mmdyn reproduce``: each a command on the core's public API.

* :mod:`.track` — ``mmdyn track ROBOT``: the papers' laws (and the steered ones) on any robot
  of their base kind, a base path plus arm sinusoids; convergence, figures, replay, report;
* :mod:`.mpc` — ``mmdyn mpc [CASE…]``: receding-horizon MPC on the registry's MPC cases
  (:mod:`mmdyn.cases.mpc`) beside the controllers they are compared with.
"""
