"""``limbtrack repair-depth IN.png --out OUT.png [--method paper|improved] [--roi x0,y0,x1,y1]``.

Reads a 16-bit single-channel depth PNG (0 = missing), repairs its missing pixels with
``preprocessing.repair_depth`` and writes a 16-bit PNG in the same units: the raw values are
kept, never rescaled. ``--method improved`` reads them as millimetres (its jump thresholds are
in mm). The input file is never written.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import cv2
import numpy as np

from limbtrack.preprocessing.depth_metrics import zero_count
from limbtrack.preprocessing.depth_repair import METHODS, repair_depth
from limbtrack.sensors.loaders.depth_frames import read_png16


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
    """Add the ``repair-depth`` parser."""
    parser = subparsers.add_parser(
        "repair-depth",
        help="fill the missing (zero) pixels of a 16-bit depth PNG",
        description="Repair the missing (zero) pixels of a 16-bit depth PNG and write a 16-bit PNG in the "
                    "same units. 'paper' is the variable-parameter pixel filter of the paper (eq. 16); "
                    "'improved' fills every hole, keeping shadow bands on the background.",
    )
    parser.add_argument("input", type=Path, metavar="IN.png", help="16-bit single-channel depth PNG (read only)")
    parser.add_argument("--out", required=True, type=Path, metavar="OUT.png", help="repaired 16-bit PNG to write")
    parser.add_argument("--method", choices=METHODS, default="paper", help="repair method (default paper)")
    parser.add_argument("--roi", type=str, default=None, metavar="x0,y0,x1,y1",
                        help="region of interest in pixels (x1, y1 exclusive), e.g. the person's box")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Read, repair, write; prints the zero-pixel count (paper eq. 26) before and after."""
    if args.out.suffix.lower() != ".png":
        raise ValueError(f"--out: {args.out} must end in .png (the output is a 16-bit PNG)")
    if args.input.exists() and args.out.exists() and args.out.resolve() == args.input.resolve():
        raise ValueError(f"--out: {args.out} is the input file; choose another path (the input is never written)")
    roi = parse_roi(args.roi) if args.roi is not None else None
    depth = read_png16(args.input)
    repaired = repair_depth(depth, method=args.method, roi=roi)
    if args.out.parent != Path("") and not args.out.parent.exists():
        raise FileNotFoundError(f"--out: folder {args.out.parent} does not exist; create it first")
    if not cv2.imwrite(str(args.out), np.ascontiguousarray(repaired)):
        raise ValueError(f"--out: OpenCV could not write {args.out}")
    print(f"{args.input} -> {args.out} ({args.method}): zero pixels {zero_count(depth)} -> {zero_count(repaired)} "
          f"of {depth.size}")
    return 0
