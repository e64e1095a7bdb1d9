"""Layouts of the arrays packed for the compiled kernels, and the kernels' lane count.

Plain integers, no numba and no numpy: the workflow's resource model imports :data:`LANES`
without paying for the compiler. numba freezes these values into a kernel when it compiles
it; the kernels' cache is keyed on this file too (:mod:`qvm.kernels.cache`), so a changed value
recompiles them.
"""

__all__ = [
    "LANES",
    "K_S",
    "C_D",
    "K_T",
    "M_S",
    "M_U",
    "F_STATIC",
    "INV_M_S",
    "INV_M_U",
    "N_RUN_PARAMS",
    "CONTACT_AD",
    "CONTACT_G0",
    "CONTACT_G1",
    "FLIGHT_AD",
    "FLIGHT_CONST",
    "N_COEF",
    "BUMP_GAP",
    "BUMP_STIFFNESS",
    "BUMP_CUBIC",
    "REBOUND_GAP",
    "REBOUND_STIFFNESS",
    "REBOUND_CUBIC",
    "SWITCH_CONTACT",
    "SWITCH_BUMP",
    "SWITCH_REBOUND",
    "SWITCH_KINKS",
]

# runs advanced together by one core; 32 measured fastest on AVX2 (16: +8 %, 64: +15 %)
LANES = 32

# --- run parameters: one row a run, shape (n_runs, N_RUN_PARAMS) (events.pack_run_params) ---
# the five parameters in the order of qvm.vehicle.parameters.PARAMETER_NAMES, then derived ones
K_S = 0  # spring stiffness [N/m]
C_D = 1  # damping coefficient [N s/m]
K_T = 2  # tyre stiffness [N/m]
M_S = 3  # sprung mass [kg]
M_U = 4  # unsprung mass [kg]
F_STATIC = 5  # static tyre load g (m_s + m_u) [N]
INV_M_S = 6  # 1 / m_s [1/kg]
INV_M_U = 7  # 1 / m_u [1/kg]
N_RUN_PARAMS = 8

# --- exact-method coefficients: one row a run, shape (n_runs, N_COEF) (exact._coefficients) ---
# Ad blocks are 4x4 row-major: Ad[i, k] at CONTACT_AD + 4 i + k; vectors are 4 long
CONTACT_AD = 0  # Ad of the contact mode
CONTACT_G0 = 16  # G0: response to the road height at the step's start
CONTACT_G1 = 20  # G1: response to the road's rise over the step
FLIGHT_AD = 24  # Ad of the flight mode (no tyre spring)
FLIGHT_CONST = 40  # constant term of the flight step (the static load no longer carried)
N_COEF = 44

# --- end stops: qvm.vehicle.model.ForceModel.stops, shape (6,) ---
BUMP_GAP = 0  # travel z_u - z_s where the bump stop engages [m]; inf: no stop
BUMP_STIFFNESS = 1  # [N/m]
BUMP_CUBIC = 2  # [N/m^3]
REBOUND_GAP = 3  # travel z_s - z_u where the rebound stop engages [m]; inf: no stop
REBOUND_STIFFNESS = 4  # [N/m]
REBOUND_CUBIC = 5  # [N/m^3]

# --- switching functions of the events method: index into its g and active arrays ---
SWITCH_CONTACT = 0  # tyre contact function [N]
SWITCH_BUMP = 1  # bump stop [m]
SWITCH_REBOUND = 2  # rebound stop [m]
SWITCH_KINKS = 3  # first damper kink [m/s]; one per kink from here on
