"""CSV conventions: the kind is told by the columns; bad files fail with the problem named."""

from pathlib import Path

import numpy as np
import pytest

from limbtrack.sensors import ImuRecording, JointStream, Trajectory, read_csv, write_csv


def test_round_trip_each_kind(tmp_path):
    t = np.arange(5) / 100
    imu = ImuRecording(t, np.tile([0, 0, 9.81], (5, 1)), np.full((5, 3), 0.1))
    traj = Trajectory(t, np.c_[t, t, t])
    joints = JointStream(t, np.full((5, 1, 3), 2.5), ["WristRight"], np.array([[2], [1], [0], [2], [2]]))
    for obj, kind in ((imu, ImuRecording), (traj, Trajectory), (joints, JointStream)):
        path = write_csv(obj, tmp_path / f"{kind.__name__}.csv")
        back = read_csv(path)
        assert type(back) is kind
        np.testing.assert_allclose(back.t, t, rtol=0, atol=1e-12)  # written with 9 significant digits
    assert not list(tmp_path.glob("*.part"))  # the temporary file was renamed away


def test_trajectory_header_is_t_x_y_z(tmp_path):
    path = write_csv(Trajectory(np.array([0.0, 1.0]), np.zeros((2, 3))), tmp_path / "a.csv")
    assert path.read_text().splitlines()[0] == "t,x,y,z"


def test_bad_files(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such file"):
        read_csv(tmp_path / "missing.csv")
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    with pytest.raises(ValueError, match="the file is empty"):
        read_csv(empty)
    truncated = tmp_path / "truncated.csv"
    truncated.write_text("t,x,y,z\n0.0,1,2,3\n0.1,1,2")
    with pytest.raises(ValueError, match="truncated"):
        read_csv(truncated)
    unsorted = tmp_path / "unsorted.csv"
    unsorted.write_text("t,x,y,z\n0.1,1,2,3\n0.0,1,2,3\n")
    with pytest.raises(ValueError, match="unsorted.csv: t: timestamps are not sorted"):
        read_csv(unsorted)
    in_g = tmp_path / "in_g.csv"
    in_g.write_text("t,ax,ay,az,gx,gy,gz\n0,0,0,1,0,0,0\n0.01,0,0,1,0,0,0\n")
    with pytest.raises(ValueError, match="in g, not m/s²"):
        read_csv(in_g)


NOT_NUMBERS = {
    "a unit in an IMU cell": ("t,ax,ay,az,gx,gy,gz\n0,0,0,9.8,0,0,0\n0.01,0,2 m/s2,9.8,0,0,0\n",
                              r"text.csv: line 3, column 'ay' holds '2 m/s2', not a number"),
    "a decimal comma in a joint cell": ("t,joint,x,y,z,state\n0,WristRight,0.1,0.2,1.5,2\n0.03,WristRight,0.1,0.2,\"1,5\",2\n",
                                        r"text.csv: line 3, column 'z' holds '1,5', not a number"),
}


@pytest.mark.parametrize("case", list(NOT_NUMBERS))
def test_a_value_that_is_not_a_number_is_named(tmp_path, case):
    content, message = NOT_NUMBERS[case]
    path = tmp_path / "text.csv"
    path.write_text(content)
    with pytest.raises(ValueError, match=message):
        read_csv(path)


def test_reading_never_writes_the_input(tmp_path):
    path = write_csv(Trajectory(np.array([0.0, 1.0]), np.ones((2, 3))), tmp_path / "a.csv")
    before = (path.read_bytes(), path.stat().st_mtime_ns)
    read_csv(path)
    assert (path.read_bytes(), path.stat().st_mtime_ns) == before


def test_a_failed_write_leaves_no_part_file(tmp_path, monkeypatch):
    import pandas as pd

    def fail(self, path, **kwargs):
        Path(path).write_text("half")
        raise KeyboardInterrupt

    monkeypatch.setattr(pd.DataFrame, "to_csv", fail)
    with pytest.raises(KeyboardInterrupt):
        write_csv(Trajectory(np.array([0.0, 1.0]), np.ones((2, 3))), tmp_path / "a.csv")
    assert list(tmp_path.iterdir()) == []
