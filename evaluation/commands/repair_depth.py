"""``limbtrack repair-depth IN.png --out OUT.png [--method paper|improved] [--roi x0,y0,x1,y1]``.

Reads a 16-bit single-channel depth PNG (0 = missing), repairs its missing pixels with
``preprocessing.repair_depth`` and writes a 16-bit PNG in the same units: the raw values are
kept, never rescaled. ``--method improved`` reads them as millimetres (its jump thresholds are
in mm). The input file is never written.

A frame whose background was removed (the person cut out and the rest set to 0, as in UTD-MHAD;
``preprocessing.depth_checks.removed_background``) keeps its removed background at 0: only the
holes inside the scene are repaired, unless ``--fill-background`` asks for the whole frame.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..cli_io import check_output_file, write_atomic


def parse_roi(text: str) -> tuple[int, int, int, int]:
    """``"x0,y0,x1,y1"`` -> (x0, y0, x1, y1) pixels; raises ``ValueError`` naming the format."""
    parts = text.split(",")
    try:
        values = tuple(int(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != 4:
        raise ValueError(
            f"--roi: {text!r} is not four integers 'x0,y0,x1,y1' (columns x0..x1-1, rows y0..y1-1), e.g. 150,50,350,400"
        )
    return values  # type: ignore[return-value]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``repair-depth`` parser (its options on first use, ``cli_io.CommandParser``)."""
    subparsers.add_parser(
        "repair-depth",
        help="fill the missing (zero) pixels of a 16-bit depth PNG",
        description="Repair the missing (zero) pixels of a 16-bit depth PNG and write a 16-bit PNG in the "
                    "same units. 'paper' is the variable-parameter pixel filter of the paper (eq. 16); "
                    "'improved' fills every hole, keeping shadow bands on the background. A removed "
                    "background (a frame with the person cut out) stays removed unless --fill-background.",
        arguments=add_arguments,
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``repair-depth``."""
    from limbtrack.preprocessing.depth_repair import METHODS

    parser.add_argument("input", type=Path, metavar="IN.png", help="16-bit single-channel depth PNG (read only)")
    parser.add_argument("--out", required=True, type=Path, metavar="OUT.png", help="repaired 16-bit PNG to write")
    parser.add_argument("--method", choices=METHODS, default="paper", help="repair method (default paper)")
    parser.add_argument("--roi", type=str, default=None, metavar="x0,y0,x1,y1",
                        help="region of interest in pixels (x1, y1 exclusive), e.g. the person's box")
    parser.add_argument("--fill-background", action="store_true",
                        help="repair a removed background too (by default a frame whose background was cut out "
                             "keeps it at 0)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Read, repair, write; prints the zero-pixel count (paper eq. 26) before and after."""
    import cv2
    import numpy as np

    from limbtrack.preprocessing.depth_checks import removed_background
    from limbtrack.preprocessing.depth_metrics import zero_count
    from limbtrack.preprocessing.depth_repair import repair_depth
    from limbtrack.sensors.loaders.depth_frames import read_png16

    out = check_output_file(args.out, inputs=[args.input], suffix=".png")
    roi = parse_roi(args.roi) if args.roi is not None else None
    depth = read_png16(args.input)
    repaired = repair_depth(depth, method=args.method, roi=roi)
    background = None if args.fill_background else removed_background(depth)
    note = ""
    if background is not None:
        repaired[background] = 0
        note = (f"; the removed background ({100 * background.mean():.0f} % of the frame, zero pixels joined to its "
                "border) was kept at 0 (--fill-background repairs it too)")

    def write(tmp: Path) -> None:
        if not cv2.imwrite(str(tmp), np.ascontiguousarray(repaired)):
            raise ValueError(f"--out: OpenCV could not write {out}")

    write_atomic(out, write)
    print(f"{args.input} -> {out} ({args.method}): zero pixels {zero_count(depth)} -> {zero_count(repaired)} "
          f"of {depth.size}{note}")
    return 0
