"""The compiled force laws of suspension and tyre (docs/design.md, section 3).

Inlined into the kernels of :mod:`qvm.solve` and into :func:`qvm.measures.outputs.fill_channels`, so
every integrator evaluates the same laws; the arrays that describe the nonlinear ones are a
:class:`qvm.vehicle.model.ForceModel` (stops laid out as in :mod:`qvm.kernels.layout`).
"""

from __future__ import annotations

from qvm.kernels.cache import kernel_jit
from qvm.kernels.layout import (
    BUMP_CUBIC,
    BUMP_GAP,
    BUMP_STIFFNESS,
    REBOUND_CUBIC,
    REBOUND_GAP,
    REBOUND_STIFFNESS,
)

__all__ = [
    "contact_force",
    "damper_per_unit",
    "linear_suspension_force",
    "stop_force",
    "suspension_force",
    "tire_force",
]


@kernel_jit(inline="always")
def damper_per_unit(v, nodes_v, nodes_phi):
    """phi(v): the damper curve per unit c_d, linear between nodes and beyond the ends.

    ``nodes_phi`` holds the values at the n nodes followed by the n - 1 segment slopes.
    """
    n = nodes_v.shape[0]
    i = 0
    while i < n - 2 and nodes_v[i + 1] <= v:
        i += 1
    return nodes_phi[i] + (v - nodes_v[i]) * nodes_phi[n + i]


@kernel_jit(inline="always")
def stop_force(travel, gap, stiffness, cubic):
    """k d + k3 d^3 with d = travel - gap when positive, else 0. [N]"""
    d = travel - gap
    if d <= 0.0:
        return 0.0
    return stiffness * d + cubic * d * d * d


@kernel_jit(inline="always")
def suspension_force(compression, velocity, k_s, c_d, nodes_v, nodes_phi, stops):
    """Force of spring, damper and stops pushing the body up (and the wheel down). [N]

    compression = z_u - z_s [m], velocity = v_u - v_s [m/s].
    """
    return (
        k_s * compression
        + c_d * damper_per_unit(velocity, nodes_v, nodes_phi)
        + stop_force(compression, stops[BUMP_GAP], stops[BUMP_STIFFNESS], stops[BUMP_CUBIC])
        - stop_force(-compression, stops[REBOUND_GAP], stops[REBOUND_STIFFNESS], stops[REBOUND_CUBIC])
    )


@kernel_jit(inline="always")
def linear_suspension_force(compression, velocity, k_s, c_d):
    """The paper's linear spring and damper, k_s (z_u - z_s) + c_d (v_u - v_s). [N]

    :func:`suspension_force` of the linear suspension in closed form (no node search, no stops),
    for the exact method, whose suspension is linear by construction.
    """
    return k_s * compression + c_d * velocity


@kernel_jit(inline="always")
def contact_force(f_static, k_t, z_r, z_u):
    """The contact function F_static + k_t (z_r - z_u): the linear tyre's total force. [N]

    f_static is the static tyre load g (m_s + m_u) [N]; the tyre is off the road while the
    function is negative (see :func:`tire_force`).
    """
    return f_static + k_t * (z_r - z_u)


@kernel_jit(inline="always")
def tire_force(contact, liftoff):
    """Total vertical tyre force from the contact function of :func:`contact_force`. [N]

    The linear tyre returns it as it is; the lift-off tyre (``liftoff``) only pushes.
    """
    if liftoff and contact < 0.0:
        return 0.0
    return contact
