"""Undamped constrained linearisation of an assembled Exudyn system at its current static state.

For constraints Phi(q) = 0 with multipliers lambda from the static solution, the equations of
motion linearised about (q0, lambda) are

    M dq'' + (K_f + K_g) dq = Phi_q^T dlambda,      Phi_q dq = 0,

with K_f = -d(forces)/dq (Exudyn's ODE2 Jacobian) and K_g the geometric stiffness of the loaded
joints, K_g = -d(Phi_q^T lambda)/dq at fixed lambda (Exudyn's reaction on the ODE2 equations is
-Phi_q^T lambda). With N a basis of the null space of Phi_q (rows), the modes solve the symmetric
problem (N K N^T) y = w^2 (N M N^T) y, dq = N^T y.

``mbs.ComputeODE2Eigenvalues`` does the same projection without K_g; with preloaded joints
(springs, tyres, weight) that leaves a stiffness out. K_g is formed here by central differences
of Exudyn's own constraint Jacobian.
"""
from __future__ import annotations

import numpy as np

import exudyn as exu


def system_matrices(mbs, settings, q=None):
    """(M, K_f, Phi_q^T) of the assembled system at the initial configuration (or at q)."""
    sd = mbs.systemData
    cfg = exu.ConfigurationType.Initial
    if q is not None:
        sd.SetODE2Coordinates(list(q), cfg)
    solver = exu.MainSolverStatic()
    solver.InitializeSolver(mbs, settings)
    n = solver.GetODE2size()
    solver.ComputeMassMatrix(mbs)
    mass = np.array(solver.GetSystemMassMatrix())
    solver.ComputeJacobianODE2RHS(mbs, scalarFactor_ODE2=-1, scalarFactor_ODE2_t=0,
                                  scalarFactor_ODE1=0)
    solver.ComputeJacobianAE(mbs, scalarFactor_ODE2=1.0, scalarFactor_ODE2_t=0.0,
                             scalarFactor_ODE1=0.0, velocityLevel=False)
    jac = np.array(solver.GetSystemJacobian())
    solver.FinalizeSolver(mbs, settings)
    return mass, jac[:n, :n], jac[:n, n:]


def constrained_modes(mbs, settings, dq: float = 1e-7, rank_tol: float = 1e-12):
    """(w^2 ascending, mode shapes as columns in ODE2 coordinates, M, K) at the initial state.

    The initial state must be a static equilibrium with its multipliers (``SolveStatic`` with
    ``updateInitialValues=True``)."""
    from scipy.linalg import eigh, svd

    sd = mbs.systemData
    cfg = exu.ConfigurationType.Initial
    q0 = np.array(sd.GetODE2Coordinates(cfg))
    lam = np.array(sd.GetAECoordinates(cfg))
    try:
        mass, k_f, ct = system_matrices(mbs, settings)
        n = q0.size
        k_g = np.zeros((n, n))
        for i in range(n):
            e = np.zeros(n)
            e[i] = dq
            plus = system_matrices(mbs, settings, q0 + e)[2] @ lam
            minus = system_matrices(mbs, settings, q0 - e)[2] @ lam
            k_g[:, i] = (plus - minus) / (2 * dq)
    finally:
        sd.SetODE2Coordinates(list(q0), cfg)
    k = k_f - k_g
    k = 0.5 * (k + k.T)
    u, s, _ = svd(ct)
    null = u[:, int((np.abs(s) > rank_tol).sum()):].T
    w2, y = eigh(null @ k @ null.T, null @ mass @ null.T)
    return w2, null.T @ y, mass, k
