#!/usr/bin/python3
"""End-to-end numpy baseline for `bumpkit shade` (docs/performance.md, section
end to end): the Blinn-Phong preview script a technical artist would write,
file to file, timed whole by hyperfine (interpreter start, imports, decode,
shading, sRGB encode, 8-bit PNG at OpenCV's default settings).

  /usr/bin/python3 scripts/e2e_numpy_shade.py NORMAL.png PREVIEW.png

The scene is bumpkit shade's default-like one: directional light (-0.4, 0.5,
1), view +Z, ambient 0.03, kd 0.7, ks 0.25, shininess 64, white light.
"""
import sys

import cv2
import numpy as np

src, dst = sys.argv[1], sys.argv[2]
img = cv2.imread(src, cv2.IMREAD_UNCHANGED)[:, :, 2::-1]  # BGR(A) -> RGB
n = img.astype(np.float32) * np.float32(2 / np.iinfo(img.dtype).max) - np.float32(1)
n /= np.linalg.norm(n, axis=2, keepdims=True)
light = np.array([-0.4, 0.5, 1.0], np.float32)
light /= np.linalg.norm(light)
half = light + np.array([0, 0, 1], np.float32)
half /= np.linalg.norm(half)
c = 0.03 + 0.7 * np.maximum(n @ light, 0) + 0.25 * np.maximum(n @ half, 0) ** 64
c = np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(np.maximum(c, 0.0031308), 1 / 2.4) - 0.055)
out = np.round(np.clip(c, 0, 1) * 255).astype(np.uint8)
if not cv2.imwrite(dst, np.dstack((out, out, out))):
    sys.exit(f"cannot write {dst}")
