"""Numerical guards of the solver: a dt too coarse for the fastest mode, and diverged runs."""

from pathlib import Path

import numpy as np
import pytest

import qvm
from qvm.solve import SAMPLES_PER_PERIOD, check_time_step
from qvm.vehicle.parameters import LAJQI2012

ROAD = qvm.paper_road()


def _stiff_corner():
    lo, hi = LAJQI2012.bounds.T
    return np.array([hi[0], hi[1], hi[2], lo[3], lo[4]])  # k_s, c_d, k_t max; m_s, m_u min


def test_the_default_dt_resolves_every_corner_of_table3():
    check_time_step(_stiff_corner()[None, :], 1e-3)


def test_coarse_dt_is_refused_naming_the_stiffest_parameter_set():
    batch = np.vstack([LAJQI2012.parameters.as_array(), _stiff_corner()])
    with pytest.raises(
        ValueError,
        match=r"too coarse for parameter set 1 \(k_s=120000, c_d=8000, k_t=320000, m_s=200, m_u=30\)",
    ):
        qvm.simulate(batch, ROAD, 20, dt=0.005, duration=12.0)
    # the reference vehicle alone is slow enough for the same dt
    qvm.simulate(LAJQI2012, ROAD, 20, dt=0.005, duration=12.0)


def test_limit_is_samples_per_period_of_the_fastest_eigenvalue():
    p = _stiff_corner()[None, :]
    A, _ = qvm.state_matrices(p)
    fastest = np.abs(np.linalg.eigvals(A)).max()
    limit = 2 * np.pi / SAMPLES_PER_PERIOD / fastest
    check_time_step(p, 0.999 * limit)
    with pytest.raises(ValueError, match=r"samples per 2 pi / |lambda|"):
        check_time_step(p, 1.001 * limit)


def test_a_diverged_run_stops_with_its_parameters():
    # an absurd initial velocity overflows to inf in the states and metrics
    with pytest.raises(FloatingPointError, match=r"parameter set 0 \(k_s=55227, c_d=5230"):
        qvm.simulate(LAJQI2012, ROAD, 20, duration=1.0, initial_state=[0.0, 0.0, 1e300, -1e300])


def test_config_refuses_a_dt_too_coarse_for_a_corner_of_the_ranges(tmp_path):
    from qvm.study.config import ConfigError, load_config

    root = Path(__file__).resolve().parents[1]
    config = tmp_path / "c.yaml"
    config.write_text(
        f"study: x\nvehicle: {root / 'config/vehicles/lajqi2012.yaml'}\nsimulation: {{dt: 0.004, duration: 12.0}}\n"
    )
    with pytest.raises(
        ConfigError, match=r"c\.yaml: key 'simulation\.dt': dt = 0\.004 s is too coarse for parameter set"
    ):
        load_config(config)
