"""Telling a file's kind by its content (its first bytes), not by its name.

Used where a text table is expected, so that a MATLAB file, an image or another binary file given
in its place is named for what it is, with the fix, instead of failing in a text decoder.
"""

from __future__ import annotations

from pathlib import Path

SIGNATURES = (
    (b"MATLAB 5.0 MAT-file", "a MATLAB .mat file (v5)"),
    (b"MATLAB 7.3 MAT-file", "a MATLAB .mat file (v7.3, HDF5)"),
    (b"\x89HDF\r\n\x1a\n", "an HDF5 file"),
    (b"\x89PNG\r\n\x1a\n", "a PNG image"),
    (b"\xff\xd8\xff", "a JPEG image"),
    (b"II*\x00", "a TIFF image"),
    (b"MM\x00*", "a TIFF image"),
    (b"PK\x03\x04", "a ZIP archive (e.g. an .xlsx workbook or .npz)"),
    (b"\x93NUMPY", "a NumPy .npy array"),
    (b"%PDF", "a PDF document"),
)
"""(leading bytes, what the file is), tested in this order."""

HEAD_BYTES = 4096
"""Bytes read from the start of a file to tell its kind."""


def binary_kind(path: str | Path) -> str | None:
    """What ``path`` is when it is not a text file ("a MATLAB .mat file (v5)", "a PNG image", ...,
    "a binary file" for unknown bytes with NULs), None for text. Reads the first ``HEAD_BYTES``."""
    with open(path, "rb") as f:
        head = f.read(HEAD_BYTES)
    for magic, kind in SIGNATURES:
        if head.startswith(magic):
            return kind
    if b"\x00" in head:
        return "a binary file"
    return None


def is_mat_file(kind: str | None) -> bool:
    """True when ``binary_kind`` found a MATLAB .mat file."""
    return kind is not None and kind.startswith("a MATLAB .mat file")


__all__ = ["SIGNATURES", "HEAD_BYTES", "binary_kind", "is_mat_file"]
