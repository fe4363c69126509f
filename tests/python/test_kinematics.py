"""IK and FK through the Python module against the `hexapose ik` / `hexapose fk` CLI on the
same 1,000 poses (the CLI writes every double in its shortest exact form, so the two are
compared to 1e-12), and FK(IK(pose)) == pose."""
import numpy as np
import pytest

import hexapose

N = 1000


def random_poses(geometry, n, rng):
    """Poses around home: +-60 mm, rotation vectors up to ~6 deg, unit quaternions."""
    home = geometry.home
    p = home[:3] + rng.uniform(-0.06, 0.06, size=(n, 3))
    phi = rng.uniform(-0.06, 0.06, size=(n, 3))
    angle = np.linalg.norm(phi, axis=1, keepdims=True)
    q = np.hstack([np.cos(angle / 2), np.sin(angle / 2) * phi / angle])
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return np.hstack([p, q])


def write_csv(path, header, t, rows):
    with open(path, "w") as f:
        f.write(",".join(header) + "\n")
        for ti, row in zip(t, rows):
            f.write(",".join(repr(float(v)) for v in (ti, *row)) + "\n")


def read_csv(path):
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    header = lines[0].strip().split(",")
    rows = [line.strip().split(",") for line in lines[1:]]
    return header, rows


@pytest.fixture(scope="module")
def geometry(source_dir):
    return hexapose.Geometry.load(str(source_dir / "config/hexapods/machine-tool.yaml"))


@pytest.fixture(scope="module")
def poses(geometry):
    return random_poses(geometry, N, np.random.default_rng(11))


def test_ik_matches_cli(geometry, poses, cli, source_dir, tmp_path):
    t = np.arange(N) * 1e-3
    write_csv(tmp_path / "poses.csv", ["t", "x", "y", "z", "qw", "qx", "qy", "qz"], t, poses)
    cli("ik", "--geometry", source_dir / "config/hexapods/machine-tool.yaml", "--poses", tmp_path / "poses.csv",
        "--out", tmp_path / "lengths.csv")
    header, rows = read_csv(tmp_path / "lengths.csv")
    cols = [header.index(f"l{k}") for k in range(1, 7)]
    expected = np.array([[float(r[c]) for c in cols] for r in rows])
    lengths = hexapose.ik(geometry, poses)
    assert lengths.shape == (N, 6)
    assert np.max(np.abs(lengths - expected)) <= 1e-12
    # A single pose gives a single row of lengths.
    np.testing.assert_array_equal(hexapose.ik(geometry, poses[5]), lengths[5])


def test_fk_matches_cli_and_inverts_ik(geometry, poses, cli, source_dir, tmp_path):
    lengths = hexapose.ik(geometry, poses)
    t = np.arange(N) * 1e-3
    write_csv(tmp_path / "lengths.csv", ["t"] + [f"l{k}" for k in range(1, 7)], t, lengths)
    cli("fk", "--geometry", source_dir / "config/hexapods/machine-tool.yaml", "--lengths", tmp_path / "lengths.csv",
        "--out", tmp_path / "poses.csv")
    header, rows = read_csv(tmp_path / "poses.csv")
    cols = [header.index(c) for c in ("x", "y", "z", "qw", "qx", "qy", "qz")]
    expected = np.array([[float(r[c]) for c in cols] for r in rows])
    expected_status = [r[header.index("status")] for r in rows]

    fk_poses, statuses = hexapose.fk(geometry, lengths)
    assert fk_poses.shape == (N, 7)
    assert statuses == expected_status
    assert statuses.count("converged") == N
    assert np.max(np.abs(fk_poses - expected)) <= 1e-12
    # FK(IK(pose)) == pose (quaternion sign: the module returns qw >= 0, as do the inputs).
    assert np.max(np.abs(fk_poses[:, :3] - poses[:, :3])) < 1e-9
    assert np.max(np.abs(fk_poses[:, 3:] - poses[:, 3:])) < 1e-9


def test_fk_seed_and_failed_rows(geometry, poses):
    lengths = hexapose.ik(geometry, poses[:3])
    # Seeded at the answer: Newton stops at once, the same pose comes back.
    p0, s0 = hexapose.fk(geometry, lengths[:1], seed=poses[0])
    assert s0 == ["converged"]
    assert np.max(np.abs(p0[0] - poses[0])) < 1e-12
    # A NaN row is reported, never filled with a made-up pose; the next row still converges.
    bad = lengths.copy()
    bad[1, 2] = np.nan
    p, s = hexapose.fk(geometry, bad)
    assert s == ["converged", "non_finite", "converged"]
    assert np.all(np.isnan(p[1]))
    assert np.max(np.abs(p[2] - poses[2])) < 1e-9
    # Lengths no pose reaches.
    p, s = hexapose.fk(geometry, np.full((1, 6), 5.0))
    assert s[0] != "converged" and np.all(np.isnan(p[0]))


def test_shape_and_quaternion_errors(geometry):
    with pytest.raises(ValueError, match=r"shape \(N, 7\)"):
        hexapose.ik(geometry, np.zeros((3, 6)))
    with pytest.raises(ValueError, match="row 0: quaternion norm"):
        hexapose.ik(geometry, np.array([[0, 0, 0.8, 2, 0, 0, 0]], dtype=float))
    with pytest.raises(ValueError, match=r"shape \(N, 6\)"):
        hexapose.fk(geometry, np.zeros((2, 7)))
    # One row in, one pose out.
    pose, status = hexapose.fk(geometry, hexapose.ik(geometry, geometry.home))
    assert pose.shape == (7,) and status == ["converged"]


def test_geometry_properties(geometry):
    assert hexapose.__version__.count(".") == 2
    assert geometry.name == "machine-tool-hexapod"
    assert geometry.base_joints.shape == (6, 3) and geometry.platform_joints.shape == (6, 3)
    np.testing.assert_allclose(geometry.home, [0, 0, 0.8, 1, 0, 0, 0])
    assert geometry.strut_min == 0.6 and geometry.strut_max == 1.1
    default = hexapose.Geometry.default()
    np.testing.assert_allclose(hexapose.ik(default, default.home), hexapose.ik(geometry, geometry.home), atol=1e-6)
