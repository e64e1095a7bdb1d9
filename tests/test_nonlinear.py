"""Tyre lift-off, asymmetric and tabulated dampers and end stops: the events method.

Truth: scipy's DOP853 at rtol 1e-10 with the same force laws on the same sampled road,
integrated interval by interval (qvm.simulate(method="DOP853", road_input="sampled")); energy
conservation; and exact equality with the linear model where nothing nonlinear happens.
"""

import numpy as np
import pytest

import qvm
from qvm.cli.main import main
from qvm.road import CosineBumps, paper_road
from qvm.vehicle.parameters import LAJQI2012, Damper, Stop, Suspension, VehicleFileError, vehicle_from_mapping

ROAD = paper_road()
# window of each speed: past the second bump by 0.5 s (the reference is slow)
WINDOW = {10: 9.5, 20: 5.0, 40: 2.75}
FULL = Suspension(
    damper=Damper.asymmetric(compression=3000.0, rebound=7000.0, reference=LAJQI2012.parameters.c_d),
    bump_stop=Stop(gap=0.03, stiffness=1.0e5, cubic=1.0e7),
    rebound_stop=Stop(gap=0.04, stiffness=1.0e5),
)
MODELS = {  # model: its force laws and the methods that integrate it
    "liftoff": (dict(tire="liftoff"), ("exact", "events")),
    "liftoff+asymmetric+stops": (dict(tire="liftoff", suspension=FULL), ("events",)),
}


@pytest.fixture(scope="module", params=[10, 20, 40], ids=lambda v: f"{v}kmh")
def speed(request):
    return request.param


@pytest.fixture(scope="module", params=list(MODELS), ids=list(MODELS))
def runs(request, speed):
    kw, methods = MODELS[request.param]
    ref = qvm.simulate(
        LAJQI2012, ROAD, speed, duration=WINDOW[speed], method="DOP853", road_input="sampled", **kw
    )
    ours = {m: qvm.simulate(LAJQI2012, ROAD, speed, duration=WINDOW[speed], method=m, **kw) for m in methods}
    return ours, ref


@pytest.mark.slow
def test_our_methods_against_dop853(runs):
    ours, ref = runs
    assert ref.method == "DOP853"
    for method, run in ours.items():
        assert run.method == method
        assert np.abs(run.states[..., :2] - ref.states[..., :2]).max() < 1e-5, method  # [m]
        for name in ("peak_body_acc", "peak_tire_force", "max_travel"):
            assert run.metrics[name][0] == pytest.approx(ref.metrics[name][0], rel=5e-3), (method, name)
        assert abs(run.metrics["contact_loss_s"][0] - ref.metrics["contact_loss_s"][0]) < 2e-3, method  # [s]
        assert run.metrics["contact_loss_events"][0] == ref.metrics["contact_loss_events"][0], method


@pytest.mark.slow
def test_the_paper_vehicle_leaves_the_road_and_liftoff_keeps_f_z_nonnegative(runs):
    ours, _ = runs
    for run in ours.values():
        assert run.metrics["contact_loss_s"][0] > 0.05
        assert run.channels()["f_z"].min() == 0.0
        assert run.metrics["min_tire_force"][0] == 0.0


def test_auto_takes_the_piecewise_exact_path_for_the_liftoff_tyre_alone():
    assert qvm.simulate(LAJQI2012, ROAD, 20, duration=1.0, tire="liftoff").method == "exact"
    assert qvm.simulate(LAJQI2012, ROAD, 20, duration=1.0, tire="liftoff", suspension=FULL).method == "events"


def test_liftoff_equals_linear_where_the_tyre_stays_on_the_road():
    gentle = CosineBumps([(2.0, 3.0, 0.01)], length=5.0)
    for method in ("events", "exact"):
        lifted = qvm.simulate(LAJQI2012, gentle, 10, duration=4.0, tire="liftoff", method=method)
        assert lifted.metrics["contact_loss_s"][0] == 0.0 and lifted.metrics["min_tire_force"][0] > 0
        linear = qvm.simulate(LAJQI2012, gentle, 10, duration=4.0, method=method)
        np.testing.assert_array_equal(lifted.states, linear.states, err_msg=method)
        for name in lifted.metrics:
            assert lifted.metrics[name][0] == pytest.approx(linear.metrics[name][0], rel=1e-13, abs=1e-13), (
                name
            )
    exact = qvm.simulate(LAJQI2012, gentle, 10, duration=4.0)
    events = qvm.simulate(LAJQI2012, gentle, 10, duration=4.0, method="events")
    np.testing.assert_allclose(events.states[..., :2], exact.states[..., :2], rtol=0, atol=1e-9)


def _energy(vehicle, states):
    k_s, _, k_t, m_s, m_u = vehicle.as_array()
    f_static = 9.81 * (m_s + m_u)
    deflection = f_static / k_t
    z_u, z_s, v_u, v_s = np.moveaxis(states, -1, 0)
    # the tyre's one-sided potential, gravity included: quadratic in contact, linear in flight
    tyre = np.where(
        z_u <= deflection, 0.5 * k_t * z_u**2, 0.5 * k_t * deflection**2 + f_static * (z_u - deflection)
    )
    return 0.5 * m_u * v_u**2 + 0.5 * m_s * v_s**2 + 0.5 * k_s * (z_u - z_s) ** 2 + tyre


UNDAMPED = LAJQI2012.parameters.replace(c_d=1e-9)  # 1e-9 N s/m dissipates < 1e-7 J here


def _hopping_drift(method, substeps):
    """Largest relative energy drift of the undamped wheel dropped from 5 cm onto a flat road."""
    run = qvm.simulate(
        UNDAMPED,
        CosineBumps([], length=1.0),
        10,
        duration=10.0,
        tire="liftoff",
        initial_state=[0.05, 0.05, 0.0, 0.0],
        substeps=substeps,
        method=method,
    )
    assert run.metrics["contact_loss_events"][0] > 50  # it hops: many lift-off phases
    energy = _energy(UNDAMPED, run.states[0])
    return np.abs(energy / energy[0] - 1).max()


@pytest.mark.parametrize(
    "substeps, bound", [(1, 5e-5), (2, 2e-6), (4, 1e-7)], ids=["h=dt", "h=dt/2", "h=dt/4"]
)
def test_energy_is_conserved_through_liftoff(substeps, bound):
    assert _hopping_drift("events", substeps) < bound


def test_energy_drift_converges_at_high_order():
    drifts = np.array([_hopping_drift("events", substeps) for substeps in (1, 2, 4)])
    orders = np.log2(drifts[:-1] / drifts[1:])
    # an event stepped over instead of located would cap the order near 1-2
    assert np.all(orders > 3.5), orders


def test_piecewise_exact_liftoff_conserves_energy_to_rounding():
    # exact in each mode; only the steps that hold a landing or a lift-off are RK4 (h = dt/4)
    assert _hopping_drift("exact", 4) < 1e-7


def test_symmetric_damper_table_equals_the_linear_damper():
    c = LAJQI2012.parameters.c_d
    table = Suspension(damper=Damper((-2.0, -0.5, 0.0, 0.5, 2.0), (-2 * c, -0.5 * c, 0.0, 0.5 * c, 2 * c), c))
    tabled = qvm.simulate(LAJQI2012, ROAD, 20, suspension=table)
    assert tabled.method == "events"
    linear = qvm.simulate(LAJQI2012, ROAD, 20, method="events")
    np.testing.assert_allclose(tabled.states, linear.states, rtol=0, atol=1e-12)
    exact = qvm.simulate(LAJQI2012, ROAD, 20)
    np.testing.assert_allclose(tabled.states[..., :2], exact.states[..., :2], rtol=0, atol=1e-8)


def test_asymmetric_damper_with_equal_coefficients_is_linear():
    c = LAJQI2012.parameters.c_d
    same = Suspension(damper=Damper.asymmetric(c, c, c))
    assert qvm.simulate(LAJQI2012, ROAD, 20, suspension=same).method == "exact"


def test_stops_that_never_engage_change_nothing():
    far = Suspension(bump_stop=Stop(gap=1.0, stiffness=1e6), rebound_stop=Stop(gap=1.0, stiffness=1e6))
    with_stops = qvm.simulate(LAJQI2012, ROAD, 20, suspension=far, substeps=1)
    without = qvm.simulate(LAJQI2012, ROAD, 20, method="events", substeps=1)
    np.testing.assert_array_equal(with_stops.states, without.states)


def test_bump_stop_limits_travel():
    stop = Suspension(bump_stop=Stop(gap=0.02, stiffness=4e5), rebound_stop=Stop(gap=0.02, stiffness=4e5))
    free = qvm.simulate(LAJQI2012, ROAD, 20)
    stopped = qvm.simulate(LAJQI2012, ROAD, 20, suspension=stop)
    assert stopped.metrics["max_travel"][0] < 0.75 * free.metrics["max_travel"][0]


@pytest.mark.parametrize("n", [1, 5, 33], ids=lambda n: f"n={n}")
def test_batch_equals_one_by_one(n):
    rng = np.random.default_rng(n)
    lo, hi = LAJQI2012.bounds.T
    batch = lo + (hi - lo) * rng.random((n, 5))
    for suspension in (FULL, None):  # events method; piecewise-exact lift-off
        together = qvm.simulate(
            batch, ROAD, 40, duration=3.0, tire="liftoff", suspension=suspension, substeps=2
        )
        for i in range(n):
            alone = qvm.simulate(
                batch[i], ROAD, 40, duration=3.0, tire="liftoff", suspension=suspension, substeps=2
            )
            np.testing.assert_array_equal(together.states[i], alone.states[0])
            for name in together.metrics:
                assert together.metrics[name][i] == alone.metrics[name][0]


def test_kernel_metrics_equal_the_array_metrics():
    run = qvm.simulate(LAJQI2012, ROAD, 40, tire="liftoff", suspension=FULL)
    again = qvm.measures.outputs.metrics(run.params, run.timepts, run.road, run.states, run.forces)
    for name, values in run.metrics.items():
        assert values[0] == pytest.approx(again[name][0], rel=1e-12, abs=1e-12), name


def test_linear_only_methods_refuse_nonlinear_models():
    with pytest.raises(ValueError, match="linear model only"):
        qvm.simulate(LAJQI2012, ROAD, 20, suspension=FULL, method="exact")
    with pytest.raises(ValueError, match="linear model only"):
        qvm.simulate(LAJQI2012, ROAD, 20, tire="liftoff", method="rk4")
    with pytest.raises(ValueError, match="unknown tire model"):
        qvm.simulate(LAJQI2012, ROAD, 20, tire="bouncy")


def test_cli_takes_the_tire_model(capsys):
    assert main(["simulate", "--speed", "20", "--tire", "liftoff"]) == 0
    out = capsys.readouterr().out
    assert "contact_loss_s" in out


# --- vehicle files with nonlinear elements ----------------------------------------------


def _mapping(**suspension):
    return {
        "name": "x",
        "parameters": {"k_s": 55227, "c_d": 5230, "k_t": 201441, "m_s": 295, "m_u": 39},
        "suspension": suspension,
    }


def test_vehicle_file_with_nonlinear_elements_loads():
    spec = vehicle_from_mapping(
        _mapping(
            damper={"compression": 3000, "rebound": 7000},
            bump_stop={"gap": 0.05, "stiffness": 2e5, "cubic": 1e7},
            rebound_stop={"gap": 0.08, "stiffness": 2e5},
        )
    )
    assert spec.suspension.damper == Damper.asymmetric(3000.0, 7000.0, 5230.0)
    assert spec.suspension.bump_stop == Stop(0.05, 2e5, 1e7)
    assert spec.suspension.rebound_stop == Stop(0.08, 2e5, 0.0)
    assert not spec.suspension.is_linear
    assert qvm.simulate(spec, ROAD, 20).method == "events"  # the spec carries its suspension
    table = vehicle_from_mapping(
        _mapping(damper={"velocity": [-1, 0, 0.5, 1], "force": [-7000, 0, 1500, 2500]})
    )
    assert table.suspension.damper.velocity == (-1.0, 0.0, 0.5, 1.0)


@pytest.mark.parametrize(
    "suspension, message",
    [
        ({"damper": {"compression": -1, "rebound": 7000}}, r"suspension\.damper\.compression' must be > 0"),
        ({"damper": {"compression": 3000}}, r"'suspension\.damper' is missing \['rebound'\]"),
        ({"damper": {"velocity": [0, -1, 1], "force": [0, -1, 1]}}, "strictly increasing"),
        ({"damper": {"velocity": [0, 1], "force": [0, 1]}}, "span rebound"),
        ({"damper": {"velocity": [-1, 1], "force": [-1000, 2000]}}, "zero velocity must be 0"),
        ({"damper": {"velocity": [-1, 0, 1], "force": [500, 0, 1000]}}, "only dissipates"),
        ({"damper": {"velocity": [-1, 0], "force": [-1]}}, "one length"),
        ({"bump_stop": {"gap": -0.1, "stiffness": 1e5}}, r"bump_stop\.gap' must be >= 0"),
        ({"bump_stop": {"gap": 0.1}}, r"missing \['stiffness'\]"),
        ({"rebound_stop": {"gap": 0.1, "stiffness": 1e5, "k": 3}}, r"unknown key\(s\) \['k'\]"),
        ({"spring": {}}, r"unknown key\(s\) \['spring'\] in 'suspension'"),
        ({"bump_stop": {"gap": 0.1, "stiffness": float("nan")}}, "must be finite"),
    ],
    ids=[
        "negative-coefficient",
        "missing-rebound",
        "table-not-increasing",
        "table-no-rebound",
        "table-offset",
        "table-not-dissipative",
        "table-lengths",
        "negative-gap",
        "missing-stiffness",
        "unknown-stop-key",
        "unknown-element",
        "nan-stiffness",
    ],
)
def test_bad_suspension_is_refused_with_the_key(suspension, message):
    with pytest.raises(VehicleFileError, match=message):
        vehicle_from_mapping(_mapping(**suspension), where="cars/x.yaml")


# ---------------------------------------------------------------------------------------------
# the compiled pieces: force laws of qvm.vehicle.forces, the event locator of qvm.solve.events


def test_linear_force_laws_agree_with_the_general_ones():
    """The closed forms the exact method calls against the general laws of the events method
    with the paper's linear damper; the general damper evaluates v as -1 + (v + 1) (a rounding
    of 1 ulp of 1), hence the absolute bound of 1e-15 c_d."""
    from qvm.vehicle import forces
    from qvm.vehicle.model import force_model

    laws = force_model()
    k_s, c_d, k_t, m_s, m_u = LAJQI2012.parameters.as_array()
    for travel, velocity in [(0.01, -0.3), (-0.02, 0.7), (0.0, 0.0), (0.05, 2.5)]:
        general = forces.suspension_force(
            travel, velocity, k_s, c_d, laws.damper_velocity, laws.damper_shape, laws.stops
        )
        assert forces.linear_suspension_force(travel, velocity, k_s, c_d) == pytest.approx(
            general, abs=1e-15 * c_d
        )
    f_static = 9.81 * (m_s + m_u)
    contact = forces.contact_force(f_static, k_t, 0.01, 0.05)  # wheel 4 cm above its static place
    assert contact == f_static + k_t * (0.01 - 0.05) and contact < 0
    assert forces.tire_force(contact, True) == 0.0 and forces.tire_force(contact, False) == contact


def test_event_locator_finds_the_lift_off_instant_of_the_rk4_step():
    """Wheel and body 15 mm up, rising at 1 m/s together: the tyre (lift-off at 16.3 mm) leaves
    a flat road within a 5 ms step. The located instant is the root of the contact function
    along that RK4 step, which brentq finds to 1e-15 s: Illinois stops with the root in [a, b],
    b - a <= EVENT_XTOL h."""
    import scipy.optimize

    from qvm.kernels.layout import F_STATIC, K_T, SWITCH_CONTACT
    from qvm.solve.events import EVENT_XTOL, find_first_event, locate_event, pack_run_params, rk4_step
    from qvm.vehicle import forces
    from qvm.vehicle.model import force_model

    pr = pack_run_params(LAJQI2012.parameters.as_array())[0]
    laws = force_model(tire="liftoff")
    x = np.array([0.015, 0.015, 1.0, 1.0])
    h = 0.005

    def contact_after(tau):
        z_u = rk4_step(*x, tau, 0.0, 0.0, 0.0, pr, laws.damper_velocity, laws.damper_shape, laws.stops, True)[
            0
        ]
        return forces.contact_force(pr[F_STATIC], pr[K_T], 0.0, z_u)

    end = rk4_step(*x, h, 0.0, 0.0, 0.0, pr, laws.damper_velocity, laws.damper_shape, laws.stops, True)
    active = np.array([True, False, False])
    g = np.array([contact_after(0.0), 1.0, 1.0])
    first, ga, gb = find_first_event(active, g, *end, 0.0, pr, laws.damper_kinks, laws.stops)
    assert first == SWITCH_CONTACT and ga > 0 > gb
    b, g_b = locate_event(x, 0.0, h, first, ga, gb, 0.0, 0.0, pr, *laws[:3], laws.stops, True)
    root = scipy.optimize.brentq(contact_after, 0.0, h, xtol=1e-15)
    assert root <= b <= root + EVENT_XTOL * h + 1e-15
    assert g_b < 0 and contact_after(b) < 0
