"""Names, units and descriptions of the stored channels and metrics (docs/design.md, section 2).

Plain data, importable without the compiled code: the tables, figures and the workflow's
Snakefile need them, not numba. :mod:`qvm.measures.outputs` computes them.

Two sets of metrics: :data:`METRIC_UNITS`, computed by every run, and
:data:`RIDE_METRIC_UNITS`, the ISO 2631-1 comfort and road-holding measures computed when
``qvm.simulate(..., comfort=True)`` asks for them. Each metric is either a **stationary**
measure (an RMS, taken over t >= ``settle``: on a random road the vehicle and the Wk filter
start from rest, docs/ride.md) or a **transient** (a peak, a dose, a count, over the whole run);
:data:`STATIONARY_METRIC_NAMES` lists the first kind, and every description says which.
"""

__all__ = [
    "METRIC_FORMATS",
    "PAPER_TYRE",
    "TIRE_ORDER",
    "format_metric",
    "format_number",
    "format_quantity",
    "HEADLINE_METRICS",
    "with_unit",
    "tire_order",
    "CHANNEL_UNITS",
    "METRIC_UNITS",
    "METRIC_DESCRIPTIONS",
    "METRIC_NAMES",
    "DERIVED_METRIC_NAMES",
    "RIDE_METRIC_UNITS",
    "ALL_METRIC_UNITS",
    "RIDE_METRIC_DESCRIPTIONS",
    "RIDE_METRIC_NAMES",
    "STATIONARY_METRIC_NAMES",
]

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
    "max_compression": "m",
    "max_extension": "m",
    "peak_dlc": "1",
}
METRIC_DESCRIPTIONS = {
    "peak_body_acc": "peak body acceleration max|a_s|, ride comfort; transient, whole run",
    "rms_body_acc": "RMS body acceleration, ride comfort; stationary, t >= settle",
    "peak_tire_force": "peak dynamic tyre force max|f_tire|, road holding; transient, whole run",
    "min_tire_force": "minimum total tyre force min f_z (eq. 16); < 0 means the tyre left the road; "
    "transient, whole run",
    "max_travel": "maximum suspension travel max|z_s - z_u| (eq. 17); transient, whole run",
    "contact_loss_s": "total time the tyre is off the road (linear tyre: f_z < 0); transient, whole run",
    "contact_loss_events": "number of times f_z drops below 0; transient, whole run",
    "max_compression": "largest compression max(z_u - z_s) from static equilibrium, towards the bump stop "
    "(0 if the suspension never compresses); transient, whole run",
    "max_extension": "largest extension max(z_s - z_u) from static equilibrium, towards full rebound "
    "(0 if the suspension never extends); transient, whole run",
    "peak_dlc": "peak dynamic load coefficient: peak_tire_force over the static load g (m_s + m_u), "
    "road holding comparable between vehicles of different mass; transient, whole run",
}
METRIC_NAMES = tuple(METRIC_UNITS)
# computed from the other metrics and the parameters after the loop, not accumulated in it
DERIVED_METRIC_NAMES = ("peak_dlc",)
RIDE_METRIC_UNITS = {
    "rms_weighted_body_acc": "m/s^2",
    "vdv": "m/s^1.75",
    "mtvv": "m/s^2",
    "crest_factor": "1",
    "rms_tire_force": "N",
    "dlc": "1",
    "rms_travel": "m",
}
RIDE_METRIC_DESCRIPTIONS = {
    "rms_weighted_body_acc": "ISO 2631-1 a_w: RMS of the Wk-weighted body acceleration, ride comfort; "
    "stationary, t >= settle",
    "vdv": "ISO 2631-1 vibration dose value (sum a_w^4 dt)^(1/4), a dose cumulative over the exposure, "
    "ride comfort; transient, whole run",
    "mtvv": "ISO 2631-1 maximum transient vibration value: largest 1 s running RMS of a_w; transient, "
    "whole run",
    "crest_factor": "max|a_w| / a_w, both over t >= settle (ISO 2631-1: the basic method holds up to 9); "
    "stationary, t >= settle",
    "rms_tire_force": "RMS dynamic tyre force f_tire, road holding; stationary, t >= settle",
    "dlc": "dynamic load coefficient: RMS f_tire over the static load g (m_s + m_u), road holding; "
    "stationary, t >= settle",
    "rms_travel": "RMS suspension travel z_s - z_u (eq. 17); stationary, t >= settle",
}
RIDE_METRIC_NAMES = tuple(RIDE_METRIC_UNITS)
# the unit of every metric a run can compute: the core metrics, then the ride metrics
ALL_METRIC_UNITS = {**METRIC_UNITS, **RIDE_METRIC_UNITS}
# the metrics taken over t >= settle; every other one covers the whole run
STATIONARY_METRIC_NAMES = (
    "rms_body_acc",
    "rms_weighted_body_acc",
    "crest_factor",
    "rms_tire_force",
    "dlc",
    "rms_travel",
)

# the responses an engineer reads first (summary.md's headline table, qvm runs compare)
HEADLINE_METRICS = ("peak_body_acc", "peak_tire_force", "peak_dlc", "max_travel", "contact_loss_s")
# One format per metric wherever the summary prints it (units: qvm.measures.columns.ALL_METRIC_UNITS)
METRIC_FORMATS = {
    "peak_body_acc": ".3f",
    "rms_body_acc": ".3f",
    "peak_tire_force": ".0f",
    "min_tire_force": ".0f",
    "max_travel": ".4f",
    "contact_loss_s": ".3f",
    "contact_loss_events": ".0f",
    "max_compression": ".4f",
    "max_extension": ".4f",
    "peak_dlc": ".3f",
    "rms_weighted_body_acc": ".3f",
    "vdv": ".3f",
    "mtvv": ".3f",
    "crest_factor": ".2f",
    "rms_tire_force": ".0f",
    "dlc": ".4f",
    "rms_travel": ".5f",
}
TIRE_ORDER = ("linear", "liftoff")  # the paper's tyre first, everywhere
PAPER_TYRE = "(linear tyre model)"  # every paper figure of a vehicle response names its tyre model


def format_metric(metric: str, value) -> str:
    """``value`` of ``metric`` in the one format the summary uses for it (no unit)."""
    text = format(float(value), METRIC_FORMATS.get(metric, ".4g"))
    return text.lstrip("-") if float(text) == 0 else text  # no "-0"


def with_unit(text: str, unit: str) -> str:
    """A number's text followed by its unit, "0.05 m"; the bare number for the unit "1" of a count
    or a ratio (never "2 1")."""
    return text if unit in ("1", "") else f"{text} {unit}"


def format_quantity(metric: str, value) -> str:
    """``value`` of ``metric`` in its format with its unit (:func:`format_metric`, :func:`with_unit`)."""
    return with_unit(format_metric(metric, value), ALL_METRIC_UNITS.get(metric, ""))


def format_number(value) -> str:
    """A parameter's value as an engineer writes it: whole units from 100 up (35000 N/m, not
    3.5e+04), four significant digits below."""
    value = float(value)
    return f"{value:.0f}" if 100 <= abs(value) < 1e7 else f"{value:.4g}"


def tire_order(tires) -> list[str]:
    """The tyre models in ``tires``, each once: linear first, then lift-off, then any other."""
    tires = list(dict.fromkeys(tires))
    rank = {tire: k for k, tire in enumerate(TIRE_ORDER)}
    return sorted(tires, key=lambda tire: (rank.get(tire, len(rank)), tires.index(tire)))
