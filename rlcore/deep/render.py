"""A MinAtar frame as an RGB image (numpy only): channel ``c`` drawn in colour ``c``, black background.

Where channels overlap the last one wins, as in ``minatar.Environment.display_state``.
"""

from __future__ import annotations

import numpy as np

PALETTE = np.array([[31, 119, 180], [255, 127, 14], [44, 160, 44], [214, 39, 40], [148, 103, 189],
                    [140, 86, 75], [227, 119, 194], [127, 127, 127], [188, 189, 34], [23, 190, 207]],
                   np.uint8)            # ten colours: Seaquest, the widest game, has ten channels


def frame_rgb(frame: np.ndarray, scale: int = 24) -> np.ndarray:
    """``H x W x k`` booleans -> ``(H scale) x (W scale) x 3`` uint8 with a grid line between cells."""
    frame = np.asarray(frame, bool)
    image = np.zeros(frame.shape[:2] + (3,), np.uint8)
    for c in range(frame.shape[2]):
        image[frame[:, :, c]] = PALETTE[c % len(PALETTE)]
    big = np.repeat(np.repeat(image, scale, axis=0), scale, axis=1)
    big[::scale, :] = big[:, ::scale] = 40
    return big
