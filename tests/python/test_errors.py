"""Bad inputs raise a bumpkit.Error subclass with a clear message, never a
crash: wrong dtype, wrong shape, empty arrays, NaN without nan_as, views that
need a copy when copy=False, bad option values, and library errors with the
CLI's messages and exit codes."""

import numpy as np
import pytest

import bumpkit


def heights(h=16, w=16):
    return bumpkit.synth(size=(w, h))


def test_hierarchy_one_class_per_error_code():
    assert issubclass(bumpkit.UsageError, bumpkit.Error)
    assert issubclass(bumpkit.UsageError, ValueError)
    assert issubclass(bumpkit.InputError, bumpkit.Error)
    assert issubclass(bumpkit.OutputError, OSError)
    assert issubclass(bumpkit.InternalError, RuntimeError)
    codes = {bumpkit.UsageError: 2, bumpkit.InputError: 3, bumpkit.OutputError: 4,
             bumpkit.InternalError: 5}
    for cls, code in codes.items():
        assert cls("m").code == code and str(cls("m")) == "m"


@pytest.mark.parametrize("dtype", [np.complex64, np.int32, np.int8, np.bool_, object, "U3"])
def test_wrong_dtype(dtype):
    a = np.zeros((8, 8), dtype=dtype)
    with pytest.raises(bumpkit.UsageError, match=r"height: has dtype .*float32") as e:
        bumpkit.from_height(a)
    assert e.value.code == 2 and e.value.what == "height"


@pytest.mark.parametrize("shape", [(16,), (2, 2, 2, 2), (4, 4, 65)])
def test_wrong_shape(shape):
    with pytest.raises(bumpkit.UsageError, match="height: has"):
        bumpkit.from_height(np.zeros(shape, np.float32))


@pytest.mark.parametrize("shape", [(0, 8), (8, 0, 1), (8, 8, 0), (0, 0)])
def test_empty_array(shape):
    with pytest.raises(bumpkit.UsageError, match="is empty"):
        bumpkit.from_height(np.zeros(shape, np.float32))
    with pytest.raises(bumpkit.UsageError, match="is empty"):
        bumpkit.shade(np.zeros(shape, np.float32))


def test_none_and_not_array_like():
    with pytest.raises(bumpkit.UsageError, match="None"):
        bumpkit.from_height(None)
    with pytest.raises(bumpkit.UsageError):
        bumpkit.from_height("not an image")
    with pytest.raises(bumpkit.UsageError):
        bumpkit.validate([[1, 2], [3]])  # ragged


def test_nan_without_nan_as_is_an_input_error_naming_the_texel():
    h = heights()
    h[5, 3] = np.nan
    with pytest.raises(bumpkit.InputError, match=r"first at x=3, y=5") as e:
        bumpkit.from_height(h)
    assert e.value.code == 3
    h[6, 6] = np.inf
    assert np.isfinite(bumpkit.from_height(h, nan_as=0.25)).all()
    with pytest.raises(bumpkit.UsageError, match="nan_as"):
        bumpkit.from_height(h, nan_as=float("nan"))


def test_non_contiguous_views_are_converted_or_refused_with_copy_false():
    big = bumpkit.synth(size=64)
    contiguous = np.ascontiguousarray(big[::2, ::2])
    want = bumpkit.from_height(contiguous)
    # A strided view is converted once: the same normals as its copy.
    np.testing.assert_array_equal(bumpkit.from_height(big[::2, ::2]), want)
    with pytest.raises(bumpkit.UsageError, match=r"needs a copy: .*not adjacent.*copy=False"):
        bumpkit.from_height(big[::2, ::2], copy=False)
    with pytest.raises(bumpkit.UsageError, match="rows are not in order"):
        bumpkit.from_height(big[::-1], copy=False)
    with pytest.raises(bumpkit.UsageError, match="dtype float64 is not float32"):
        bumpkit.from_height(big.astype(np.float64), copy=False)
    with pytest.raises(bumpkit.UsageError, match="not a numpy array"):
        bumpkit.from_height(big.tolist(), copy=False)
    # Transposed (H, W) view (columns adjacent in memory): converted, same result.
    t = np.ascontiguousarray(big[:, :, 0].T).T
    np.testing.assert_array_equal(bumpkit.from_height(t), bumpkit.from_height(big))
    # A crop keeps packed rows: read in place, with copy=False too.
    crop = big[8:40, 4:36]
    np.testing.assert_array_equal(bumpkit.from_height(crop, copy=False, edge="clamp"),
                                  bumpkit.from_height(crop.copy(), edge="clamp"))


def test_bad_enum_values_name_the_keyword_and_the_choices():
    with pytest.raises(bumpkit.UsageError, match=r"kernel: 'Sobel' is not one of central\|sobel"):
        bumpkit.from_height(heights(), kernel="Sobel")
    with pytest.raises(bumpkit.UsageError, match=r"depth: '12'"):
        bumpkit.from_height(heights(), depth="12")
    with pytest.raises(bumpkit.UsageError, match="method"):
        bumpkit.shade(bumpkit.from_height(heights()), method="fast")
    # the CLI's aliases work: dx = down
    np.testing.assert_array_equal(bumpkit.from_height(heights(), y="dx"),
                                  bumpkit.from_height(heights(), y="down"))


def test_library_usage_errors_carry_the_library_message():
    with pytest.raises(bumpkit.UsageError, match="strength"):
        bumpkit.from_height(heights(), strength=5000)
    with pytest.raises(bumpkit.UsageError, match="excludes"):
        bumpkit.from_height(heights(), strength=1, texel_strength=1)
    with pytest.raises(bumpkit.Error):
        bumpkit.mip(bumpkit.from_height(heights()), levels=40)
    with pytest.raises(bumpkit.UsageError, match="light"):
        bumpkit.shade(bumpkit.from_height(heights()), light=(1, 2))
    with pytest.raises(bumpkit.UsageError, match="intensity"):
        bumpkit.shade(bumpkit.from_height(heights()), light=[(0, 0, 1), (1, 0, 1)],
                      intensity=[1, 2, 3])
    with pytest.raises(bumpkit.UsageError, match="size"):
        bumpkit.shade(bumpkit.from_height(heights()), size="0x4")


def test_height_map_given_to_normal_functions():
    with pytest.raises(bumpkit.UsageError, match="from-height"):
        bumpkit.shade(heights())  # one channel: a height map, not a normal map


def test_file_errors_name_the_file(tmp_path):
    missing = str(tmp_path / "missing.png")
    with pytest.raises(bumpkit.InputError) as e:
        bumpkit.read_image(missing)
    assert e.value.file == missing and missing in str(e.value) and e.value.code == 3
    with pytest.raises(bumpkit.OutputError) as e:
        bumpkit.write_image(str(tmp_path / "no" / "such" / "dir.png"), heights())
    assert e.value.code == 4 and "dir.png" in str(e.value)
    bad = tmp_path / "bad.png"
    bad.write_bytes(b"\x89PNG\r\n\x1a\n" + b"\0" * 20)
    with pytest.raises(bumpkit.InputError, match="bad.png"):
        bumpkit.read_image(str(bad))
    with pytest.raises(bumpkit.UsageError, match="depth"):
        bumpkit.write_image(str(tmp_path / "x.png"), np.zeros((4, 4), np.uint8), depth="16")


def test_polar_and_bc_bad_inputs():
    n = bumpkit.from_height(heights())
    p = bumpkit.normals_to_polar(n, bits="8")
    with pytest.raises(bumpkit.InputError):
        bumpkit.polar_to_normals(p["samples"], {})  # no layout metadata
    with pytest.raises(bumpkit.UsageError, match="uint8"):
        bumpkit.bc_encode(n)
    with pytest.raises(bumpkit.InputError):
        bumpkit.bc_decode(b"\0" * 7, format="bc4", width=4, height=4)
    with pytest.raises(bumpkit.UsageError):
        bumpkit.sincos_table(100)  # not a power of two
