"""qvm.road: the paper's bump road (Table 2), sampled profiles, road files, ISO 8608 roads."""

import re

import numpy as np
import pytest
import scipy.integrate
import scipy.signal

import qvm
from qvm.road import (
    ISO8608_BAND,
    ISO8608_CLASSES,
    KMH,
    PAPER_ROAD_LENGTH,
    Bump,
    CosineBumps,
    ISO8608Road,
    ISO8608Spectrum,
    RoadError,
    SampledProfile,
    SineInTime,
    paper_road,
)
from qvm.vehicle.parameters import LAJQI2012

SPEEDS = (10, 20, 40)  # [km/h]
# Table 2 of the paper: start/end times of bump 1 and bump 2, and the end of the road [s]
TABLE2_TIMES = {
    10: (4.00, 4.50, 8.50, 9.00, 10.00),
    20: (2.00, 2.25, 4.25, 4.50, 5.00),
    40: (1.00, 1.125, 2.125, 2.25, 2.50),
}
TABLE2_ATOL = 0.01  # Table 2 rounds the times to 0.01 s (0.005 s for 40 km/h) [s]


def _nonzero_segments(timepts, z):
    """(first, last) time of each run of consecutive non-zero samples."""
    on = np.concatenate([[False], z != 0, [False]])
    edges = np.flatnonzero(np.diff(on.astype(int)))
    return [(timepts[a], timepts[b - 1]) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def test_paper_road_is_table2():
    road = paper_road()
    assert road.bumps == (Bump(11.11, 1.39, 0.05), Bump(23.61, 1.39, 0.10))
    assert road.length == PAPER_ROAD_LENGTH == 27.78


@pytest.mark.parametrize("speed", SPEEDS, ids=[f"{s} km/h" for s in SPEEDS])
def test_breakpoints_are_table2_times(speed):
    edges = paper_road().breakpoints(speed)
    np.testing.assert_allclose(edges, TABLE2_TIMES[speed][:4], atol=TABLE2_ATOL, rtol=0)
    # and exactly the edges in space divided by the speed
    np.testing.assert_allclose(edges, np.array([11.11, 12.50, 23.61, 25.00]) / (speed / 3.6), rtol=1e-14)


@pytest.mark.parametrize("speed", SPEEDS, ids=[f"{s} km/h" for s in SPEEDS])
def test_breakpoints_stop_at_t_end(speed):
    t_end = TABLE2_TIMES[speed][2] - 0.05  # before bump 2 starts
    np.testing.assert_allclose(paper_road().breakpoints(speed, t_end), paper_road().breakpoints(speed)[:2])


@pytest.mark.parametrize("speed", SPEEDS, ids=[f"{s} km/h" for s in SPEEDS])
def test_traverse_time_is_table2(speed):
    assert paper_road().traverse_time(speed) == pytest.approx(TABLE2_TIMES[speed][4], abs=TABLE2_ATOL)


@pytest.mark.parametrize("speed", SPEEDS, ids=[f"{s} km/h" for s in SPEEDS])
def test_sampled_bumps_start_and_end_at_table2_times(speed):
    dt = 1e-3
    t = np.arange(12001) * dt
    z = paper_road().elevation(t, speed)
    segments = _nonzero_segments(t, z)
    assert len(segments) == 2
    found = [edge for segment in segments for edge in segment]
    np.testing.assert_allclose(found, TABLE2_TIMES[speed][:4], atol=TABLE2_ATOL + dt, rtol=0)


@pytest.mark.parametrize("speed", SPEEDS, ids=[f"{s} km/h" for s in SPEEDS])
def test_bump_shape_is_the_cosine_of_eq15(speed, truth, table2_bumps):
    t = np.linspace(0, 12, 48001)
    z = paper_road().elevation(t, speed)
    np.testing.assert_allclose(z, truth.bump_road(table2_bumps, speed, t), rtol=1e-13, atol=1e-16)
    assert z.min() == 0.0
    assert 0.0999 < z.max() <= 0.10


@pytest.mark.parametrize("speed", SPEEDS, ids=[f"{s} km/h" for s in SPEEDS])
@pytest.mark.parametrize(("start", "height"), [(11.11, 0.05), (23.61, 0.10)], ids=["bump 1", "bump 2"])
def test_peak_height_at_the_bump_middle(speed, start, height):
    v = speed * KMH
    t_mid = (start + 1.39 / 2) / v
    road = paper_road()
    assert road.elevation([t_mid], speed)[0] == pytest.approx(height, rel=1e-12)
    # and nowhere higher on that bump
    t = np.linspace(start / v, (start + 1.39) / v, 10001)
    assert road.elevation(t, speed).max() == pytest.approx(height, rel=1e-12)


def test_height_is_zero_off_the_bumps():
    x = np.concatenate(
        [
            np.linspace(0, 11.11, 1001, endpoint=False)[1:],
            np.linspace(12.5, 23.61, 1001)[1:-1],
            np.linspace(25.0, 40, 1001)[1:],
        ]
    )
    np.testing.assert_array_equal(paper_road().height_at(x), 0.0)


def test_bumps_are_continuous_at_their_edges():
    road = paper_road()
    for start in (11.11, 23.61):
        for edge in (start, start + 1.39):
            assert abs(road.height_at(edge)) < 1e-15
            assert abs(road.height_at(edge + 1e-7)) < 1e-12 and abs(road.height_at(edge - 1e-7)) < 1e-12


def test_cosine_bumps_accept_mappings_and_sort():
    road = CosineBumps([{"start": 5.0, "length": 1.0, "height": -0.02}, (1.0, 2.0, 0.03)])
    assert road.bumps == (Bump(1.0, 2.0, 0.03), Bump(5.0, 1.0, -0.02))
    assert road.length == 6.0
    assert road.height_at(5.5) == pytest.approx(-0.02)


BAD_BUMPS = {
    "overlap": ([(1.0, 2.0, 0.1), (2.5, 1.0, 0.1)], "overlap"),
    "zero length": ([(1.0, 0.0, 0.1)], r"road.bumps\[0\].length must be > 0"),
    "negative start": ([(-1.0, 1.0, 0.1)], r"road.bumps\[0\].start must be >= 0"),
    "nan height": ([(1.0, 1.0, float("nan"))], r"road.bumps\[0\].height must be a finite number"),
    "unknown key": ([{"start": 1.0, "length": 1.0, "height": 0.1, "width": 2}], r"road.bumps\[0\].*width"),
    "missing key": ([{"start": 1.0, "length": 1.0}], r"road.bumps\[0\].*missing \['height'\]"),
}


@pytest.mark.parametrize(("bumps", "match"), list(BAD_BUMPS.values()), ids=list(BAD_BUMPS))
def test_bad_bumps_are_refused(bumps, match):
    with pytest.raises(RoadError, match=match):
        CosineBumps(bumps)


def test_road_length_shorter_than_bumps_is_refused():
    with pytest.raises(RoadError, match="shorter than the end of the last bump"):
        CosineBumps([(1.0, 2.0, 0.1)], length=2.5)


@pytest.mark.parametrize("speed", [0, -10, float("nan"), None], ids=["zero", "negative", "nan", "none"])
def test_space_road_needs_a_positive_speed(speed):
    with pytest.raises(RoadError, match="speed"):
        paper_road().elevation([0.0, 1.0], speed)


def test_sine_in_time():
    t = np.linspace(0, 20, 2001)
    np.testing.assert_allclose(SineInTime().elevation(t), 0.1 * np.sin(2 * t), rtol=0, atol=1e-16)
    np.testing.assert_allclose(
        SineInTime(0.02, 5.0).elevation(t, 40), 0.02 * np.sin(5 * t), rtol=0, atol=1e-16
    )
    assert SineInTime().breakpoints().size == 0
    with pytest.raises(RoadError, match="'omega' must be positive"):
        SineInTime(0.1, 0.0)


def test_sampled_profile_interpolates_linearly_and_holds_the_ends():
    road = SampledProfile([0.0, 1.0, 3.0], [0.0, 0.2, -0.2])
    v = 3.6  # km/h, 1 m/s: time equals distance
    t = np.array([0.0, 0.5, 1.0, 2.0, 2.5, 3.0, 10.0])
    np.testing.assert_allclose(road.elevation(t, v), [0.0, 0.1, 0.2, 0.0, -0.1, -0.2, -0.2], atol=1e-15)
    np.testing.assert_allclose(road.breakpoints(v), [1.0, 3.0], rtol=1e-15)
    np.testing.assert_allclose(road.breakpoints(v, t_end=2.0), [1.0], rtol=1e-15)
    assert road.traverse_time(v) == pytest.approx(3.0)


def test_road_file_round_trip(data_dir):
    road = SampledProfile.from_csv(data_dir / "step_road.csv")
    np.testing.assert_array_equal(road.distance, [0.0, 1.0, 1.01, 100.0])
    np.testing.assert_array_equal(road.height, [0.0, 0.0, 0.05, 0.05])


BAD_CSV = {
    "wrong header": ("x,z\n0,0\n1,0\n", ["header must be 'distance,height'", "'x,z'"]),
    "non-numeric row": ("distance,height\n0,0\n1,high\n", ["row 3 is not numeric", "1,high"]),
    "three fields": ("distance,height\n0,0,0\n1,0\n", ["row 2 has 3 fields"]),
    "non-monotonic distance": (
        "distance,height\n0,0\n2,0\n1,0\n",
        ["'distance' must be strictly increasing", "sample 2 (1.0 m)"],
    ),
    "repeated distance": ("distance,height\n0,0\n1,0\n1,0.1\n", ["'distance' must be strictly increasing"]),
    "single row": ("distance,height\n0,0\n", ["at least 2 samples", "got 1"]),
    "header only": ("distance,height\n", ["no samples"]),
    "empty file": ("", ["empty road file"]),
    "nan height": ("distance,height\n0,0\n1,nan\n", ["'height' must be finite", "sample 1"]),
    "inf distance": ("distance,height\n0,0\ninf,0\n", ["'distance' must be finite", "sample 1"]),
}


@pytest.mark.parametrize(("text", "parts"), list(BAD_CSV.values()), ids=list(BAD_CSV))
def test_bad_road_file_is_refused_naming_file_and_rule(tmp_path, message_with, text, parts):
    path = tmp_path / "road.csv"
    path.write_text(text)
    with pytest.raises(RoadError, match=message_with(path, *parts)):
        SampledProfile.from_csv(path)


def test_missing_road_file(tmp_path, message_with):
    path = tmp_path / "missing.csv"
    with pytest.raises(RoadError, match=message_with(path, "road file not found")):
        SampledProfile.from_csv(path)


def test_road_error_is_a_value_error():
    assert issubclass(RoadError, ValueError)


def test_road_file_message_shows_the_bad_value_as_a_plain_number(tmp_path):
    path = tmp_path / "road.csv"
    path.write_text("distance,height\n0,0\n1,nan\n")
    with pytest.raises(RoadError, match=r"sample 1 is nan$"):
        SampledProfile.from_csv(path)


# --- measured profiles: start offset, irregular spacing, the ASTM E1926 moving average ------


def test_profile_not_starting_at_zero_is_refused_unless_an_offset_is_allowed(tmp_path, message_with):
    path = tmp_path / "road.csv"
    path.write_text("distance,height\n12.5,0\n13.5,0.1\n14.5,0\n")
    with pytest.raises(RoadError, match=message_with(path, "'distance' must start at 0 m", "12.5 m")):
        SampledProfile.from_csv(path)
    road = SampledProfile.from_csv(path, allow_offset=True)
    np.testing.assert_array_equal(road.distance, [0.0, 1.0, 2.0])
    assert road.offset == 12.5 and road.length == 2.0


def test_irregular_spacing_is_resampled_by_linear_interpolation():
    road = SampledProfile([0.0, 0.1, 0.3, 0.4, 1.0], [0.0, 0.01, 0.03, 0.04, 0.1])
    assert road.spacing is None
    uniform = road.resampled(0.05)
    assert uniform.spacing == pytest.approx(0.05)
    np.testing.assert_allclose(uniform.height, 0.1 * uniform.distance, atol=1e-15)  # the line z = 0.1 x
    assert road.resampled().spacing == pytest.approx(1 / 7)  # the median interval 0.15 m, 7 in 1 m


def test_moving_average_window_and_place():
    """k = round(0.25 m / dx) samples; on a straight line the average sits on the line at the window centre."""
    dx = 0.05
    x = np.arange(201) * dx
    road = SampledProfile(x, 0.02 * x + 0.1)
    smooth = road.moving_average()
    k = 5
    assert smooth.distance.size == x.size - k + 1
    assert smooth.offset == pytest.approx((k - 1) * dx / 2)
    np.testing.assert_allclose(smooth.height, 0.02 * (smooth.distance + smooth.offset) + 0.1, rtol=1e-13)


@pytest.mark.parametrize("wavelength", [0.5, 1.0, 2.0], ids=["0.5 m", "1 m", "2 m"])
def test_moving_average_gain_on_a_sine(wavelength):
    """A k-point average of a sampled sine scales it by sin(k theta / 2) / (k sin(theta / 2))."""
    dx = 0.01
    x = np.arange(int(40 / dx) + 1) * dx
    smooth = SampledProfile(x, np.sin(2 * np.pi * x / wavelength)).moving_average()
    theta = 2 * np.pi * dx / wavelength
    k = 25
    gain = np.sin(k * theta / 2) / (k * np.sin(theta / 2))
    expected = gain * np.sin(2 * np.pi * (smooth.distance + smooth.offset) / wavelength)
    np.testing.assert_allclose(smooth.height, expected, rtol=0, atol=1e-12)


def test_csv_moving_average_option(tmp_path):
    path = tmp_path / "road.csv"
    x = np.arange(11) * 0.125
    path.write_text("distance,height\n" + "".join(f"{a},{b}\n" for a, b in zip(x, x**2, strict=True)))
    smooth = SampledProfile.from_csv(path, moving_average=True)
    np.testing.assert_allclose(smooth.height, 0.5 * (x[:-1] ** 2 + x[1:] ** 2), rtol=1e-14)  # k = 2


# --- ISO 8608 random roads --------------------------------------------------------------------

ROAD_LENGTH = 4000.0  # [m], the length of the CLI example
N0 = 0.1  # ISO 8608 reference spatial frequency [cycles/m]
# ISO 8608 Table 1: class limits of G_d(n0) [1e-6 m^3]; the class value is their geometric mean
CLASS_LIMITS = {"A": (8, 32), "B": (32, 128), "C": (128, 512), "D": (512, 2048), "H": (131072, 524288)}


@pytest.fixture(scope="module")
def class_c_road():
    return ISO8608Road("C", length=ROAD_LENGTH, seed=7)


@pytest.mark.parametrize("letter", list(CLASS_LIMITS), ids=list(CLASS_LIMITS))
def test_class_letter_means_the_geometric_mean_of_its_limits(letter):
    lower, upper = CLASS_LIMITS[letter]
    expected = np.sqrt(lower * upper) * 1e-6
    assert ISO8608_CLASSES[letter] == pytest.approx(expected, rel=1e-12)
    assert ISO8608Spectrum.of(letter.lower()).gd_n0 == pytest.approx(expected, rel=1e-12)
    assert ISO8608Spectrum.of(letter).psd(N0) == pytest.approx(expected, rel=1e-12)


def test_an_explicit_gd_n0_is_accepted():
    assert ISO8608Spectrum.of(3e-4).gd_n0 == 3e-4
    assert ISO8608Spectrum.of("3e-4").gd_n0 == 3e-4


def test_variance_over_the_road_is_the_band_integral(class_c_road):
    """Deterministic amplitudes: over the whole road the variance is the integral, no sampling error."""
    lo, hi = ISO8608_BAND
    closed_form = 256e-6 * N0**2 * (1 / lo - 1 / hi)  # w = 2
    assert class_c_road.spectrum.variance() == pytest.approx(closed_form, rel=1e-12)
    x = np.arange(int(ROAD_LENGTH / 0.01)) * 0.01
    z = class_c_road.height_at(x)
    # the 0.01 m grid is not the FFT grid: linear interpolation between grid points (0.0055 m
    # apart) lowers the variance by ~(pi dx n)^2 / 3 of the highest harmonics, far below 0.1 %
    assert z.var() == pytest.approx(closed_form, rel=1e-3)
    assert abs(z.mean()) < 1e-7 * z.std()  # no DC harmonic: zero up to rounding over 4e5 samples


def test_variance_over_half_the_road_within_its_statistical_error(class_c_road):
    """Over a window W the variance scatters: rel. std sqrt(int G^2 dn / (W (int G dn)^2)) (Gaussian)."""
    window = ROAD_LENGTH / 2
    z = class_c_road.height_at(np.arange(0.0, window, 0.02))
    n = np.geomspace(*ISO8608_BAND, 20001)
    g = class_c_road.spectrum.psd(n)
    rel_std = np.sqrt(scipy.integrate.trapezoid(g**2, n) / window) / class_c_road.spectrum.variance()
    assert abs(z.var() / class_c_road.spectrum.variance() - 1) < 3 * rel_std


@pytest.mark.parametrize("waviness", [1.0, 2.0, 3.0], ids=["w=1", "w=2", "w=3"])
def test_band_power_closed_form_is_the_integral_of_the_psd(waviness):
    spectrum = ISO8608Spectrum(1e-4, waviness)
    numeric = scipy.integrate.quad(spectrum.psd, *ISO8608_BAND, limit=200, epsrel=1e-12)[0]
    assert spectrum.variance() == pytest.approx(numeric, rel=1e-9)
    road = ISO8608Road(1e-4, waviness=waviness, length=500.0, seed=1)
    heights = road.height_at(np.arange(0.0, 500.0, 0.005))  # whole road; interpolation < 0.1 %
    assert heights.var() == pytest.approx(numeric, rel=1e-3)


def test_welch_psd_is_the_target_within_20_percent(class_c_road):
    dx = 0.05  # [m], 7 samples per shortest wavelength of the band
    z = class_c_road.height_at(np.arange(0.0, ROAD_LENGTH, dx))
    n, psd = scipy.signal.welch(z, fs=1 / dx, nperseg=2048)  # one-sided, 102 m segments
    inside = (n >= 0.05) & (n <= 1.0)
    ratio = psd[inside] / class_c_road.spectrum.psd(n[inside])
    assert inside.sum() > 90
    np.testing.assert_array_less(np.abs(ratio - 1), 0.20)


def test_same_seed_same_road_other_seed_other_road(class_c_road):
    x = np.linspace(0, ROAD_LENGTH, 10001)
    again = ISO8608Road("C", length=ROAD_LENGTH, seed=7)
    np.testing.assert_array_equal(again.height_at(x), class_c_road.height_at(x))  # same computation
    other = ISO8608Road("C", length=ROAD_LENGTH, seed=8)
    assert np.corrcoef(other.height_at(x), class_c_road.height_at(x))[0, 1] < 0.2


def test_the_road_is_a_function_of_distance(class_c_road):
    x = np.linspace(0, 1000, 5001)
    at_20 = class_c_road.elevation(x / (20 * KMH), 20)
    at_90 = class_c_road.elevation(x / (90 * KMH), 90)
    # x / v * v differs from x by ~1e-16 x (1e-13 m at 1 km), times slopes below 1: 1e-12 m bounds it
    np.testing.assert_allclose(at_20, at_90, rtol=0, atol=1e-12)
    assert class_c_road.traverse_time(72) == pytest.approx(ROAD_LENGTH / 20)
    assert class_c_road.breakpoints(72).size == 0  # smooth


def test_the_solver_takes_an_iso8608_road(class_c_road):
    result = qvm.simulate(LAJQI2012, class_c_road, 72, duration=2.0)
    np.testing.assert_allclose(result.road, class_c_road.height_at(20.0 * result.timepts), rtol=0, atol=1e-15)
    assert np.all(np.isfinite(result.states))


BAD_ISO8608 = {
    "unknown class": ({"level": "J"}, ["'class' must be an ISO 8608 class letter A, B", "'J'"]),
    "zero gd": ({"level": 0.0}, ["'gd_n0' must be positive"]),
    "negative gd": ({"level": -1e-4}, ["'gd_n0' must be positive"]),
    "zero waviness": ({"waviness": 0.0}, ["'waviness' must be positive"]),
    "waviness above 5": ({"waviness": 5.5}, ["'waviness' must lie in (0, 5]", "5.5"]),
    "band decreasing": ({"band": (2.83, 0.011)}, ["'band' edges must increase", "[2.83, 0.011]"]),
    "band zero": ({"band": (0.0, 2.83)}, ["'band' must be positive"]),
    "float seed": ({"seed": 1.5}, ["'seed' must be a non-negative integer", "1.5"]),
    "bool seed": ({"seed": True}, ["'seed' must be a non-negative integer"]),
    "negative seed": ({"seed": -1}, ["'seed' must be a non-negative integer"]),
    "zero length": ({"length": 0.0}, ["'length' must be positive"]),
    "negative length": ({"length": -10.0}, ["'length' must be positive"]),
    "too short": ({"length": 0.2}, ["holds no harmonic"]),
}


@pytest.mark.parametrize(("change", "parts"), list(BAD_ISO8608.values()), ids=list(BAD_ISO8608))
def test_bad_iso8608_road_is_refused_naming_key_and_rule(change, parts):
    arguments = {"level": "C", "length": 100.0, "seed": 1, "where": "roads.rough"} | change
    level = arguments.pop("level")
    with pytest.raises(RoadError) as error:
        ISO8608Road(level, **arguments)
    message = str(error.value)
    assert message.startswith("roads.rough: ")
    for part in parts:
        assert part in message


# --- the road of a study config (qvm.road.road_from_config) -------------------------------------


def _cli_road(*argv):
    """The road ``qvm simulate`` builds from its flags."""
    from qvm.cli import roads
    from qvm.cli.main import build_parser

    return roads.road_from_args(build_parser().parse_args(["simulate", *argv]), "simulate")


def test_a_config_road_is_the_cli_road_of_the_same_spec():
    from qvm.road import road_from_config

    x = np.linspace(0, 600, 7001)
    config = road_from_config(
        {"type": "iso8608", "class": "C", "length": 600, "seed": 7, "waviness": 2.5, "band": [0.02, 2.0]}
    )
    cli = _cli_road("--road", "iso8608:C", "--road-length", "600", "--seed", "7", "--waviness", "2.5",
                    "--band", "0.02", "2.0")  # fmt: skip
    # one constructor, one seed: the same phases, the same heights
    np.testing.assert_array_equal(config.height_at(x), cli.height_at(x))
    by_gd = road_from_config({"type": "iso8608", "gd_n0": 256e-6, "length": 600, "seed": 7})
    np.testing.assert_array_equal(by_gd.height_at(x), _cli_road("--road", "iso8608:2.56e-4", "--road-length",
                                  "600", "--seed", "7").height_at(x))  # fmt: skip
    # and the spectrum is the class's: the variance over the road is G_d(n0) n0^2 (1/n_lo - 1/n_hi)
    # for w = 2 (ISO 8608 Table 1: class C, 256e-6 m^3), to the harmonics' discretisation
    variance = 256e-6 * 0.1**2 * (1 / 0.011 - 1 / 2.83)
    assert np.var(by_gd.height_at(np.linspace(0, 600, 600_001)[:-1])) == pytest.approx(variance, rel=2e-3)


def test_a_config_profile_is_the_cli_profile():
    from qvm.road import road_from_config

    config = road_from_config({"type": "csv", "path": "tests/data/step_road.csv", "moving_average": True})
    cli = _cli_road("--road", "tests/data/step_road.csv", "--moving-average")
    np.testing.assert_array_equal(config.distance, cli.distance)
    np.testing.assert_array_equal(config.height, cli.height)


def test_the_bumps_of_a_config_are_the_paper_road():
    from qvm.road import road_from_config

    road = road_from_config({"length": 27.78, "bumps": [{"start": s, "length": n, "height": h}
                                                         for s, n, h in PAPER_BUMPS_TABLE2]})  # fmt: skip
    assert road.bumps == paper_road().bumps and road.length == paper_road().length
    # a road of another type drops the bumps and length it inherits from config/config.yaml
    iso = road_from_config({"type": "iso8608", "class": "B", "length": 300, "seed": 1, "bumps": []})
    assert iso.length == 300 and iso.spectrum.gd_n0 == ISO8608_CLASSES["B"] == 64e-6


PAPER_BUMPS_TABLE2 = ((11.11, 1.39, 0.05), (23.61, 1.39, 0.10))


@pytest.mark.parametrize(
    ("road", "message"),
    [
        ({"seed": 3}, "type bumps (the default) reads length, bumps; 'seed' belongs to type iso8608"),
        (
            {"type": "iso8608", "class": "C", "length": 500, "seed": 1, "path": "x.csv"},
            "'path' belongs to type csv",
        ),
        ({"type": "iso8608", "length": 500, "seed": 1}, "exactly one of 'class'"),
        ({"type": "iso8608", "class": "C", "seed": 1}, "needs 'length'"),
        (
            {"type": "iso8608", "class": "C", "length": 500, "seed": -1},
            "'seed' must be a non-negative integer",
        ),
        (
            {"type": "iso8608", "class": "C", "length": 500, "seed": 1, "waviness": 6},
            "'waviness' must lie in (0, 5]",
        ),
        (
            {"type": "iso8608", "class": "C", "length": 500, "seed": 1, "band": [2, 1]},
            "'band' edges must increase",
        ),
        ({"type": "csv"}, "type csv needs 'path'"),
        ({"type": "csv", "path": "tests/data/step_road.csv", "sha256": "0" * 64}, "the profile changed"),
        ({"type": "tarmac"}, "'type' must be one of bumps, iso8608, csv"),
    ],
)
def test_a_bad_config_road_is_refused_naming_where(road, message):
    from qvm.road import road_from_config

    with pytest.raises(RoadError, match=re.escape(message)) as caught:
        road_from_config(road, where="study.yaml: key 'road'")
    assert str(caught.value).startswith("study.yaml: key 'road'")


def test_driven_past_end():
    from qvm.road import driven_past_end, road_from_config

    iso = road_from_config({"type": "iso8608", "class": "C", "length": 100, "seed": 1})
    assert driven_past_end(iso, 30, 12) == 0.0  # 100 m exactly: 30 km/h x 12 s
    assert driven_past_end(iso, 36, 12) == pytest.approx(20.0)  # 120 m
    assert driven_past_end(paper_road(), 300, 12) == 0.0  # the bumps are flat beyond their end
