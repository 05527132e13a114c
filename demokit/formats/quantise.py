"""Truecolour → 256-colour palette: median cut refined by a few k-means steps (numpy, deterministic).

Works on the distinct colours of the image weighted by how often they occur, so a
256×256 texture quantises in well under a second. An image with at most ``colours``
distinct colours keeps them exactly.
"""

from __future__ import annotations

import numpy as np

_CHUNK = 4096


def quantise(rgb: np.ndarray, colours: int = 256, refine: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """(indices (H, W) uint8, palette (256, 3) uint8) for an (H, W, 3) uint8 image.

    Palette entries past the colours used are black.
    """
    if rgb.ndim != 3 or rgb.shape[2] != 3:
        raise ValueError(f"expected an (H, W, 3) image, got shape {rgb.shape}")
    if not 1 <= colours <= 256:
        raise ValueError(f"colours must be 1..256, got {colours}")
    flat = rgb.reshape(-1, 3)
    unique, inverse, counts = np.unique(flat, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.reshape(-1)
    if len(unique) <= colours:
        centres = unique.astype(np.float64)
        labels = np.arange(len(unique))
    else:
        centres = median_cut(unique, counts, colours)
        labels = nearest(unique.astype(np.float64), centres)
        for _ in range(refine):
            centres = _means(unique, counts, labels, centres)
            labels = nearest(unique.astype(np.float64), centres)
    palette = np.zeros((256, 3), np.uint8)
    palette[: len(centres)] = np.clip(np.rint(centres), 0, 255).astype(np.uint8)
    # Palette rounding can move a colour's nearest entry; map through the stored palette.
    labels = nearest(unique.astype(np.float64), palette[: len(centres)].astype(np.float64))
    return labels[inverse].astype(np.uint8).reshape(rgb.shape[:2]), palette


def median_cut(colours: np.ndarray, counts: np.ndarray, n: int) -> np.ndarray:
    """Split the colour box with the widest channel at its weighted median until there are ``n``."""
    boxes = [np.arange(len(colours))]
    spans = [_span(colours, boxes[0])]
    while len(boxes) < n:
        widest = int(np.argmax([s.max() for s in spans]))
        if spans[widest].max() == 0:
            break
        box, span = boxes.pop(widest), spans.pop(widest)
        order = box[np.argsort(colours[box, int(np.argmax(span))], kind="stable")]
        cumulative = np.cumsum(counts[order])
        cut = min(max(int(np.searchsorted(cumulative, cumulative[-1] / 2.0)), 1), len(order) - 1)
        halves = [order[:cut], order[cut:]]
        boxes[widest:widest] = halves
        spans[widest:widest] = [_span(colours, h) for h in halves]
    return np.array([np.average(colours[b], axis=0, weights=counts[b]) for b in boxes])


def _span(colours: np.ndarray, box: np.ndarray) -> np.ndarray:
    return np.ptp(colours[box].astype(np.int64), axis=0)


def nearest(points: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """Index of the nearest centre (squared RGB distance) for each point, in chunks."""
    out = np.empty(len(points), np.int64)
    c = centres.astype(np.float32)
    cc = (c * c).sum(axis=1)
    for start in range(0, len(points), _CHUNK):
        p = points[start : start + _CHUNK].astype(np.float32)
        d = cc[None, :] - 2.0 * (p @ c.T)
        out[start : start + len(p)] = np.argmin(d, axis=1)
    return out


def _means(colours: np.ndarray, counts: np.ndarray, labels: np.ndarray, old: np.ndarray) -> np.ndarray:
    """Weighted mean colour of each cluster; a cluster that lost every colour keeps its centre."""
    k = len(old)
    weight = np.bincount(labels, weights=counts, minlength=k)
    sums = np.stack([np.bincount(labels, weights=counts * colours[:, c], minlength=k) for c in range(3)], axis=1)
    return np.where(weight[:, None] > 0, sums / np.maximum(weight, 1e-12)[:, None], old)
