"""Bad input files raise a Python exception whose message names the file and the key."""
import pytest

import hexapose

GOOD = """name: test-hexapod
base_joints:
  - [0.492404, -0.086824, 0.0]
  - [0.492404, 0.086824, 0.0]
  - [-0.171010, 0.469846, 0.0]
  - [-0.321394, 0.383022, 0.0]
  - [-0.321394, -0.383022, 0.0]
  - [-0.171010, -0.469846, 0.0]
platform_joints:
  - [0.229813, -0.192836, 0.0]
  - [0.229813, 0.192836, 0.0]
  - [0.052094, 0.295442, 0.0]
  - [-0.281908, 0.102606, 0.0]
  - [-0.281908, -0.102606, 0.0]
  - [0.052094, -0.295442, 0.0]
strut_length: {min: 0.60, max: 1.10}
home_pose: {position: [0.0, 0.0, 0.80], rpy_deg: [0, 0, 0]}
"""


def test_good_geometry_loads(tmp_path):
    path = tmp_path / "good.yaml"
    path.write_text(GOOD)
    assert hexapose.Geometry.load(str(path)).name == "test-hexapod"


def test_input_error_is_a_value_error():
    assert issubclass(hexapose.InputError, ValueError)


@pytest.mark.parametrize(
    "old, new, key",
    [
        ("strut_length: {min: 0.60, max: 1.10}", "strut_length: {min: 0.60, max: fast}", "max"),
        ("strut_length: {min: 0.60, max: 1.10}", "strut_length: {min: 0.60, max: 1.10, mid: 0.8}", "mid"),
        ("home_pose: {position: [0.0, 0.0, 0.80], rpy_deg: [0, 0, 0]}", "", "home_pose"),
    ],
    ids=["not-a-number", "unknown-key", "missing-key"],
)
def test_bad_geometry_names_file_and_key(tmp_path, old, new, key):
    path = tmp_path / "bad-geometry.yaml"
    assert old in GOOD
    path.write_text(GOOD.replace(old, new))
    with pytest.raises(hexapose.InputError) as info:
        hexapose.Geometry.load(str(path))
    message = str(info.value)
    assert str(path) in message
    assert key in message


def test_missing_file_names_it(tmp_path):
    path = tmp_path / "no-such-geometry.yaml"
    with pytest.raises(ValueError, match="no-such-geometry.yaml"):
        hexapose.Geometry.load(str(path))


def test_bad_scenario_names_file_and_key(tmp_path, source_dir):
    text = (source_dir / "config/scenarios/hexapod-100mm.yaml").read_text()
    assert "sample_rate_hz" in text
    path = tmp_path / "bad-scenario.yaml"
    text = text.replace("../", str(source_dir / "config") + "/")  # the files it names, from the copy
    path.write_text(text.replace("sample_rate_hz", "sample_rate_hzz"))
    with pytest.raises(hexapose.InputError) as info:
        hexapose.Scenario.load(str(path))
    assert str(path) in str(info.value) and "sample_rate_hzz" in str(info.value)


def test_strut_bed_scenario_is_not_simulated_as_a_hexapod(source_dir):
    path = str(source_dir / "config/scenarios/strut-100mm.yaml")
    scenario = hexapose.Scenario.load(path)
    assert scenario.kind == "strut-test-bed"
    with pytest.raises(hexapose.InputError, match=r"strut-100mm.yaml: key 'kind'"):
        scenario.simulate()
