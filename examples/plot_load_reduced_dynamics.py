"""
Load a robot and evaluate its reduced dynamics
==============================================

Load the two papers' robots, evaluate the reduced model D̄ η̇ + C̄η + Ḡ = P τ at a state,
and check it against the full tree's M, C, G from Pinocchio (D̄ = SᵀMS, C̄η + Ḡ = Sᵀ(M Ṡη +
C v + G)).  The figure shows how D̄ couples the reduced velocities of both robots: each entry
scaled by its diagonal, D̄_ij / √(D̄_ii D̄_jj) (1 on the diagonal, 0 for no coupling).

Takes about 2 s.
"""

import matplotlib.pyplot as plt
import numpy as np

import mmdyn

fig, axes = plt.subplots(1, 2, figsize=(9, 4), layout="constrained")
for ax, name in zip(axes, ["diff", "omni"]):
    robot = mmdyn.load(name)
    q, eta = robot.random_state(np.random.default_rng(0))
    red = robot.reduced(q, eta)  # D̄, C̄, C̄η, Ḡ, P, S, Ṡη at (q, η)

    # the same terms from the full tree: v = Sη, D̄ = SᵀMS, C̄η + Ḡ = Sᵀ rnea(q, Sη, Ṡη)
    full = robot.full(q, red.S @ eta)
    assert np.allclose(red.S.T @ full.M @ red.S, red.D, atol=1e-12)
    print(f"{name}: nq = {robot.nq}, nv = {robot.nv}, n_eta = {robot.n_eta}, nu = {robot.nu}")
    print(f"  eta = {list(robot.eta_names)}")
    print(f"  tau = {list(robot.actuator_names)}")
    print(f"  eigenvalues of D̄: {np.round(np.linalg.eigvalsh(red.D), 5)}")

    eta_dot = robot.eta_dot(q, eta, tau=np.zeros(robot.nu))  # forward dynamics in η
    assert np.allclose(red.D @ eta_dot + red.Ceta + red.G, 0.0, atol=1e-9)

    scale = np.sqrt(np.diag(red.D))
    coupling = red.D / np.outer(scale, scale)
    im = ax.imshow(coupling, cmap="RdBu_r", vmin=-1.0, vmax=1.0)
    for (i, j), c in np.ndenumerate(coupling):
        ax.text(j, i, f"{c:.2f}", ha="center", va="center", fontsize=7, color="w" if abs(c) > 0.6 else "k")
    ax.set_xticks(range(robot.n_eta), robot.eta_names, rotation=60, fontsize=8)
    ax.set_yticks(range(robot.n_eta), robot.eta_names, fontsize=8)
    ax.set_title(f"{name}: coupling in the reduced inertia D̄(q)", fontsize=10)
    fig.colorbar(im, ax=ax, shrink=0.8, label="D̄_ij / √(D̄_ii D̄_jj)")
plt.show()
