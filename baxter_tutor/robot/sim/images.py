"""Saving rendered frames: one PNG, or a strip (grid) of frames in one PNG."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np


def _check(image: np.ndarray) -> np.ndarray:
    arr = np.asarray(image)
    if arr.ndim != 3 or arr.shape[2] != 3 or arr.dtype != np.uint8:
        raise ValueError(f"expected an RGB uint8 image (h, w, 3), got {arr.shape} {arr.dtype}")
    return arr


def save_png(path: str | Path, image: np.ndarray) -> Path:
    """Write ``image`` (shape ``(h, w, 3)``, uint8) as a PNG; parent folders are created."""
    from PIL import Image

    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(_check(image)).save(out, format="PNG", optimize=True)
    return out


def strip(
    images: Sequence[np.ndarray], columns: int | None = None, gap: int = 4, fill: int = 255
) -> np.ndarray:
    """Frames of equal size tiled row by row, ``columns`` per row (default: all in one row).

    Returns shape ``(rows*h + (rows-1)*gap, columns*w + (columns-1)*gap, 3)`` uint8.
    """
    frames = [_check(im) for im in images]
    if not frames:
        raise ValueError("no frames to put in a strip")
    h, w, _ = frames[0].shape
    if any(f.shape != frames[0].shape for f in frames):
        raise ValueError("all frames of a strip must have the same size")
    cols = len(frames) if columns is None else max(1, min(int(columns), len(frames)))
    rows = -(-len(frames) // cols)
    out = np.full((rows * h + (rows - 1) * gap, cols * w + (cols - 1) * gap, 3), fill, np.uint8)
    for i, f in enumerate(frames):
        r, c = divmod(i, cols)
        out[r * (h + gap) : r * (h + gap) + h, c * (w + gap) : c * (w + gap) + w] = f
    return out


def save_strip(
    path: str | Path,
    images: Sequence[np.ndarray],
    columns: int | None = None,
    gap: int = 4,
) -> Path:
    """Write frames as one PNG grid (see :func:`strip`), e.g. key poses of a playback."""
    return save_png(path, strip(images, columns=columns, gap=gap))
