"""The compiled force laws of the nonlinear elements (DESIGN.md section 3).

Inlined into the integrators of :mod:`qvm.solve` and into :func:`qvm.outputs.fill_channels`; the arrays that describe them are a :class:`qvm.model.ForceModel`.
"""

from __future__ import annotations

from numba import njit

__all__ = ["damper_per_unit", "stop_force", "suspension_force", "tire_force"]


@njit(cache=True, inline="always")
def damper_per_unit(v, nodes_v, nodes_phi):
    """phi(v): the damper curve per unit c_d, linear between nodes and beyond the ends.

    ``nodes_phi`` holds the values at the n nodes followed by the n - 1 segment slopes.
    """
    n = nodes_v.shape[0]
    i = 0
    while i < n - 2 and nodes_v[i + 1] <= v:
        i += 1
    return nodes_phi[i] + (v - nodes_v[i]) * nodes_phi[n + i]


@njit(cache=True, inline="always")
def stop_force(travel, gap, stiffness, cubic):
    """k d + k3 d^3 with d = travel - gap when positive, else 0. [N]"""
    d = travel - gap
    if d <= 0.0:
        return 0.0
    return stiffness * d + cubic * d * d * d


@njit(cache=True, inline="always")
def suspension_force(compression, velocity, k_s, c_d, nodes_v, nodes_phi, stops):
    """Force of spring, damper and stops pushing the body up (and the wheel down). [N]

    compression = z_u - z_s [m], velocity = v_u - v_s [m/s].
    """
    return (
        k_s * compression
        + c_d * damper_per_unit(velocity, nodes_v, nodes_phi)
        + stop_force(compression, stops[0], stops[1], stops[2])
        - stop_force(-compression, stops[3], stops[4], stops[5])
    )


@njit(cache=True, inline="always")
def tire_force(contact, liftoff):
    """Total vertical tyre force from the contact function F_static + k_t (z_r - z_u). [N]"""
    if liftoff and contact < 0.0:
        return 0.0
    return contact
