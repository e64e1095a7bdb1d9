"""The linear 2-DOF quarter-vehicle model: state space, static loads, modes.

State vector ``x = (z_u, z_s, v_u, v_s)`` [m, m, m/s, m/s], measured from static
equilibrium, so gravity only enters the static tyre load. Input: road height ``z_r`` [m].

Notes
-----
Equations of motion, eq. (9) in [1]_::

    m_u z_u'' = k_t (z_r - z_u) - k_s (z_u - z_s) - c_d (z_u' - z_s')
    m_s z_s'' = k_s (z_u - z_s) + c_d (z_u' - z_s')

and the state-space form x' = A x + B z_r of eq. (14).

References
----------
.. [1] Lajqi, S. et al. (2012). Modeling, simulation and sensitive analyzing of the terrain
   vehicle suspension system.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from qvm.vehicle.parameters import PARAMETER_NAMES, as_batch

__all__ = [
    "GRAVITY",
    "N_STATES",
    "STATE_NAMES",
    "Modes",
    "state_matrices",
    "static_tire_load",
    "static_deflection",
    "modes",
    "RESPONSE_CHANNELS",
    "frequency_response",
    "ForceModel",
    "TIRE_MODELS",
    "force_model",
    "SAMPLES_PER_PERIOD",
    "check_time_step",
]

GRAVITY = 9.81  # standard gravity used by the paper, eq. (16) [m/s^2]
N_STATES = 4
STATE_NAMES = ("z_u", "z_s", "v_u", "v_s")


def state_matrices(params):
    """State matrix A and input vector B of eq. (14) in [1]_.

    Parameters
    ----------
    params : Vehicle or array_like, shape (n_runs, 5)

    Returns
    -------
    A : ndarray, shape (n_runs, 4, 4)
    B : ndarray, shape (n_runs, 4)
    """
    p = as_batch(params)
    k_s, c_d, k_t, m_s, m_u = p.T
    n = p.shape[0]
    A = np.zeros((n, 4, 4))
    A[:, 0, 2] = 1.0
    A[:, 1, 3] = 1.0
    A[:, 2, 0] = -(k_s + k_t) / m_u
    A[:, 2, 1] = k_s / m_u
    A[:, 2, 2] = -c_d / m_u
    A[:, 2, 3] = c_d / m_u
    A[:, 3, 0] = k_s / m_s
    A[:, 3, 1] = -k_s / m_s
    A[:, 3, 2] = c_d / m_s
    A[:, 3, 3] = -c_d / m_s
    B = np.zeros((n, 4))
    B[:, 2] = k_t / m_u
    return A, B


def static_tire_load(params):
    """Static vertical tyre load F_static = g (m_s + m_u), eq. (16) in [1]_. [N]

    Returns
    -------
    ndarray, shape (n_runs,)
    """
    p = as_batch(params)
    return GRAVITY * (p[:, 3] + p[:, 4])


def static_deflection(params):
    """Static compression of the suspension spring and of the tyre under gravity.

    Returns
    -------
    spring : ndarray, shape (n_runs,)
        m_s g / k_s. [m]
    tire : ndarray, shape (n_runs,)
        (m_s + m_u) g / k_t. [m]
    """
    p = as_batch(params)
    k_s, _, k_t, m_s, m_u = p.T
    return GRAVITY * m_s / k_s, GRAVITY * (m_s + m_u) / k_t


@dataclass(frozen=True)
class Modes:
    """Modal properties of each parameter set, body mode first.

    Attributes
    ----------
    eigenvalues : ndarray, shape (n_runs, 4), complex
        Eigenvalues of A, the body mode's pair first.
    natural_frequency_hz : ndarray, shape (n_runs, 2)
        Undamped natural frequency |lambda| / 2 pi of the body and wheel mode. [Hz]
    damping_ratio : ndarray, shape (n_runs, 2)
        -Re(lambda) / |lambda| of the body and wheel mode. [-]
    """

    eigenvalues: np.ndarray
    natural_frequency_hz: np.ndarray
    damping_ratio: np.ndarray


def modes(params) -> Modes:
    """Natural frequencies and damping ratios from the eigenvalues of A.

    The four eigenvalues form two modes: a complex conjugate pair is one underdamped mode; two
    real eigenvalues form one overdamped mode, whose natural frequency is the geometric mean
    of the pair and whose damping ratio is above one. Modes are ordered by natural frequency
    (body mode first).
    """
    A, _ = state_matrices(params)
    lam = np.linalg.eigvals(A)
    real = np.abs(lam.imag) <= 1e-12 * np.abs(lam)
    lam = np.where(real, lam.real + 0j, lam)
    # complex roots first, conjugates side by side (same |lambda|, then by imaginary part);
    # real roots last, by magnitude: pairs are then entries (0, 1) and (2, 3)
    order = np.lexsort((lam.imag, np.abs(lam), real), axis=1)
    lam = np.take_along_axis(lam, order, axis=1)
    pairs = lam.reshape(-1, 2, 2)
    omega_n = np.sqrt(np.abs(pairs[..., 0] * pairs[..., 1]))  # product of a pair = omega_n^2
    zeta = -(pairs[..., 0] + pairs[..., 1]).real / (2 * omega_n)  # sum = -2 zeta omega_n
    by_frequency = np.argsort(omega_n, axis=1)
    omega_n = np.take_along_axis(omega_n, by_frequency, axis=1)
    zeta = np.take_along_axis(zeta, by_frequency, axis=1)
    pairs = np.take_along_axis(pairs, by_frequency[..., None], axis=1)
    return Modes(
        eigenvalues=pairs.reshape(-1, 4), natural_frequency_hz=omega_n / (2 * np.pi), damping_ratio=zeta
    )


# channels of :func:`frequency_response`, each a gain per metre of road height
RESPONSE_CHANNELS = ("z_u", "z_s", "a_s", "f_tire", "travel")


def frequency_response(params, omega, channels=None):
    """Complex response of the model's channels to a road z_r = exp(i omega t).

    Parameters
    ----------
    params : Vehicle or array_like, shape (n_runs, 5)
    omega : array_like, shape (n_omega,)
        Angular frequency. [rad/s]
    channels : sequence of str, optional
        Names from RESPONSE_CHANNELS; default ("z_u", "z_s").

    Returns
    -------
    ndarray, shape (n_runs, n_omega, n_channels), complex
        Gains per metre of road: z_u / z_r, z_s / z_r and travel (z_s - z_u) / z_r [-],
        a_s / z_r = -omega^2 z_s / z_r [1/s^2], f_tire / z_r = k_t (1 - z_u / z_r) [N/m].

    Notes
    -----
    The 2x2 solve of eq. (10) in [1]_ in closed form, s = i omega::

        D(s) = (m_u s^2 + c_d s + k_s + k_t)(m_s s^2 + c_d s + k_s) - (c_d s + k_s)^2
        z_u / z_r = k_t (m_s s^2 + c_d s + k_s) / D(s),   z_s / z_r = k_t (c_d s + k_s) / D(s)
    """
    names = ("z_u", "z_s") if channels is None else tuple(channels)
    unknown = [name for name in names if name not in RESPONSE_CHANNELS]
    if unknown:
        raise ValueError(f"unknown response channels {unknown}; valid: {list(RESPONSE_CHANNELS)}")
    k_s, c_d, k_t, m_s, m_u = (column[:, None] for column in as_batch(params).T)
    s = 1j * np.atleast_1d(np.asarray(omega, dtype=float))[None, :]
    coupling = c_d * s + k_s
    body = m_s * s**2 + coupling
    determinant = (m_u * s**2 + coupling + k_t) * body - coupling**2
    z_u = k_t * body / determinant
    z_s = k_t * coupling / determinant
    gains = {
        "z_u": lambda: z_u,
        "z_s": lambda: z_s,
        "a_s": lambda: s**2 * z_s,
        "f_tire": lambda: k_t * (1 - z_u),
        "travel": lambda: z_s - z_u,
    }
    return np.stack([gains[name]() for name in names], axis=-1)


# --- force laws of the nonlinear elements (docs/design.md, section 3) ---------------------------
#
# The nonlinear models are described to the compiled code by a ForceModel of plain arrays:
# the damper curve per unit c_d (phi(v) = F(v) / c_d_reference, linear beyond the end nodes),
# the velocities where its slope changes, the two end stops and the tyre contact law. The
# compiled force laws themselves are in qvm.vehicle.forces, so that this module needs no numba.


class ForceModel(NamedTuple):
    """Arrays that describe the force laws to the compiled integrator.

    Attributes
    ----------
    damper_velocity : ndarray, shape (n_nodes,)
        Compression velocity v_u - v_s at the nodes of the damper curve. [m/s]
    damper_shape : ndarray, shape (2 n_nodes - 1,)
        Damper force per unit c_d at the nodes, phi = F / c_d_reference [m/s], followed by
        the slopes of the n_nodes - 1 segments [-].
    damper_kinks : ndarray, shape (n_kinks,)
        Node velocities where the slope of the curve changes (switching instants). [m/s]
    stops : ndarray, shape (6,)
        Bump stop gap [m], stiffness [N/m], cubic [N/m^3]; rebound stop the same. A missing
        stop has an infinite gap.
    liftoff : bool
        True: the tyre only pushes, total force max(0, F_static + k_t (z_r - z_u)).
    """

    damper_velocity: np.ndarray
    damper_shape: np.ndarray
    damper_kinks: np.ndarray
    stops: np.ndarray
    liftoff: bool

    @property
    def is_linear(self) -> bool:
        return (
            not self.liftoff
            and self.damper_kinks.size == 0
            and np.array_equal(self.damper_shape, [-1.0, 0.0, 1.0, 1.0, 1.0])
            and np.all(np.isinf(self.stops[[0, 3]]))
        )


TIRE_MODELS = ("linear", "liftoff")


def force_model(suspension=None, tire="linear") -> ForceModel:
    """Build the :class:`ForceModel` of a :class:`~qvm.vehicle.parameters.Suspension` and tyre law."""
    if tire not in TIRE_MODELS:
        raise ValueError(f"unknown tire model {tire!r}; valid: {list(TIRE_MODELS)}")
    damper = None if suspension is None else suspension.damper
    if damper is None:
        v = np.array([-1.0, 0.0, 1.0])
        phi = v.copy()
    else:
        v = np.array(damper.velocity, dtype=float)
        phi = np.array(damper.force, dtype=float) / damper.reference
    slopes = np.diff(phi) / np.diff(v)
    kinks = v[1:-1][~np.isclose(slopes[1:], slopes[:-1], rtol=1e-12, atol=0.0)]
    phi = np.concatenate([phi, slopes])
    stops = np.array([np.inf, 0.0, 0.0, np.inf, 0.0, 0.0])
    for offset, stop in (
        (0, getattr(suspension, "bump_stop", None)),
        (3, getattr(suspension, "rebound_stop", None)),
    ):
        if stop is not None:
            stops[offset : offset + 3] = stop.gap, stop.stiffness, stop.cubic
    return ForceModel(v, phi, kinks, stops, tire == "liftoff")


# --- time step ------------------------------------------------------------------------------

# dt must sample the fastest mode of every run at least this often (see check_time_step)
SAMPLES_PER_PERIOD = 10


def check_time_step(p, dt):
    """Refuse a dt that cannot resolve the fastest mode of some parameter set of the batch.

    The exact method is stable at any dt, but metrics are taken at the samples: a peak
    between two samples of a mode sampled less than SAMPLES_PER_PERIOD times a period is
    silently missed. The fastest mode is max |lambda| of A (the corner k_t = max, m_u = min
    of a design is the stiffest).
    """
    A, _ = state_matrices(p)
    rate = np.abs(np.linalg.eigvals(A)).max(axis=1)  # [rad/s]
    limit = 2 * np.pi / SAMPLES_PER_PERIOD
    worst = int(np.argmax(rate))
    if rate[worst] * dt > limit:
        names = ", ".join(f"{n}={v:g}" for n, v in zip(PARAMETER_NAMES, p[worst], strict=True))
        raise ValueError(
            f"dt = {dt:g} s is too coarse for parameter set {worst} ({names}): its fastest "
            f"eigenvalue, |lambda| = {rate[worst]:.4g} rad/s, needs dt <= {limit / rate[worst]:.3g} s "
            f"({SAMPLES_PER_PERIOD} samples per 2 pi / |lambda|)"
        )
