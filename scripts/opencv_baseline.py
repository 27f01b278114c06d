#!/usr/bin/python3
"""OpenCV/numpy baseline for `bumpkit from-height` (docs/performance.md).

The script a technical artist would write: cv2.Sobel (ksize 3, CV_32F) for x
and y, the normal (-dx*k, -dy*k, 1), normalized, encoded to uint16 RGB in
memory. No file I/O is timed: heights are loaded (or synthesized) first, then
the conversion runs once as a warm-up and --reps times under
time.perf_counter. Prints the median throughput in Mpixel/s.

Run with Debian's /usr/bin/python3 (python3-opencv, python3-numpy); a pyenv
`python3` on PATH usually lacks cv2.

  /usr/bin/python3 scripts/opencv_baseline.py --input h.png [--reps 7] [--json]
  /usr/bin/python3 scripts/opencv_baseline.py --size 4096      # random heights
  /usr/bin/python3 scripts/opencv_baseline.py --input h.png --check n.png

--check compares the result with bumpkit's normal map of the same heights
(default options) away from the border, to show both do the same work.

The timing loop and the output are scripts/numpy_shade_baseline.py's
(time_runs, print_report; imported from the same folder), so both baselines
are timed and reported alike.
"""

import argparse
import sys

try:
    import cv2
    import numpy as np
except ImportError as e:  # pragma: no cover
    sys.exit(f"opencv_baseline.py: {e}; run it with /usr/bin/python3 "
             "(apt-get install python3-opencv python3-numpy)")

sys.dont_write_bytecode = True  # no scripts/__pycache__ from the import below
from numpy_shade_baseline import print_report, time_runs, timing_text  # noqa: E402 (same folder)

# bumpkit's default: strength 1/32 (height range / texture width,
# kDefaultStrength in include/bumpkit/height_to_normal.hpp), so the gain per
# texel is k = width / 32. cv2.Sobel ksize 3 is unnormalized: its
# taps [1 2 1] x [-1 0 1] sum to 8 times the slope per texel, so divide by 8
# to be in bumpkit's slope units (folded into k: costs nothing).
DEFAULT_STRENGTH = 1.0 / 32.0
SOBEL3_GAIN = 8.0


def height_to_normal_u16(h, k):
    """h: float32 HxW heights in [0, 1]. Returns uint16 HxWx3 (R, G, B)."""
    dx = cv2.Sobel(h, cv2.CV_32F, 1, 0, ksize=3)
    dy = cv2.Sobel(h, cv2.CV_32F, 0, 1, ksize=3)
    nx = -dx * k
    ny = -dy * k
    inv = 1.0 / np.sqrt(nx * nx + ny * ny + 1.0)
    n = np.dstack((nx * inv, ny * inv, inv))
    return ((n * 0.5 + 0.5) * 65535.0 + 0.5).astype(np.uint16)


def load_heights(args):
    if args.input:
        img = cv2.imread(args.input, cv2.IMREAD_UNCHANGED)
        if img is None:
            sys.exit(f"opencv_baseline.py: cannot read {args.input}")
        if img.ndim == 3:
            img = img[:, :, 0]
        scale = {np.dtype(np.uint8): 255.0, np.dtype(np.uint16): 65535.0}.get(img.dtype, 1.0)
        return np.ascontiguousarray(img, dtype=np.float32) / np.float32(scale)
    rng = np.random.default_rng(1)
    return rng.random((args.size, args.size), dtype=np.float32)


def check(normals, path):
    """Max difference (in 16-bit codes) to bumpkit's output, interior only."""
    ref = cv2.imread(path, cv2.IMREAD_UNCHANGED)
    if ref is None or ref.ndim != 3 or ref.shape[:2] != normals.shape[:2]:
        sys.exit(f"opencv_baseline.py: --check: {path} is not a same-size RGB image")
    ref = ref[:, :, ::-1].astype(np.int32)  # imread gives BGR
    ours = normals.astype(np.int32).copy()
    # bumpkit's default y=up has +Y toward the top row; cv2's dy is down the
    # rows: the green channel is mirrored (same cost, opposite sign).
    ours[:, :, 1] = 65535 - ours[:, :, 1]
    inner = (slice(2, -2), slice(2, -2))
    return [int(np.abs(ours[inner][:, :, c] - ref[inner][:, :, c]).max()) for c in range(3)]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--input", help="height map (first channel; 8/16-bit codes scaled to 0..1)")
    p.add_argument("--size", type=int, default=4096, help="random heights of this size (no --input)")
    p.add_argument("--reps", type=int, default=7, help="timed repetitions after one warm-up")
    p.add_argument("--strength", type=float, default=DEFAULT_STRENGTH)
    p.add_argument("--check", metavar="NORMALS", help="compare with bumpkit's output")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    args = p.parse_args()

    h = load_heights(args)
    height, width = h.shape
    k = np.float32(args.strength * width / SOBEL3_GAIN)
    out, timing = time_runs(lambda: height_to_normal_u16(h, k), args.reps, width, height)
    result = {
        **timing,
        "cv2_threads": cv2.getNumThreads(),
        "cv2_version": cv2.__version__,
        "numpy_version": np.__version__,
    }
    print_report(result, args,
                 f"OpenCV {cv2.__version__} ({cv2.getNumThreads()} threads), numpy "
                 f"{np.__version__}: {width}x{height}, {timing_text(timing)}",
                 "max_code_diff_rgb", lambda: check(out, args.check),
                 lambda d: f"max difference to {args.check} (16-bit codes, interior): "
                           f"R {d[0]}, G {d[1]}, B {d[2]}")

if __name__ == "__main__":
    main()
