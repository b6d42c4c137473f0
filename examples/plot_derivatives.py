"""
Analytic derivatives against finite differences
===============================================

``robot.eta_dot_derivatives`` gives η̇ = f(q, η, τ) and its analytic Jacobians ∂f/∂q (nv
columns: the tangent directions of Pinocchio's configuration manifold, the base's
body-frame twist first), ∂f/∂η and ∂f/∂τ.  Here they are compared with central finite
differences at a seeded random state of the omni robot — q perturbed with
``robot.integrate`` (``pinocchio.integrate``), never ``q + ε``.  The error (max-abs
difference / max(1, max-abs Jacobian)) of ∂f/∂q falls as ε² until rounding takes over near
ε ≈ 1e-5; f is linear in τ and quadratic in η, so their central differences are exact up to
rounding at every ε, and their error rises as ε shrinks.

Takes about 2 s.
"""

import matplotlib.pyplot as plt
import numpy as np

import mmdyn

robot = mmdyn.load("omni")
rng = np.random.default_rng(0)
q, eta = robot.random_state(rng)
tau = rng.uniform(-1.0, 1.0, robot.nu)
d = robot.eta_dot_derivatives(q, eta, tau)
print(f"dq {d.dq.shape}, deta {d.deta.shape}, dtau {d.dtau.shape}")


def central(f, n, eps):
    """Central differences of f along the n unit directions."""
    cols = []
    for j in range(n):
        e = np.zeros(n)
        e[j] = eps
        cols.append((f(e) - f(-e)) / (2 * eps))
    return np.array(cols).T


def error(analytic, fd):
    return np.abs(analytic - fd).max() / max(1.0, np.abs(analytic).max())


steps = np.logspace(-8, -1, 15)
errors = {"∂f/∂q": [], "∂f/∂η": [], "∂f/∂τ": []}
for eps in steps:
    errors["∂f/∂q"].append(
        error(d.dq, central(lambda dv: robot.eta_dot(robot.integrate(q, dv), eta, tau), robot.nv, eps))
    )
    errors["∂f/∂η"].append(error(d.deta, central(lambda de: robot.eta_dot(q, eta + de, tau), robot.n_eta, eps)))
    errors["∂f/∂τ"].append(error(d.dtau, central(lambda dt: robot.eta_dot(q, eta, tau + dt), robot.nu, eps)))
for name, errs in errors.items():
    print(f"{name}: smallest error {min(errs):.1e} at ε = {steps[int(np.argmin(errs))]:.0e}")

fig, ax = plt.subplots(figsize=(7, 4.2), layout="constrained")
for name, errs in errors.items():
    ax.loglog(steps, np.maximum(errs, 1e-16), "o-", label=name)
ax.loglog(steps, steps**2, "k:", label="ε² (the stencil's truncation)")
ax.set_xlabel("finite-difference step ε")
ax.set_ylabel("scaled max-abs error")
ax.set_title("omni: analytic Jacobians of η̇ vs central differences")
ax.legend(fontsize=8)
plt.show()
