#!/usr/bin/python3
"""End-to-end OpenCV baseline for `bumpkit from-height` (docs/performance.md,
section end to end): the ten-line script a technical artist would write, file
to file, timed whole by hyperfine (interpreter start, imports, decode, Sobel,
encode at OpenCV's default PNG settings).

  /usr/bin/python3 scripts/e2e_opencv_from_height.py HEIGHT.png NORMAL.png [STRENGTH]

Heights are the first channel, 8/16-bit codes scaled to 0..1; the gain is
strength * width as bumpkit's default (strength 1/32); the output is 16-bit RGB
with OpenGL Y (green up), like `bumpkit from-height` on a 16-bit input.
"""
import sys

import cv2
import numpy as np

src, dst = sys.argv[1], sys.argv[2]
strength = float(sys.argv[3]) if len(sys.argv) > 3 else 1 / 32
h = cv2.imread(src, cv2.IMREAD_UNCHANGED)
if h.ndim == 3:
    h = h[:, :, 0]
h = h.astype(np.float32) / np.float32(np.iinfo(h.dtype).max)
k = np.float32(strength * h.shape[1] / 8)  # Sobel 3x3 sums to 8x the slope
gx = cv2.Sobel(h, cv2.CV_32F, 1, 0, ksize=3)  # default border (reflect), not wrap
gy = cv2.Sobel(h, cv2.CV_32F, 0, 1, ksize=3)
n = np.dstack((-k * gx, k * gy, np.ones_like(h)))
n /= np.linalg.norm(n, axis=2, keepdims=True)
rgb = np.round((n * 0.5 + 0.5) * 65535).astype(np.uint16)
if not cv2.imwrite(dst, rgb[:, :, ::-1]):  # imwrite takes BGR
    sys.exit(f"cannot write {dst}")
