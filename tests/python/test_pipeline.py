"""A short simulate + estimate run from Python, without CSV files, checked against the CLI:
- `hexapose simulate` of the same scenario and seed writes the same arrays (CSV doubles are
  written in their shortest exact form, so they compare to 1e-12);
- `hexapose estimate` on those recorded files and the module's run_pipeline on its own
  arrays give the same error table and the same estimate.csv;
- `hexapose estimate --scenario` and Scenario.corrector_options() + run_pipeline give the
  same error table (the nominal machine model, flex included)."""
import re

import numpy as np
import pytest

import hexapose

POSE = ["x", "y", "z", "qw", "qx", "qy", "qz"]
LENGTHS = [f"l{k}" for k in range(1, 7)]
IMU = ["ax", "ay", "az", "wx", "wy", "wz"]


@pytest.fixture(scope="module")
def scenario_path(source_dir):
    return str(source_dir / "config/scenarios/hexapod-100mm.yaml")


@pytest.fixture(scope="module")
def scenario(scenario_path):
    return hexapose.Scenario.load(scenario_path)


@pytest.fixture(scope="module")
def run(scenario):
    return scenario.simulate()


@pytest.fixture(scope="module")
def cli_sim(cli, scenario_path, tmp_path_factory):
    out = tmp_path_factory.mktemp("sim")
    cli("simulate", "--scenario", scenario_path, "--out", out, "--all-files")
    return out


def read_columns(path, names):
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    header = lines[0].strip().split(",")
    rows = [line.strip().split(",") for line in lines[1:]]
    out = {}
    for name in names:
        c = header.index(name)
        out[name] = [r[c] for r in rows]
    return out


def read_array(path, names):
    cols = read_columns(path, names)
    return np.array([[float(v) for v in cols[n]] for n in names]).T


def parse_table(stdout):
    rows = {}
    for line in stdout.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 6 and re.match(r"^-?\d", cells[1]):
            rows[cells[0]] = [float(c) for c in cells[1:5]]
    return rows


def assert_table_matches(table, stdout):
    """The CLI prints two decimals (um, urad)."""
    expected = parse_table(stdout)
    assert [r["estimate"] for r in table] == list(expected), stdout
    for r in table:
        ours = np.array([r["position_rms"], r["position_max"], r["rotation_rms"], r["rotation_max"]]) * 1e6
        assert np.max(np.abs(ours - expected[r["estimate"]])) <= 0.0051, (r, expected[r["estimate"]])


def test_simulate_returns_the_bias_each_imu_sample_carried(scenario, run):
    bias = run["imu_bias"]
    assert bias.shape == run["imu"].shape
    assert np.all(np.isfinite(bias))
    # the MEMS file's constant biases are not zero, and its in-run Gauss-Markov states move them
    assert np.all(bias.std(axis=0) > 0.0)
    # what the sensor added beyond the exact signal is, on the record's mean, that bias: the rest
    # is white noise (about 4e-4 m/s^2, 3e-5 rad/s over the record) and the scale factor and
    # misalignment on the signal (3-6e-3 m/s^2 under gravity on this seed); the MEMS biases are
    # 1-2e-2 m/s^2 and 3-9e-4 rad/s, so a zero or a wrong bias fails
    residual = (run["imu"] - run["imu_exact"] - bias).mean(axis=0)
    assert np.all(np.abs(residual[:3]) < 8e-3), residual
    assert np.all(np.abs(residual[3:]) < 1e-4), residual
    other = scenario.simulate(seed=run["seed"] + 1)["imu_bias"]
    assert not np.array_equal(bias, other), "the in-run states are drawn per seed"


def test_simulate_matches_cli_files(scenario, run, cli_sim):
    n = run["t"].shape[0]
    assert scenario.kind == "hexapod" and scenario.sample_rate_hz == 1000.0 and n > 2000
    d = cli_sim / "run-01"
    for key, file, cols in [("truth", "truth.csv", POSE), ("truth_tcp", "tcp.csv", POSE),
                            ("commanded_lengths", "commanded.csv", LENGTHS), ("encoders", "encoders.csv", LENGTHS),
                            ("lengths", "lengths.csv", LENGTHS), ("imu", "imu.csv", IMU),
                            ("imu_exact", "imu-exact.csv", IMU)]:
        expected = read_array(d / file, cols)
        assert run[key].shape == expected.shape, key
        assert np.max(np.abs(run[key] - expected)) <= 1e-12, key
    np.testing.assert_array_equal(run["t"], read_array(d / "truth.csv", ["t"])[:, 0])
    t_zero, imu_zero = scenario.zero_input()
    expected = read_array(cli_sim / "zero-input.csv", ["t"] + IMU)
    assert np.max(np.abs(np.column_stack([t_zero, imu_zero]) - expected)) <= 1e-12
    # The commanded poses are the ones whose IK the plant was commanded with.
    assert np.max(np.abs(hexapose.ik(scenario.geometry, run["commanded"]) - run["commanded_lengths"])) < 1e-12
    assert run["commanded"][-1, 0] - run["commanded"][0, 0] == pytest.approx(0.1, abs=1e-9)
    # Deterministic for a seed; another seed changes the sensors, not the commanded motion.
    other = scenario.simulate(seed=run["seed"] + 1)
    assert np.any(other["imu"] != run["imu"])
    np.testing.assert_array_equal(other["commanded"], run["commanded"])


def test_estimate_matches_cli_on_recorded_files(scenario, run, cli, cli_sim, tmp_path):
    d = cli_sim / "run-01"
    out = cli("estimate", "--imu", d / "imu.csv", "--encoders", d / "encoders.csv", "--commanded",
              d / "commanded.csv", "--truth", d / "truth.csv", "--sensor", cli_sim / "sensor.yaml", "--geometry",
              cli_sim / "geometry.yaml", "--out", tmp_path)
    # The same estimate from Python. As the CLI does with recorded files: the rate from the
    # time column, the commanded poses from the commanded lengths by FK (home seed first).
    geometry = hexapose.Geometry.load(str(cli_sim / "geometry.yaml"))
    t = run["t"]
    rate = (t.shape[0] - 1) / (t[-1] - t[0])
    options = hexapose.CorrectorOptions.for_sensor(hexapose.Sensor.load(str(cli_sim / "sensor.yaml")), rate)
    commanded, statuses = hexapose.fk(geometry, run["commanded_lengths"])
    assert statuses.count("converged") == len(statuses)
    result = hexapose.run_pipeline(geometry, options, t, run["imu"], run["encoders"], commanded)
    assert result.ok, result.message
    assert result.fused.shape == (t.shape[0] - 1, 7) and result.strut_corrections.shape == (t.shape[0] - 1, 6)
    assert_table_matches(hexapose.error_table(geometry, result, run["truth"], commanded), out.stdout)

    written = read_columns(tmp_path / "estimate.csv", POSE + ["status"] + [f"dl{k}" for k in range(1, 7)])
    cli_pose = np.array([[float(v) for v in written[c]] for c in POSE]).T
    cli_dl = np.array([[float(v) for v in written[f"dl{k}"]] for k in range(1, 7)]).T
    assert np.max(np.abs(result.fused - cli_pose)) <= 1e-12
    assert np.max(np.abs(result.strut_corrections - cli_dl)) <= 1e-12
    assert result.statuses == written["status"]
    assert sum(result.status_counts.values()) == t.shape[0] - 1



def test_load_machine_takes_the_encoder_resolution_as_estimate_does(scenario, run, cli, cli_sim, source_dir,
                                                                     tmp_path):
    """A machine file that states `encoder_resolution` sets the strut sigma to resolution /
    sqrt(12) in Python as in `hexapose estimate --machine` on recorded files: same estimate."""
    machine = source_dir / "tests/fuzz/corpus/yaml_machine/machine-with-resolution.yaml"
    d = cli_sim / "run-01"
    out = cli("estimate", "--imu", d / "imu.csv", "--encoders", d / "encoders.csv", "--commanded",
              d / "commanded.csv", "--truth", d / "truth.csv", "--sensor", cli_sim / "sensor.yaml", "--geometry",
              cli_sim / "geometry.yaml", "--machine", machine, "--out", tmp_path)
    assert "strut sigma 2.89e-07 m" in out.stdout, out.stdout
    geometry = hexapose.Geometry.load(str(cli_sim / "geometry.yaml"))
    t = run["t"]
    options = hexapose.CorrectorOptions.for_sensor(hexapose.Sensor.load(str(cli_sim / "sensor.yaml")),
                                                   (t.shape[0] - 1) / (t[-1] - t[0]))
    assert options.strut_length_sigma == pytest.approx(20e-6)
    options.load_machine(str(machine))
    assert options.strut_length_sigma == pytest.approx(1e-6 / np.sqrt(12.0), rel=1e-12)
    commanded, _ = hexapose.fk(geometry, run["commanded_lengths"])
    result = hexapose.run_pipeline(geometry, options, t, run["imu"], run["encoders"], commanded)
    assert result.ok, result.message
    assert_table_matches(hexapose.error_table(geometry, result, run["truth"], commanded), out.stdout)
    written = read_columns(tmp_path / "estimate.csv", POSE)
    cli_pose = np.array([[float(v) for v in written[c]] for c in POSE]).T
    assert np.max(np.abs(result.fused - cli_pose)) <= 1e-12


def test_estimate_matches_cli_on_scenario(scenario, scenario_path, run, cli):
    out = cli("estimate", "--scenario", scenario_path)
    options = scenario.corrector_options()
    assert options.has_flex_model
    result = hexapose.run_pipeline(scenario.geometry, options, run["t"], run["imu"], run["encoders"],
                                   run["commanded"])
    assert result.ok, result.message
    table = hexapose.error_table(scenario.geometry, result, run["truth"], run["commanded"])
    assert_table_matches(table, out.stdout)




def test_navigation_grade_imu_with_a_machine_file_from_python_options_matches_cli(scenario, scenario_path,
                                                                                   source_dir, cli):
    """The navigation-grade IMU and a machine file, options built as for recorded data
    (for_sensor + load_machine + adapt_to_holding_gyro): what `hexapose estimate --machine`
    runs."""
    sensor_path = str(source_dir / "config/sensors/navigation-grade.yaml")
    machine = str(source_dir / "tests/fuzz/corpus/yaml_machine/machine-with-resolution.yaml")
    out = cli("estimate", "--scenario", scenario_path, "--sensor", sensor_path, "--machine", machine)
    nav = scenario.with_sensor(hexapose.Sensor.load(sensor_path))
    run = nav.simulate()
    options = hexapose.CorrectorOptions.for_sensor(hexapose.Sensor.load(sensor_path), nav.sample_rate_hz)
    options.load_machine(machine)
    assert options.adapt_to_holding_gyro(nav.geometry)
    result = hexapose.run_pipeline(nav.geometry, options, run["t"], run["imu"], run["encoders"], run["commanded"])
    assert result.ok, result.message
    assert_table_matches(hexapose.error_table(nav.geometry, result, run["truth"], run["commanded"]), out.stdout)


def test_corrector_options_match_cli_with_the_navigation_grade_imu(scenario, scenario_path, source_dir, cli):
    """With a quiet gyro `estimate` adapts its options (fusion::adaptToHoldingGyro): the
    Python options are the same derivation, so the tables agree with that IMU too."""
    sensor_path = str(source_dir / "config/sensors/navigation-grade.yaml")
    out = cli("estimate", "--scenario", scenario_path, "--sensor", sensor_path)
    nav = scenario.with_sensor(hexapose.Sensor.load(sensor_path))
    run = nav.simulate()
    result = hexapose.run_pipeline(nav.geometry, nav.corrector_options(), run["t"], run["imu"], run["encoders"],
                                   run["commanded"])
    assert result.ok, result.message
    assert_table_matches(hexapose.error_table(nav.geometry, result, run["truth"], run["commanded"]), out.stdout)


def test_pose_corrector_steps_as_the_pipeline(scenario, run):
    geometry = scenario.geometry
    options = scenario.corrector_options()
    k = 400  # the first 0.4 s: rest, then the start of the move
    t, imu, enc, cmd = run["t"][:k], run["imu"][:k], run["encoders"][:k], run["commanded"][:k]
    result = hexapose.run_pipeline(geometry, options, t, imu, enc, cmd)
    corrector = hexapose.PoseCorrector(geometry, options)
    assert corrector.reset(t[0], imu[0], enc[0], cmd[0]) == "ok"
    for i in range(1, k):
        out = corrector.step(t[i], imu[i], enc[i], tuple(cmd[i]))
        assert out["status"] == result.statuses[i - 1]
        np.testing.assert_array_equal(out["pose_fused"], result.fused[i - 1])
        np.testing.assert_array_equal(out["strut_corrections"], result.strut_corrections[i - 1])
    assert out["p_b_tcp"].shape == (3,) and out["xi_error"].shape == (6,)
    # The consider analysis changes the published covariance only, never the estimate.
    assert not options.consider_analysis  # off by default: nothing in the step's output reads it
    options.consider_analysis = True
    analysed = hexapose.run_pipeline(geometry, options, t, imu, enc, cmd)
    np.testing.assert_array_equal(analysed.fused, result.fused)
    np.testing.assert_array_equal(analysed.strut_corrections, result.strut_corrections)
    options.consider_analysis = False
    # A corrector that was never reset says so; bad options are refused.
    fresh = hexapose.PoseCorrector(geometry, options)
    assert fresh.step(t[1], imu[1], enc[1], cmd[1])["status"] == "not_initialised"
    bad = hexapose.CorrectorOptions()
    bad.strut_length_sigma = -1.0
    with pytest.raises(ValueError, match="CorrectorOptions"):
        hexapose.PoseCorrector(geometry, bad)
    with pytest.raises(ValueError, match="same number of rows"):
        hexapose.run_pipeline(geometry, options, t, imu[:-1], enc, cmd)


def short_record(geometry, rate, n=300):
    """n samples at home: a 40 Hz specific force along x (what a band limit bends) and readings
    wobbling by 0.3 um."""
    t = np.arange(n) / rate
    imu = np.zeros((n, 6))
    imu[:, 0] = 2.0 * np.sin(40.0 * t)
    imu[:, 2] = 9.81
    commanded = np.tile(geometry.home, (n, 1))
    encoders = hexapose.ik(geometry, commanded) + 3e-7 * np.sin(np.arange(n)[:, None] + 2.0 * np.arange(6))
    return t, imu, encoders, commanded


def test_band_limit_inverse_reaches_the_corrector(scenario):
    """The IMU band-limit inverse (`estimate --band-limit-inverse`) from Python: the FIR is the
    C++ derivation's (experiments::estimateCorrectorOptions, which Scenario.corrector_options and
    CorrectorOptions.for_estimate run), and it changes the corrector's output."""
    geometry, sensor, rate = scenario.geometry, scenario.sensor, scenario.sample_rate_hz
    c = hexapose.imu_band_limit_inverse(sensor, rate)
    assert c == scenario.corrector_options(band_limit_inverse=True).imu_band_limit_inverse
    assert c == hexapose.CorrectorOptions.for_estimate(geometry, sensor, rate,
                                                       band_limit_inverse=True).imu_band_limit_inverse
    on = hexapose.CorrectorOptions.for_sensor(sensor, rate, band_limit_inverse=True)
    assert on.imu_band_limit_inverse == c
    off = hexapose.CorrectorOptions.for_sensor(sensor, rate)
    assert not any(off.imu_band_limit_inverse) and not any(scenario.corrector_options().imu_band_limit_inverse)
    assert c != [1.0] + [0.0] * (len(c) - 1), "the scenario's sensor has a band limit"
    record = short_record(geometry, rate)
    fused_on = hexapose.run_pipeline(geometry, on, *record).fused
    fused_off = hexapose.run_pipeline(geometry, off, *record).fused
    assert np.max(np.abs(fused_on - fused_off)) > 0.0
    off.imu_band_limit_inverse = c  # the field itself reaches the corrector
    np.testing.assert_array_equal(hexapose.run_pipeline(geometry, off, *record).fused, fused_on)
    with pytest.raises(ValueError, match="rate_hz"):
        hexapose.imu_band_limit_inverse(sensor, 0.0)


def test_for_estimate_and_load_machine_with_a_geometry_are_estimates_derivation(scenario, source_dir):
    """CorrectorOptions.for_estimate (experiments::estimateCorrectorOptions) and load_machine with
    a geometry (fusion::deriveEncoderNoise) give what for_sensor + load_machine +
    adapt_to_holding_gyro gives (which test_navigation_grade_... checks against the CLI)."""
    sensor = hexapose.Sensor.load(str(source_dir / "config/sensors/navigation-grade.yaml"))
    machine = str(source_dir / "tests/fuzz/corpus/yaml_machine/machine-with-resolution.yaml")
    geometry, rate = scenario.geometry, scenario.sample_rate_hz
    composed = hexapose.CorrectorOptions.for_sensor(sensor, rate)
    composed.load_machine(machine)
    assert composed.adapt_to_holding_gyro(geometry)
    derived = hexapose.CorrectorOptions.for_sensor(sensor, rate)
    derived.load_machine(machine, geometry)
    estimated = hexapose.CorrectorOptions.for_estimate(geometry, sensor, rate, machine=machine)
    stepped = hexapose.CorrectorOptions.for_sensor(sensor, rate)
    stepped.load_machine(machine)
    stepped.strut_length_sigma = 1e-3  # derive_encoder_noise's automatic sigma replaces it
    stepped.derive_encoder_noise(geometry)
    record = short_record(geometry, rate)
    expected = hexapose.run_pipeline(geometry, composed, *record).fused
    for options in (derived, estimated, stepped):
        assert options.strut_length_sigma == composed.strut_length_sigma == pytest.approx(1e-6 / np.sqrt(12.0))
        np.testing.assert_array_equal(hexapose.run_pipeline(geometry, options, *record).fused, expected)
    given = hexapose.CorrectorOptions.for_estimate(geometry, sensor, rate, machine=machine, strut_length_sigma=2e-6)
    assert given.strut_length_sigma == 2e-6
    with pytest.raises(hexapose.InputError, match="missing.yaml"):
        hexapose.CorrectorOptions.for_estimate(geometry, sensor, rate, machine=str(source_dir / "missing.yaml"))
