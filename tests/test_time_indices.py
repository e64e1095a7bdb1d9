"""Time-resolved and aggregated Sobol indices (qvm.sensitivity.series) on a model with known
time-dependent indices, against qvm.sensitivity.sobol.sobol_indices per time column, and the stage that
reads the stored series block by block (qvm.stages.sensitivity)."""

import numpy as np
import pandas as pd
import pytest

from qvm.sensitivity.series import SeriesIndices, series_sobol_indices
from qvm.sensitivity.sobol import sobol_design, sobol_indices
from qvm.stages import sensitivity as sensitivity_stages
from qvm.store import write_table

PROBLEM = {"num_vars": 3, "names": ["x1", "x2", "x3"], "bounds": [[0, 1], [0, 2], [-1, 1]]}
VARIANCES = np.array([1, 4, 4]) / 12  # of uniform inputs: (b - a)^2 / 12
N = 1024
R = 200


def weights(t):
    """w_i(t) of Y(t) = sum_i w_i(t) X_i, shape (T, 3); zero for the first five times (at rest)."""
    w = np.stack([np.sin(2 * np.pi * t) ** 2, np.ones_like(t), np.exp(-3 * t)], axis=1)
    w[:5] = 0.0
    return w


@pytest.fixture(scope="module")
def linear_model():
    """Y(t) = sum_i w_i(t) X_i with independent uniform X_i. Then S1_i(t) = ST_i(t) =
    w_i(t)^2 Var X_i / sum_j w_j(t)^2 Var X_j, and the aggregate over the window is
    sum_t w_i(t)^2 Var X_i / sum_t sum_j w_j(t)^2 Var X_j."""
    t = np.linspace(0, 1, 150)
    X = sobol_design(PROBLEM, N, second_order=True, seed=3)
    w = weights(t)
    partial = w**2 * VARIANCES
    return {
        "t": t,
        "Y": X @ w.T,
        "truth": partial[5:] / partial[5:].sum(axis=1, keepdims=True),
        "aggregate": partial.sum(axis=0) / partial.sum(),
    }


def test_per_time_indices_equal_the_known_ones(linear_model):
    per_time, _ = series_sobol_indices(PROBLEM, linear_model["Y"], num_resamples=R, seed=5)
    truth = linear_model["truth"]
    # each estimate within 1.5 of its 95 % half-widths (about 3 sigma) or 1e-3 (the
    # estimators are nearly exact on an additive model: for ST the error is O(1e-7), for S1 O(1e-4))
    for key in ("S1", "ST"):
        error = np.abs(per_time[key][5:] - truth)
        assert np.all(error <= np.maximum(1.5 * per_time[f"{key}_conf"][5:], 1e-3)), key
    assert np.isnan(per_time["S1"][:5]).all() and np.isnan(per_time["ST_conf"][:5]).all()


def test_aggregate_equals_the_hand_derived_value(linear_model):
    _, aggregated = series_sobol_indices(PROBLEM, linear_model["Y"], num_resamples=R, seed=5)
    for key in ("S1", "ST"):
        error = np.abs(aggregated[key].to_numpy() - linear_model["aggregate"])
        assert np.all(error <= aggregated[f"{key}_conf"].to_numpy()), (key, error)


@pytest.mark.parametrize("k", [5, 40, 149], ids=lambda k: f"t{k}")
def test_each_time_equals_sobol_indices_on_its_column(linear_model, k):
    # the same estimator, the same resamples (same seed); the sums run in another order
    # (vectorised over columns), so equal to 1e-12, far above that rounding's ~N eps = 2e-13
    per_time, _ = series_sobol_indices(PROBLEM, linear_model["Y"], num_resamples=R, seed=5)
    column, _ = sobol_indices(PROBLEM, linear_model["Y"][:, k], num_resamples=R, seed=5)
    for key in ("S1", "S1_conf", "ST", "ST_conf"):
        np.testing.assert_allclose(per_time[key][k], column[key], rtol=0, atol=1e-12)


def test_blocks_give_what_the_whole_series_gives(linear_model):
    Y = linear_model["Y"]
    whole, aggregated = series_sobol_indices(PROBLEM, Y, num_resamples=R, seed=5)
    indices = SeriesIndices(PROBLEM, Y.shape[0], num_resamples=R, seed=5)
    parts = [indices.add(Y[:, lo : lo + 37]) for lo in range(0, Y.shape[1], 37)]
    for key in whole:
        np.testing.assert_allclose(np.concatenate([p[key] for p in parts]), whole[key], rtol=1e-12)
    pd.testing.assert_frame_equal(indices.aggregated(), aggregated, rtol=1e-12)


def test_aggregate_of_a_constant_output_is_nan():
    indices = SeriesIndices(PROBLEM, 8 * 8, num_resamples=10, seed=5)
    indices.add(np.zeros((64, 3)))
    assert indices.aggregated()[["S1", "ST", "S1_conf"]].isna().all().all()


def test_stage_reads_the_series_by_blocks(tmp_path, linear_model):
    # the stored layout: long rows (sample, t, channel), parts split by sample, float32
    Y = linear_model["Y"].astype(np.float32)
    t = linear_model["t"]
    n = Y.shape[0]
    folder = tmp_path / "speed_kmh=20" / "tire=linear"
    half = n // 2
    paths = []
    for k, rows in enumerate((slice(0, half), slice(half, n))):
        ids = np.arange(n)[rows]
        frame = {"sample": np.repeat(ids, t.size), "t": np.tile(t, ids.size), "a_s": Y[rows].reshape(-1)}
        paths.append(write_table(frame, folder / f"part-{k:04d}.parquet"))
    grid = sensitivity_stages._time_grid(sensitivity_stages.ds.dataset([str(p) for p in paths]))
    np.testing.assert_array_equal(grid, t)
    dataset = sensitivity_stages.ds.dataset([str(p) for p in paths])
    block = sensitivity_stages.read_series_block(dataset, ["a_s"], n, grid, 10, 50)
    np.testing.assert_array_equal(block["a_s"], Y[:, 10:50])
    with pytest.raises(ValueError, match="expected"):
        sensitivity_stages.read_series_block(dataset, ["a_s"], n + 8, grid, 0, 5)


def test_core_times_are_the_fewest_carrying_the_share_largest_first():
    from qvm.stages.sensitivity import core_times

    variance = np.array([1.0, 4.0, 0.0, 3.0, 2.0])  # sum 10: 90 % needs 4 + 3 + 2 = 9
    np.testing.assert_array_equal(core_times(variance, 0.9), [False, True, False, True, True])
    np.testing.assert_array_equal(core_times(variance, 0.5), [False, True, False, True, False])
    assert not core_times(np.zeros(4)).any()


def test_grouped_time_indices_equal_salib_per_time_column(linear_model):
    # with groups, every time column's indices are SALib's group indices (sobol.analyze with groups,
    # the same resamples): x1 and x3 together, x2 alone
    from SALib.analyze import sobol as salib_sobol

    problem = {**PROBLEM, "groups": ["g13", "x2", "g13"]}
    X = sobol_design(problem, 256, second_order=True, seed=3)
    Y = X @ weights(linear_model["t"]).T
    per_time, aggregated = series_sobol_indices(problem, Y, num_resamples=50, seed=5)
    assert list(aggregated["parameter"]) == ["g13", "x2"]
    for k in (20, 90):
        ref = salib_sobol.analyze(problem, Y[:, k], num_resamples=50, seed=5, calc_second_order=True)
        for key in ("S1", "ST", "S1_conf", "ST_conf"):
            np.testing.assert_allclose(per_time[key][k], ref[key], rtol=0, atol=1e-12, err_msg=key)


def test_time_convergence_flags_wide_intervals_and_sizes_n():
    from qvm.report.summary import time_convergence

    aggregated = pd.DataFrame(
        {
            "speed_kmh": [20.0] * 4,
            "tire": ["linear"] * 4,
            "channel": ["a_s", "a_s", "travel", "travel"],
            "parameter": ["k_s", "c_d", "k_s", "c_d"],
            "ST_conf": [0.02, 0.03, 0.01, 0.02],
            "ST_t_conf_max": [0.04, 0.10, 0.03, 0.045],
            "core_fraction": [0.3, 0.3, 0.4, 0.4],
        }
    )
    rows = time_convergence(aggregated, 1024).set_index("channel")
    assert rows.loc["a_s", "status"] == "not converged" and rows.loc["travel", "status"] == ""
    assert rows.loc["a_s", "time_width"] == 0.10 and rows.loc["a_s", "aggregated_width"] == 0.03
    # 1024 (1.35 x 0.10 / 0.05)^2 = 7465 -> 8192; 1024 (1.35 x 0.045 / 0.05)^2 = 1512 -> 2048
    assert rows.loc["a_s", "n_base"] == 8192 and rows.loc["travel", "n_base"] == 2048


def _chunk_parts(folder, Y, t, channels, runs_per_part, row_group_rows=None, order=None):
    """Parts laid out as the Sobol chunks write them: each run's time points together, in time
    order, runs by sample; ``row_group_rows`` splits a part's row groups (and so its record
    batches) across runs, ``order`` stores the runs in another order."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    folder.mkdir(parents=True, exist_ok=True)
    order = np.arange(Y.shape[0]) if order is None else order
    paths = []
    for k, lo in enumerate(range(0, len(order), runs_per_part)):
        ids = order[lo : lo + runs_per_part]
        columns = {"sample": np.repeat(ids, t.size), "t": np.tile(t, ids.size)}
        columns.update({c: Y[ids].astype(np.float32).reshape(-1) + i for i, c in enumerate(channels)})
        path = folder / f"part-{k:04d}.parquet"
        pq.write_table(pa.table(columns), path, row_group_size=row_group_rows or len(columns["t"]))
        paths.append(str(path))
    return paths


@pytest.mark.parametrize("row_group_rows", [None, 1000, 60], ids=["whole-runs", "split-runs", "tiny-groups"])
@pytest.mark.parametrize("shuffled", [False, True], ids=["by-sample", "shuffled"])
def test_read_places_every_channel_of_every_run(tmp_path, linear_model, row_group_rows, shuffled):
    # truth: the array written; record batches that end inside a run (1000 rows, 150 per run) or
    # hold less than a run (60 rows: a run spans three), and runs stored out of order, give it
    Y, t = linear_model["Y"], linear_model["t"]
    order = np.random.default_rng(4).permutation(Y.shape[0]) if shuffled else None
    paths = _chunk_parts(tmp_path, Y, t, ["a_s", "travel"], 3000, row_group_rows, order)
    dataset = sensitivity_stages.ds.dataset(paths)
    block = sensitivity_stages.read_series_block(dataset, ["a_s", "travel"], Y.shape[0], t, 7, 120)
    assert block["a_s"].dtype == np.float32
    np.testing.assert_array_equal(block["a_s"], Y[:, 7:120].astype(np.float32))
    np.testing.assert_array_equal(block["travel"], Y[:, 7:120].astype(np.float32) + 1)


def test_read_refuses_a_layout_other_than_the_chunks(tmp_path, linear_model):
    import pyarrow as pa
    import pyarrow.parquet as pq

    Y, t = linear_model["Y"][:64], linear_model["t"]
    n = Y.shape[0]
    read = sensitivity_stages.read_series_block

    def dataset(columns, name):
        path = tmp_path / name / "part-0000.parquet"
        path.parent.mkdir()
        pq.write_table(pa.table(columns), path)
        return sensitivity_stages.ds.dataset([str(path)])

    by_time = {"sample": np.tile(np.arange(n), t.size), "t": np.repeat(t, n), "a_s": Y.T.reshape(-1)}
    with pytest.raises(ValueError, match="part-0000.parquet: a run's rows are not stored together"):
        read(dataset(by_time, "by_time"), ["a_s"], n, t, 0, t.size)
    runs = {"sample": np.repeat(np.arange(n), t.size), "t": np.tile(t, n), "a_s": Y.reshape(-1)}
    off = {**runs, "t": runs["t"] + np.where(np.arange(runs["t"].size) == 3 * t.size + 5, 1e-9, 0.0)}
    with pytest.raises(ValueError, match="off the grid of the first run"):
        read(dataset(off, "off"), ["a_s"], n, t, 0, t.size)
    short = {k: v[:-1] for k, v in runs.items()}
    with pytest.raises(ValueError, match=r"last run \(sample 63\) has 149 stored time points; expected 150"):
        read(dataset(short, "short"), ["a_s"], n, t, 0, t.size)
    twice = {**runs, "sample": np.repeat(np.r_[np.arange(n - 1), 0], t.size)}
    with pytest.raises(ValueError, match=r"64 stored runs \(63 distinct\).*expected 64, each once"):
        read(dataset(twice, "twice"), ["a_s"], n, t, 0, t.size)
    with pytest.raises(ValueError, match="outside the design's 32 runs"):
        read(dataset(runs, "more"), ["a_s"], 32, t, 0, t.size)
    with pytest.raises(ValueError, match=r"no channel \['f_tire'\]"):
        read(dataset(runs, "channel"), ["f_tire"], n, t, 0, t.size)


def test_float32_output_gives_the_indices_of_its_float64_values(linear_model):
    # the stored series are float32, which add takes as they are and converts (exactly) a few
    # time points at a time: the indices of the same values held in float64
    Y32 = linear_model["Y"].astype(np.float32)
    single = SeriesIndices(PROBLEM, Y32.shape[0], num_resamples=R, seed=5)
    double = SeriesIndices(PROBLEM, Y32.shape[0], num_resamples=R, seed=5)
    per_single, per_double = single.add(Y32), double.add(Y32.astype(float))
    for key in per_double:
        np.testing.assert_array_equal(per_single[key], per_double[key])
    pd.testing.assert_frame_equal(single.aggregated(), double.aggregated())


def test_stage_equals_salib_per_time_column(tmp_path, monkeypatch):
    # the whole stage on the vehicle file's problem: parts as the chunks write them (row groups
    # ending inside runs), read in several passes (a small SERIES_BLOCK_BYTES) of several
    # products each; each time column's indices are SALib's analyze of that column
    from SALib.analyze import sobol as salib_sobol

    from qvm.sensitivity.sobol import sobol_problem
    from qvm.study.layout import speed_label
    from qvm.vehicle.parameters import load_vehicle

    vehicle = "config/vehicles/lajqi2012.yaml"
    problem = sobol_problem(load_vehicle(vehicle))
    X = sobol_design(problem, 64, second_order=True, seed=3)
    X = X / np.asarray(problem["bounds"])[:, 1]
    t = np.linspace(0, 2, 41)
    w = np.stack([np.sin(np.pi * t), t, np.exp(-t), np.cos(t) ** 2, 0.1 + 0 * t], axis=1)
    w[:4] = 0.0  # at rest: no indices
    ramp = np.where(np.arange(t.size) < 4, 0.0, t)
    Y = X @ w.T + 0.3 * (X[:, :1] * X[:, 1:2]) * ramp  # an interaction: ST > S1 for the first two
    sobol = {
        "n_base": 64,
        "second_order": True,
        "bootstrap": 40,
        "bootstrap_seed": 5,
        "confidence": 0.95,
        "time_channels": ["a_s", "travel"],
    }
    folder = tmp_path / "sobol/timeseries" / f"speed_kmh={speed_label(20.0)}" / "tire=linear"
    paths = _chunk_parts(folder, Y, t, sobol["time_channels"], 500, row_group_rows=1000)
    monkeypatch.setattr(sensitivity_stages, "SERIES_BLOCK_BYTES", 16 * 8 * Y.shape[0])  # 16 points a pass
    monkeypatch.setattr("qvm.sensitivity.series._TIME_BLOCK", 5)
    out = [tmp_path / f"{name}.parquet" for name in ("time", "aggregated", "variance")]
    sensitivity_stages.analyze_sobol_series(vehicle, paths, sobol, [20.0], ["linear"], *out)
    per_time = pd.read_parquet(out[0])
    names = list(problem["names"])
    for channel, shift in (("a_s", 0), ("travel", 1)):
        Yc = (Y.astype(np.float32) + shift).astype(float)  # as stored
        rows = per_time[per_time["channel"] == channel]
        assert rows[rows["t"] < t[4]][["S1", "ST_conf"]].isna().all().all()
        for k in (4, 15, 16, 33, 40):  # pass and product boundaries among them
            ref = salib_sobol.analyze(problem, Yc[:, k], num_resamples=40, seed=5, calc_second_order=True)
            at = rows[rows["t"] == t[k]].set_index("parameter").loc[names]
            for key in ("S1", "ST", "S1_conf", "ST_conf"):
                np.testing.assert_allclose(
                    at[key], ref[key], rtol=0, atol=1e-12, err_msg=f"{channel} {k} {key}"
                )
    aggregated = pd.read_parquet(out[1])
    _, whole = series_sobol_indices(problem, Y.astype(np.float32), num_resamples=40, seed=5)
    got = aggregated[aggregated["channel"] == "a_s"].reset_index(drop=True)
    pd.testing.assert_frame_equal(got[whole.columns], whole, rtol=1e-12)
