"""Arrays in and out: float32 with packed rows is read in place (copy=False
accepts it), other dtypes are converted once as the docstrings say, and
results share the library's storage (no copy out) and stay valid."""

import gc

import numpy as np

import bumpkit


def test_results_share_library_storage_and_outlive_their_inputs():
    h = bumpkit.synth(size=32)
    n = bumpkit.from_height(h)
    assert n.dtype == np.float32 and n.flags.c_contiguous and n.flags.writeable
    assert not n.flags.owndata and n.base is not None  # the library's buffer, not a copy
    want = n.copy()
    del h
    gc.collect()
    np.testing.assert_array_equal(n, want)
    n[0, 0, 0] = 5  # writable, and only this array changes
    assert bumpkit.from_height(bumpkit.synth(size=32))[0, 0, 0] != 5


def test_integer_and_other_float_dtypes_are_converted_as_files_read():
    h16 = bumpkit.synth(size=32, depth="16")
    as_float = h16.astype(np.float32) * np.float32(1 / 65535)  # code * (1 / max), as OIIO
    np.testing.assert_array_equal(bumpkit.from_height(h16), bumpkit.from_height(as_float))
    h = bumpkit.synth(size=32)
    np.testing.assert_array_equal(bumpkit.from_height(h.astype(np.float64)),
                                  bumpkit.from_height(h))
    half = h.astype(np.float16)
    np.testing.assert_array_equal(bumpkit.from_height(half),
                                  bumpkit.from_height(half.astype(np.float32)))
    swapped = h.astype(">f4")  # big-endian float32: converted (byte-swapped), not misread
    np.testing.assert_array_equal(bumpkit.from_height(swapped), bumpkit.from_height(h))
    # 2-D arrays are one channel; lists are converted
    np.testing.assert_array_equal(bumpkit.from_height(h[:, :, 0]), bumpkit.from_height(h))
    np.testing.assert_array_equal(bumpkit.from_height(h.tolist()), bumpkit.from_height(h))


def test_float32_inputs_with_packed_rows_need_no_copy():
    big = bumpkit.synth(size=64)
    for view in (big, big[3:40], big[:, 5:50], big[10:20, 10:20]):
        bumpkit.from_height(view, copy=False)  # would raise UsageError if a copy were needed
        bumpkit.validate(bumpkit.from_height(view), copy=False)
    normals = bumpkit.from_height(big)
    bumpkit.shade(normals, encoding="signed", copy=False)


def test_mip_outputs_per_level():
    n = bumpkit.from_height(bumpkit.synth(size=32))
    m = bumpkit.mip(n, shininess=32, length_in_alpha=True, depth="8")
    assert [lv.shape for lv in m["levels"]] == [(32 >> k, 32 >> k, 4) for k in range(6)]
    assert m["lengths"][0].dtype == np.float32 and (m["lengths"][0] == 1).all()
    assert len(m["gloss"]) == 6 and m["gloss"][5].dtype == np.uint8
    assert m["min_length"][5] <= m["mean_length"][5] <= 1
