"""The README's examples run: the numpy example as written, and the Blender
example (python/examples/blender_height_to_normal.py) against a stand-in for
the part of Blender's bpy API it uses (flat bottom-up float RGBA pixels)."""

import importlib.util
import os

import numpy as np

import bumpkit

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "python", "examples")


class FakePixels:
    def __init__(self, n):
        self.data = np.zeros(n, np.float32)

    def foreach_get(self, out):
        out[:] = self.data

    def foreach_set(self, values):
        self.data[:] = values


class FakeImage:
    def __init__(self, name, width, height):
        self.name, self.size = name, (width, height)
        self.pixels = FakePixels(width * height * 4)
        self.colorspace_settings = type("C", (), {"name": "sRGB"})()


class FakeImages(dict):
    def new(self, name, width, height, alpha, float_buffer):
        assert alpha and float_buffer
        self[name] = FakeImage(name, width, height)
        return self[name]

    def remove(self, image):
        del self[image.name]


class FakeBpy:
    def __init__(self):
        self.data = type("D", (), {})()
        self.data.images = FakeImages()


def test_blender_example_makes_the_normal_map_in_blender_row_order():
    spec = importlib.util.spec_from_file_location(
        "blender_example", os.path.join(EXAMPLES, "blender_height_to_normal.py"))
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    heights = bumpkit.synth(pattern="noise", size=(40, 24), seed=5)  # top row first
    bpy = FakeBpy()
    src = bpy.data.images.new("height", 40, 24, alpha=True, float_buffer=True)
    rgba = np.ones((24, 40, 4), np.float32)
    rgba[..., :3] = heights
    src.pixels.foreach_set(rgba[::-1].ravel())  # Blender: bottom row first
    img = example.height_to_normal(bpy)
    assert img.colorspace_settings.name == "Non-Color"
    got = img.pixels.data.reshape(24, 40, 4)[::-1]  # back to top row first
    want = bumpkit.from_height(heights) * 0.5 + 0.5  # OpenGL (Y up), Blender's convention
    np.testing.assert_array_equal(got[..., :3], want)
    assert (got[..., 3] == 1).all()


def test_numpy_example(tmp_path, monkeypatch, capsys):
    # The README's numpy example, as written there (run in tmp_path).
    monkeypatch.chdir(tmp_path)
    import numpy as np
    import bumpkit

    heights = bumpkit.synth(pattern="bumps", size=256)        # float32 (256, 256, 1) in [0, 1]
    bumpkit.write_image("height.png", heights, depth="16")
    h, info = bumpkit.read_image("height.png")                 # uint16 codes, info["depth"] == "16"
    normals = bumpkit.from_height(h, strength=0.05, y="down", depth="16")  # uint16 (256, 256, 3)
    bumpkit.write_image("normal.png", normals)                 # what `bumpkit from-height` writes
    report = bumpkit.validate(normals)                         # {"kind": "unit-normals", ...}
    preview = bumpkit.shade(normals, y="down", light=(0.3, 0.5, 1), depth="8")  # sRGB uint8
    bumpkit.write_image("preview.png", preview)
    polar = bumpkit.normals_to_polar(normals, y="down", bits="10")
    bumpkit.write_image("polar.png", polar["samples"], metadata=polar["metadata"],
                        channel_names=polar["channel_names"])
    try:
        bumpkit.from_height(np.full((8, 8), np.nan, np.float32))
    except bumpkit.InputError as e:                            # e.code: the CLI's exit code
        print(e.code, e)                                       # 3 from-height: NaN/Inf height ...

    assert info["depth"] == "16" and normals.dtype == np.uint16
    assert report["kind"] == "unit-normals" and report["passed"]
    assert preview.shape == (256, 256, 3) and preview.dtype == np.uint8
    assert bumpkit.read_image("polar.png")[1]["attributes"]["bumpkit:polar:version"]
    assert capsys.readouterr().out.startswith("3 from-height: NaN/Inf height texels")
