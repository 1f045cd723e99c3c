"""``limbtrack repair-depth``: 16-bit PNG in, same units out, the input never written, clear errors."""

import hashlib

import cv2
import numpy as np
import pytest

from limbtrack.evaluation.cli import main
from limbtrack.preprocessing import repair_depth


def write_png(path, image):
    assert cv2.imwrite(str(path), image)
    return path


def frame():
    d = np.full((40, 50), 2500, np.uint16)
    d[10:30, 20:30] = 1200
    d[5, 5] = d[20, 25] = d[35, 40] = 0
    d[10:30, 15:20] = 0  # a shadow band left of the box
    return d


def digest(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.mark.parametrize("method", ["paper", "improved"])
def test_round_trip_matches_the_library_and_leaves_the_input_alone(tmp_path, method, capsys):
    src = write_png(tmp_path / "in.png", frame())
    before = digest(src)
    out = tmp_path / "out.png"
    assert main(["repair-depth", str(src), "--out", str(out), "--method", method, "--roi", "10,5,40,35"]) == 0
    assert digest(src) == before
    written = cv2.imread(str(out), cv2.IMREAD_UNCHANGED)
    assert written.dtype == np.uint16 and written.shape == (40, 50)
    np.testing.assert_array_equal(written, repair_depth(frame(), method, roi=(10, 5, 40, 35)))
    assert f"zero pixels {np.count_nonzero(frame() == 0)} ->" in capsys.readouterr().out


def test_default_method_is_the_paper(tmp_path):
    src = write_png(tmp_path / "in.png", frame())
    out = tmp_path / "out.png"
    assert main(["repair-depth", str(src), "--out", str(out)]) == 0
    np.testing.assert_array_equal(cv2.imread(str(out), cv2.IMREAD_UNCHANGED), repair_depth(frame()))


@pytest.mark.parametrize("image, message", [
    (np.full((10, 10), 100, np.uint8), "8-bit|uint8"),
    (np.full((10, 10, 3), 100, np.uint16), "channel"),
])
def test_non_16_bit_single_channel_png_fails_clearly(tmp_path, capsys, image, message):
    src = write_png(tmp_path / "in.png", image)
    assert main(["repair-depth", str(src), "--out", str(tmp_path / "out.png")]) == 2
    err = capsys.readouterr().err
    assert "error" in err and any(m in err for m in message.split("|"))
    assert not (tmp_path / "out.png").exists()


@pytest.mark.parametrize("extra, out_name, message", [
    (["--roi", "1,2,3"], "o.png", "four integers"),
    (["--roi", "0,0,60,10"], "o.png", "not inside"),
    ([], "in.png", "is the input"),
    ([], "o.tif", ".png"),
])
def test_bad_arguments(tmp_path, capsys, extra, out_name, message):
    src = write_png(tmp_path / "in.png", frame())
    before = digest(src)
    assert main(["repair-depth", str(src), "--out", str(tmp_path / out_name), *extra]) == 2
    assert message in capsys.readouterr().err
    assert digest(src) == before


def test_missing_input_and_all_zero_frame(tmp_path, capsys):
    assert main(["repair-depth", str(tmp_path / "nope.png"), "--out", str(tmp_path / "o.png")]) == 2
    assert "nope.png" in capsys.readouterr().err
    src = write_png(tmp_path / "zero.png", np.zeros((8, 8), np.uint16))
    assert main(["repair-depth", str(src), "--out", str(tmp_path / "o.png")]) == 2
    assert "every pixel is 0" in capsys.readouterr().err


def test_a_truncated_png_is_called_truncated_in_one_line(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    src = write_png(tmp_path / "in.png", frame())
    cut = tmp_path / "cut.png"
    cut.write_bytes(src.read_bytes()[:-20])
    result = subprocess.run([str(Path(sys.executable).with_name("limbtrack")), "repair-depth", str(cut), "--out",
                             str(tmp_path / "o.png")], capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    # one line: found before libpng is asked (it would print its own "libpng error" line)
    assert result.stderr.strip().splitlines() == [
        f"limbtrack repair-depth: error: {cut}: the PNG is truncated and cannot be decoded (its data stop before "
        f"the closing IEND chunk, after {cut.stat().st_size} bytes); copy it again from its source"]
