"""Exact first-order-hold discretisation of eq. (14) in [1]_, batched.

This is the first-order-hold block of :func:`scipy.signal.cont2discrete` (``method='foh'``):
the same augmented matrix M = [[A dt, B dt, 0], [0, 0, 1], [0, 0, 0]] and the same three blocks
of expm(M). cont2discrete returns them recombined for a shifted state (``bd = G0 - G1 + Ad G1``);
the exact recurrence uses them as they come, x[k+1] = Ad x[k] + G0 z_r[k] + G1 (z_r[k+1] - z_r[k]).

What is written by hand is the matrix exponential of the whole stack, :func:`expm_taylor`,
in place of ``scipy.linalg.expm`` on an array of shape (n_runs, 6, 6): section 5 of
``benchmarks/bench_solver.py`` times both (about 5x faster on 2 cores: 21 ms against 111 ms
for 12,288 runs), and ``tests/test_solve.py`` checks it against scipy.linalg.expm.

References
----------
.. [1] Lajqi, S., Gugler, J., Lajqi, N., Shala, A., Likaj, R. (2012). Modeling, simulation and
   sensitive analyzing of the terrain vehicle suspension system.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from qvm.kernels.cache import kernel_jit
from qvm.vehicle.model import state_matrices
from qvm.vehicle.parameters import as_batch

__all__ = ["discretize", "discretize_matrices", "expm_taylor", "EXPM_THETA", "EXPM_DEGREE"]

# Taylor expm: the scaled matrix has 1-norm <= EXPM_THETA; 0.5^19 / 19! ~ 1e-23 remainder
EXPM_THETA = 0.5
EXPM_DEGREE = 18


def discretize(params, dt):
    """Exact first-order-hold discretisation of eq. (14).

    With M = [[A dt, B dt, 0], [0, 0, 1], [0, 0, 0]] (6x6), expm(M) holds Ad in its top-left
    block and G0, G1 in columns 4 and 5.

    Parameters
    ----------
    params : Vehicle or array_like, shape (n_runs, 5)
    dt : float
        Step. [s]

    Returns
    -------
    Ad : ndarray, shape (n_runs, 4, 4)
    G0 : ndarray, shape (n_runs, 4)
    G1 : ndarray, shape (n_runs, 4)

    Notes
    -----
    M is badly scaled (entries from dt to k_t dt / m_u), so it is first balanced by a diagonal
    similarity D^-1 M D that measures velocities in units of omega = sqrt((k_s + k_t)/m_u);
    its norm is then below 1 and a degree-18 Taylor polynomial with at most a squaring or two
    is exact to rounding (2e-16 relative against 40-digit mpmath, scipy.linalg.expm 5e-16).
    """
    p = as_batch(params)
    A, B = state_matrices(p)
    k_s, _, k_t, _, m_u = p.T
    return discretize_matrices(A, B, dt, np.sqrt((k_s + k_t) / m_u))


def discretize_matrices(A, B, dt, omega):
    """Ad, G0, G1 of x' = A x + B u with u linear over each step.

    Parameters
    ----------
    A : ndarray, shape (n_runs, 4, 4)
    B : ndarray, shape (n_runs, 4)
    dt : float
        [s]
    omega : ndarray, shape (n_runs,)
        Rate that balances velocities against displacements. [rad/s]

    Returns
    -------
    Ad : ndarray, shape (n_runs, 4, 4)
    G0, G1 : ndarray, shape (n_runs, 4)
    """
    n = A.shape[0]
    M = np.zeros((n, 6, 6))
    M[:, :4, :4] = A * dt
    M[:, :4, 4] = B * dt
    M[:, 4, 5] = 1.0
    d = np.ones((n, 6))
    d[:, 2:4] = omega[:, None]
    d[:, 5] = 0.25
    E = np.empty_like(M)
    expm_taylor(M * d[:, None, :] / d[:, :, None], E)
    E *= d[:, :, None] / d[:, None, :]
    return E[:, :4, :4], E[:, :4, 4], E[:, :4, 5]


@kernel_jit(inline="always")
def _matmul(a, b, out):
    n = a.shape[0]
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for k in range(n):
                acc += a[i, k] * b[k, j]
            out[i, j] = acc


@kernel_jit(parallel=True)
def expm_taylor(M, out):
    """expm of every matrix of a stack by scaling and squaring a Taylor polynomial.

    Replaces ``scipy.linalg.expm(M)`` for well-balanced matrices (see the module docstring for
    the measured gain). Scaling brings the 1-norm to at most EXPM_THETA, where the degree
    EXPM_DEGREE remainder is below 1e-25.

    M : (n, m, m); out : (n, m, m), written.
    """
    n = M.shape[1]
    for r in prange(M.shape[0]):
        X = M[r].copy()
        norm = 0.0
        for j in range(n):
            col = 0.0
            for i in range(n):
                col += abs(X[i, j])
            norm = max(norm, col)
        squarings = 0
        while norm > EXPM_THETA:
            norm *= 0.5
            squarings += 1
        X *= 0.5**squarings
        P = np.eye(n)
        T = np.empty((n, n))
        for k in range(EXPM_DEGREE, 0, -1):  # Horner: P = I + X P / k
            _matmul(X, P, T)
            for i in range(n):
                for j in range(n):
                    P[i, j] = T[i, j] / k + (1.0 if i == j else 0.0)
        for _ in range(squarings):
            _matmul(P, P, T)
            P[:, :] = T
        out[r] = P
