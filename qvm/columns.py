"""Names, units and descriptions of the stored channels and metrics (DESIGN.md section 2).

Plain data, importable without the compiled code: the tables, figures and the workflow's
Snakefile need them, not numba. :mod:`qvm.outputs` computes them.
"""

__all__ = ["CHANNEL_UNITS", "METRIC_UNITS", "METRIC_DESCRIPTIONS", "METRIC_NAMES"]

CHANNEL_UNITS = {
    "t": "s",
    "z_r": "m",
    "z_u": "m",
    "z_s": "m",
    "v_u": "m/s",
    "v_s": "m/s",
    "a_u": "m/s^2",
    "a_s": "m/s^2",
    "f_tire": "N",
    "f_z": "N",
    "travel": "m",
}
METRIC_UNITS = {
    "peak_body_acc": "m/s^2",
    "rms_body_acc": "m/s^2",
    "peak_tire_force": "N",
    "min_tire_force": "N",
    "max_travel": "m",
    "contact_loss_s": "s",
    "contact_loss_events": "1",
}
METRIC_DESCRIPTIONS = {
    "peak_body_acc": "peak body acceleration max|a_s|, ride comfort",
    "rms_body_acc": "RMS body acceleration over the simulated window, ride comfort",
    "peak_tire_force": "peak dynamic tyre force max|f_tire|, road holding",
    "min_tire_force": "minimum total tyre force min f_z (eq. 16); < 0 means the tyre left the road",
    "max_travel": "maximum suspension travel max|z_s - z_u| (eq. 17)",
    "contact_loss_s": "total time the tyre is off the road (linear tyre: f_z < 0)",
    "contact_loss_events": "number of times f_z drops below 0",
}
METRIC_NAMES = tuple(METRIC_UNITS)
