#!/usr/bin/python3
"""numpy baseline for `bumpkit shade` (docs/performance.md, section shade).

The Blinn-Phong a technical artist would write in numpy: a plane (no tangent
transform), one white directional light L, the viewer along +Z, so
H = normalize(L + V) is constant; per pixel, all float32, in memory:

    n   = normalize(normals)                 (decoded normals, HxWx3)
    d   = max(0, n . L)
    s   = max(0, n . H) ** shininess
    rgb = ambient + kd * d + ks * s          (HxWx3 float32)

with bumpkit's defaults (L = (-0.4, 0.5, 1) normalized, ambient 0.03, kd 0.7,
ks 0.25, shininess 64): the same scene as `plane-dir` in bumpkit_bench and as
`bumpkit shade <map> --geometry plane` with default options. No file I/O is
timed: the normals are loaded and decoded to float32 first, then shading runs
once as a warm-up and --reps times under time.perf_counter. Prints the median
throughput in Mpixel/s.

Run with Debian's /usr/bin/python3 (python3-numpy, python3-opencv for
--input/--check); a pyenv `python3` on PATH usually lacks them.

  /usr/bin/python3 scripts/numpy_shade_baseline.py --size 4096        # random normals
  /usr/bin/python3 scripts/numpy_shade_baseline.py --input n.exr --check s.exr --json

--input reads a normal map: float EXR/TIFF samples are taken as decoded
normals (as bumpkit does), 8/16-bit codes are decoded with c * 2 - 1.
numpy's time depends on the map: where max(0, n . H) ** 64 is a subnormal
float32 (steep normals), powf and the arithmetic after it take a slow path;
the share of such pixels is reported (subnormal_fraction), computed untimed.

--check compares the result with bumpkit's linear float render of the same
map and scene (`bumpkit shade n.exr --depth float -o s.exr`) and reports the
largest difference in 8-bit levels (x255), to show both do the same work.
"""

import argparse
import json
import os
import statistics
import sys
import time

os.environ.setdefault("OPENCV_IO_ENABLE_OPENEXR", "1")  # before cv2 is imported
try:
    import numpy as np
except ImportError as e:  # pragma: no cover
    sys.exit(f"numpy_shade_baseline.py: {e}; run it with /usr/bin/python3 "
             "(apt-get install python3-numpy)")

f32 = np.float32
LIGHT = np.array([-0.4, 0.5, 1.0], dtype=f32)
VIEW = np.array([0.0, 0.0, 1.0], dtype=f32)
AMBIENT = np.full(3, 0.03, dtype=f32)
KD, KS, SHININESS = f32(0.7), f32(0.25), 64


def unit(v):
    return (v / np.linalg.norm(v)).astype(f32)


L = unit(LIGHT)
H = unit(L + VIEW)


def shade(normals):
    """normals: float32 HxWx3 decoded normals. Returns float32 HxWx3 linear RGB."""
    n = normals / np.linalg.norm(normals, axis=-1, keepdims=True)
    d = np.maximum(n @ L, 0)
    s = np.maximum(n @ H, 0) ** SHININESS
    return AMBIENT + (KD * d + KS * s)[..., None]  # white light: one colour term


def time_runs(fn, reps, width, height):
    """Runs fn() once as a warm-up, then reps times under time.perf_counter.

    Returns fn's last result and the timing fields of the JSON report (also
    used by scripts/opencv_baseline.py)."""
    out = fn()  # warm-up
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    med = statistics.median(times)
    return out, {
        "width": width,
        "height": height,
        "reps": reps,
        "median_s": med,
        "min_s": min(times),
        "max_s": max(times),
        "mpix_per_s": width * height / med * 1e-6,
    }


def timing_text(t):
    """The human-readable line for time_runs' fields."""
    return (f"median {t['median_s'] * 1e3:.1f} ms of {t['reps']} (min {t['min_s'] * 1e3:.1f}, "
            f"max {t['max_s'] * 1e3:.1f}) = {t['mpix_per_s']:.1f} Mpix/s")


def print_report(result, args, summary, key, compare, describe):
    """With --check, stores compare() as result[key]; then prints result as one
    JSON object (--json), or else summary and describe(result[key])."""
    if args.check:
        result[key] = compare()
    if args.json:
        print(json.dumps(result))
        return
    print(summary)
    if args.check:
        print(describe(result[key]))


def load_normals(args):
    if not args.input:
        rng = np.random.default_rng(1)
        n = rng.standard_normal((args.size, args.size, 3), dtype=f32) * f32(0.2)
        n[..., 2] = 1.0
        return n
    import cv2

    img = cv2.imread(args.input, cv2.IMREAD_UNCHANGED)
    if img is None or img.ndim != 3 or img.shape[2] < 3:
        sys.exit(f"numpy_shade_baseline.py: cannot read {args.input} as an RGB normal map")
    img = img[:, :, 2::-1]  # imread gives BGR(A)
    if img.dtype in (np.uint8, np.uint16):
        scale = f32(2.0 / np.iinfo(img.dtype).max)
        return np.ascontiguousarray(img, dtype=f32) * scale - f32(1.0)
    return np.ascontiguousarray(img, dtype=f32)


def check(rgb, path):
    """Largest difference to bumpkit's linear render, in 8-bit levels (x255)."""
    import cv2

    ref = cv2.imread(path, cv2.IMREAD_UNCHANGED)
    if ref is None or ref.ndim != 3 or ref.shape[:2] != rgb.shape[:2] or ref.dtype != np.float32:
        sys.exit(f"numpy_shade_baseline.py: --check: {path} is not a same-size float RGB image")
    return float(np.abs(ref[:, :, 2::-1] - rgb).max() * 255.0)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--input", help="normal map (float: decoded normals; 8/16-bit: codes)")
    p.add_argument("--size", type=int, default=4096, help="random normals of this size (no --input)")
    p.add_argument("--reps", type=int, default=7, help="timed repetitions after one warm-up")
    p.add_argument("--check", metavar="RENDER", help="compare with bumpkit's float EXR render")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    args = p.parse_args()
    if args.reps < 1:
        sys.exit("numpy_shade_baseline.py: --reps must be >= 1")

    normals = load_normals(args)
    height, width = normals.shape[:2]
    out, timing = time_runs(lambda: shade(normals), args.reps, width, height)
    assert out.dtype == np.float32 and out.shape == (height, width, 3), out.dtype
    # Not timed: the share of pixels whose specular power is a subnormal
    # float32 (0 < s < FLT_MIN). powf and the arithmetic after it take a slow
    # path on those, so numpy's time depends on the map (steep normals: many).
    n = normals / np.linalg.norm(normals, axis=-1, keepdims=True)
    s64 = np.maximum(n @ H, 0).astype(np.float64) ** SHININESS
    subnormal = float(np.mean((s64 > 0) & (s64 < np.finfo(f32).tiny)))
    del n, s64
    result = {
        **timing,
        "numpy_version": np.__version__,
        "dtype": str(out.dtype),
        "input": args.input or f"random normals {width}x{height} (seed 1, x, y ~ N(0, 0.2), z = 1)",
        "subnormal_fraction": subnormal,
    }
    print_report(result, args,
                 f"numpy {np.__version__}: {width}x{height} Blinn-Phong, {timing_text(timing)}; "
                 f"specular power subnormal on {100 * subnormal:.1f}% of the pixels",
                 "max_level_diff", lambda: check(out, args.check),
                 lambda d: f"max difference to {args.check}: {d:.4f} 8-bit levels")

if __name__ == "__main__":
    main()
