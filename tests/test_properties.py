"""Properties of the linear quarter-vehicle model, checked on random roads and vehicles (hypothesis).

The paper's model (eq. (14) in [1]_) is linear and time-invariant from static equilibrium, so
the solver must (i) scale every linear output by c when the road is scaled by c, (ii) delay the
response by k steps when a bump is moved k steps further down the road, (iii) answer two bumps
with the sum of the answers to each, and (iv) give each parameter set of a batch exactly what it
gets alone (the Sobol chunks rely on it).

Each example simulates 1-2 s at dt = 1 ms. Tolerances are relative to the size of the response:
the exact recurrence is linear in the road, so only rounding separates the two sides.

References
----------
.. [1] Lajqi, S. et al. (2012). Modeling, simulation and sensitive analyzing of the terrain
   vehicle suspension system.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import qvm
from qvm.road import KMH, CosineBumps, SampledProfile
from qvm.vehicle.parameters import LAJQI2012, PARAMETER_NAMES

DT = 1e-3  # [s]
DURATION = 1.5  # [s]
RTOL = 1e-9  # of the largest value of a channel: rounding only
# channels linear in (road, states); f_z and the contact function carry the static load
LINEAR_CHANNELS = ("z_r", "z_u", "z_s", "v_u", "v_s", "a_u", "a_s", "f_tire", "travel")
# metrics that are norms of linear channels (a_w: of the Wk-filtered a_s), hence scale by |c|
HOMOGENEOUS_METRICS = (
    "peak_body_acc",
    "rms_body_acc",
    "peak_tire_force",
    "max_travel",
    "rms_weighted_body_acc",
    "vdv",
    "mtvv",
    "rms_tire_force",
    "dlc",
    "rms_travel",
)
SCALE_FREE_METRICS = ("crest_factor",)  # a ratio of two of them
EXAMPLES = 30

LOWER, UPPER = LAJQI2012.bounds.T


@st.composite
def vehicles(draw):
    """A parameter set inside the Table 3 ranges, shape (5,)."""
    return np.array(
        [
            draw(st.floats(lo, hi, allow_nan=False, allow_infinity=False))
            for lo, hi in zip(LOWER, UPPER, strict=True)
        ]
    )


speeds = st.floats(10.0, 60.0)  # [km/h]
heights = st.floats(-0.1, 0.1).filter(lambda h: abs(h) > 1e-3)  # [m]
lengths = st.floats(0.3, 3.0)  # [m]


@st.composite
def bump_roads(draw):
    """One or two cosine bumps within the first 5 m of the road, as (start, length, height) tuples."""
    first = (draw(st.floats(0.2, 2.0)), draw(lengths), draw(heights))
    bumps = [first]
    if draw(st.booleans()):
        gap = draw(st.floats(0.0, 2.0))
        bumps.append((first[0] + first[1] + gap, draw(lengths), draw(heights)))
    return bumps


@st.composite
def profiles(draw):
    """A sampled road: 3-12 points with increasing distances from 0, heights within 0.1 m."""
    n = draw(st.integers(3, 12))
    steps = draw(st.lists(st.floats(0.05, 1.0), min_size=n - 1, max_size=n - 1))
    distance = np.concatenate([[0.0], np.cumsum(steps)])
    height = np.array([0.0] + draw(st.lists(st.floats(-0.1, 0.1), min_size=n - 1, max_size=n - 1)))
    return distance, height


def _channels(params, road, speed, duration=DURATION, tire="linear"):
    """Result (with the ride metrics, so the properties cover them too) and its channels."""
    result = qvm.simulate(params, road, speed, dt=DT, duration=duration, tire=tire, comfort=True)
    return result, result.channels()


def _assert_close(actual, expected, name, rtol=RTOL):
    scale = max(np.max(np.abs(expected)), np.max(np.abs(actual)), 1e-300)
    np.testing.assert_allclose(actual, expected, rtol=0, atol=rtol * scale, err_msg=name)


@settings(max_examples=EXAMPLES, deadline=None)
@given(
    p=vehicles(), speed=speeds, bumps=bump_roads(), scale=st.floats(-5.0, 5.0).filter(lambda c: abs(c) > 1e-2)
)
def test_scaling_the_road_scales_every_linear_output(p, speed, bumps, scale):
    base, base_ch = _channels(p, CosineBumps(bumps), speed)
    scaled_bumps = [(start, length, scale * height) for start, length, height in bumps]
    scaled, scaled_ch = _channels(p, CosineBumps(scaled_bumps), speed)
    for name in LINEAR_CHANNELS:
        _assert_close(scaled_ch[name], scale * base_ch[name], name)
    for name in HOMOGENEOUS_METRICS:
        assert scaled.metrics[name][0] == pytest.approx(abs(scale) * base.metrics[name][0], rel=RTOL), name
    for name in SCALE_FREE_METRICS:
        assert scaled.metrics[name][0] == pytest.approx(base.metrics[name][0], rel=RTOL), name


@settings(max_examples=EXAMPLES, deadline=None)
@given(p=vehicles(), profile=profiles(), scale=st.floats(-5.0, 5.0).filter(lambda c: abs(c) > 1e-2))
def test_scaling_a_sampled_profile_scales_the_states(p, profile, scale):
    distance, height = profile
    speed = 20.0
    _, base = _channels(p, SampledProfile(distance, height), speed)
    _, scaled = _channels(p, SampledProfile(distance, scale * height), speed)
    for name in LINEAR_CHANNELS:
        _assert_close(scaled[name], scale * base[name], name)


@settings(max_examples=EXAMPLES, deadline=None)
@given(
    p=vehicles(),
    speed=speeds,
    start=st.floats(0.2, 2.0),
    length=lengths,
    height=heights,
    delay_steps=st.integers(1, 500),
)
def test_delaying_a_bump_delays_the_response(p, speed, start, length, height, delay_steps):
    shift = speed * KMH * delay_steps * DT  # the distance covered in delay_steps steps [m]
    _, early = _channels(p, CosineBumps([(start, length, height)]), speed)
    _, late = _channels(p, CosineBumps([(start + shift, length, height)]), speed)
    for name in LINEAR_CHANNELS:
        # before the delayed bump arrives the vehicle rests at equilibrium ...
        _assert_close(late[name][0, :delay_steps], np.zeros(delay_steps), name, rtol=1e-12)
        # ... then does what it did delay_steps earlier
        _assert_close(late[name][0, delay_steps:], early[name][0, :-delay_steps], name)


@settings(max_examples=EXAMPLES, deadline=None)
@given(p=vehicles(), speed=speeds, first=st.tuples(st.floats(0.2, 2.0), lengths, heights), gap=st.floats(0.0, 2.0),
       second=st.tuples(lengths, heights))  # fmt: skip
def test_two_bumps_give_the_sum_of_their_responses(p, speed, first, gap, second):
    one = first
    two = (first[0] + first[1] + gap, *second)
    _, both = _channels(p, CosineBumps([one, two]), speed)
    _, only_one = _channels(p, CosineBumps([one]), speed)
    _, only_two = _channels(p, CosineBumps([two]), speed)
    for name in LINEAR_CHANNELS:
        _assert_close(both[name], only_one[name] + only_two[name], name)


@settings(max_examples=EXAMPLES, deadline=None)
@given(
    batch=st.lists(vehicles(), min_size=2, max_size=70).map(np.array),  # past two blocks of LANES
    speed=speeds,
    bumps=bump_roads(),
    tire=st.sampled_from(["linear", "liftoff"]),
    data=st.data(),
)
def test_a_batch_gives_each_parameter_set_what_it_gets_alone(batch, speed, bumps, tire, data):
    road = CosineBumps(bumps)

    def run(params):  # the ride accumulators are per lane too
        return qvm.simulate(params, road, speed, dt=DT, duration=1.0, tire=tire, comfort=True)

    together = run(batch)
    # a split anywhere (two Sobol chunks) and a few runs alone get bit for bit the same
    split = data.draw(st.integers(1, len(batch) - 1), label="split")
    head, tail = run(batch[:split]), run(batch[split:])
    np.testing.assert_array_equal(np.concatenate([head.states, tail.states]), together.states)
    for name in together.metrics:
        np.testing.assert_array_equal(
            np.concatenate([head.metrics[name], tail.metrics[name]]), together.metrics[name], err_msg=name
        )
    picks = data.draw(
        st.lists(st.integers(0, len(batch) - 1), min_size=1, max_size=3, unique=True), label="alone"
    )
    for i in picks:
        alone = run(batch[i])
        np.testing.assert_array_equal(together.states[i], alone.states[0], err_msg=f"run {i}")
        for name in together.metrics:
            assert together.metrics[name][i] == alone.metrics[name][0], (i, name)


@settings(max_examples=EXAMPLES // 2, deadline=None)
@given(batch=st.lists(vehicles(), min_size=2, max_size=40).map(np.array), speed=speeds, bumps=bump_roads())
def test_metrics_only_and_decimated_runs_agree_with_the_full_run(batch, speed, bumps):
    road = CosineBumps(bumps)
    kwargs = {"dt": DT, "duration": 1.0, "comfort": True}
    full = qvm.simulate(batch, road, speed, **kwargs)
    metrics_only = qvm.simulate(batch, road, speed, keep_states=False, **kwargs)
    decimated = qvm.simulate(batch, road, speed, decimate=20, **kwargs)
    np.testing.assert_array_equal(decimated.states, full.states[:, ::20])
    for name in full.metrics:
        np.testing.assert_array_equal(metrics_only.metrics[name], full.metrics[name], err_msg=name)
        np.testing.assert_array_equal(decimated.metrics[name], full.metrics[name], err_msg=name)


def test_liftoff_batch_equals_alone_at_a_coarser_step():
    corner = np.array([UPPER[0], UPPER[1], UPPER[2], LOWER[3], LOWER[4]])  # the stiffest set
    reference = LAJQI2012.parameters.as_array()
    road = qvm.paper_road()
    together = qvm.simulate(np.vstack([reference, corner]), road, 40, dt=2e-3, duration=3.0, tire="liftoff")
    alone = qvm.simulate(reference, road, 40, dt=2e-3, duration=3.0, tire="liftoff")
    np.testing.assert_array_equal(together.states[0], alone.states[0])


def test_the_strategies_stay_inside_the_guarded_region():
    # every vehicle the strategies draw is inside Table 3, whose stiffest corner dt = 1 ms resolves
    corner = np.array([UPPER[0], UPPER[1], UPPER[2], LOWER[3], LOWER[4]])
    qvm.solve.check_time_step(corner[None, :], DT)
    assert len(PARAMETER_NAMES) == LOWER.size == 5
