"""Movements of two segmentations of the same session matched by their overlap in time.

Used to compare an estimated track's movements with the truth's, and a perturbed track's with
the nominal one's. Two movements match when their common time is at least ``min_overlap`` of the
longer of the two (so a movement that swallows two neighbours matches at most one of them); the
matching is one-to-one, largest common time first.
"""

from __future__ import annotations

import numpy as np

MIN_OVERLAP = 0.5
"""Least common time, as a fraction of the longer movement, for two movements to match."""


def match_by_overlap(reference: np.ndarray, other: np.ndarray, min_overlap: float = MIN_OVERLAP
                     ) -> list[tuple[int, int]]:
    """Pairs (i, j) of matched intervals, ``reference`` (R, 2) and ``other`` (E, 2) (start, end) s,
    sorted by i."""
    ref = np.asarray(reference, dtype=float).reshape(-1, 2)
    est = np.asarray(other, dtype=float).reshape(-1, 2)
    if ref.size == 0 or est.size == 0:
        return []
    common = np.clip(np.minimum(ref[:, None, 1], est[None, :, 1]) - np.maximum(ref[:, None, 0], est[None, :, 0]), 0, None)
    longer = np.maximum((ref[:, 1] - ref[:, 0])[:, None], (est[:, 1] - est[:, 0])[None, :])
    ok = common >= min_overlap * np.maximum(longer, 1e-12)
    pairs: list[tuple[int, int]] = []
    used_i: set[int] = set()
    used_j: set[int] = set()
    for flat in np.argsort(-common, axis=None):
        i, j = divmod(int(flat), est.shape[0])
        if not ok[i, j]:
            continue
        if i in used_i or j in used_j:
            continue
        pairs.append((i, j))
        used_i.add(i)
        used_j.add(j)
    return sorted(pairs)


__all__ = ["MIN_OVERLAP", "match_by_overlap"]
