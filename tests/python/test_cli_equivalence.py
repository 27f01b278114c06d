"""Every binding gives the CLI's values on the same input: the CLI writes a
file, the binding computes from the same samples, and the results are
compared exactly (codes, or float32 samples through float EXR files). Where
Python writes a file (write_image), the CLI reads it back and `bumpkit
compare --tolerance 0` holds it to the CLI's own file."""

import numpy as np
import pytest

import bumpkit
from conftest import read


def printed(value):
    """A number of the CLI's JSON reports, which prints 6 significant digits."""
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    return pytest.approx(value, rel=5e-6, abs=1e-12) if number else value


def test_synth_matches_cli(height16):
    pixels, _ = height16
    mine = bumpkit.synth(pattern="bumps", width=64, height=48, seed=7, depth="16")
    assert mine.dtype == np.uint16 and mine.shape == (48, 64, 1)
    np.testing.assert_array_equal(mine, pixels)
    # size= as the CLI's --size; float samples are the codes' source
    assert bumpkit.synth(size=(64, 48), seed=7).shape == (48, 64, 1)


def test_from_height_codes_and_floats_match_cli(cli, height16):
    heights, path = height16
    opts = ["--kernel", "sobel5", "--y", "down", "--strength", "0.05", "--edge", "clamp"]
    cli("from-height", path, "-o", cli.path("n.png"), *opts)
    cli("from-height", path, "-o", cli.path("n.exr"), "--depth", "float", *opts)
    kw = dict(kernel="sobel5", y="down", strength=0.05, edge="clamp")
    codes = bumpkit.from_height(heights, depth="16", **kw)
    assert codes.dtype == np.uint16 and codes.shape == (48, 64, 3)
    np.testing.assert_array_equal(codes, read(cli.path("n.png")))
    floats = bumpkit.from_height(heights, **kw)
    assert floats.dtype == np.float32
    np.testing.assert_array_equal(floats, read(cli.path("n.exr")))
    # Written by Python, read by the CLI: the same samples as the CLI's file.
    bumpkit.write_image(cli.path("py.png"), codes)
    cli("compare", cli.path("py.png"), cli.path("n.png"), "--as", "image", "--tolerance", "0")
    np.testing.assert_array_equal(read(cli.path("py.png")), codes)


def test_from_height_texel_strength_invert_channel_alpha(cli, height16):
    heights, _ = height16
    rgba = np.concatenate([np.repeat(heights, 3, axis=2), heights[::-1]], axis=2)
    bumpkit.write_image(cli.path("rgba.png"), rgba)
    cli("from-height", cli.path("rgba.png"), "-o", cli.path("n.png"), "--texel-strength", "2",
        "--invert", "--channel", "g", "--keep-alpha", "--depth", "8")
    mine = bumpkit.from_height(rgba, texel_strength=2, invert=True, channel="g",
                               keep_alpha=True, depth="8")
    assert mine.shape == (48, 64, 4)
    np.testing.assert_array_equal(mine, read(cli.path("n.png")))


def test_to_height_matches_cli(cli, normals16):
    normals, path = normals16
    cli("to-height", path, "-o", cli.path("t.exr"), "--depth", "float", "--edge", "mirror",
        "--json", cli.path("t.json"))
    heights, report = bumpkit.to_height(normals, edge="mirror")
    assert heights.shape == (48, 64, 1)
    np.testing.assert_array_equal(heights, read(cli.path("t.exr")))
    rep = cli.json("t.json")
    assert report["solver"] == rep["solver"] == "dct-neumann"
    for key in ("residual_rms", "raw_range", "clamped_nz"):
        assert report[key] == printed(rep[key]), key
    cli("to-height", path, "-o", cli.path("t16.png"), "--range", "raw", "--strength", "0.1")
    raw16, _ = bumpkit.to_height(normals, range="raw", strength=0.1, depth="16")
    np.testing.assert_array_equal(raw16, read(cli.path("t16.png")))


def test_polar_forward_and_inverse_match_cli(cli, normals16):
    normals, path = normals16
    cli("polar", path, "-o", cli.path("p.png"), "--bits", "10", "--json", cli.path("p.json"))
    p = bumpkit.normals_to_polar(normals, bits="10")
    stored, info = bumpkit.read_image(cli.path("p.png"))
    np.testing.assert_array_equal(p["samples"], stored)
    for k, v in p["metadata"].items():
        assert info["attributes"][k] == v
    rep = cli.json("p.json")
    assert p["report"]["max_deg"] == printed(rep["max_deg"])
    assert p["report"]["texels"] == rep["texels"]
    assert p["b_range"] == rep["b_range"]
    # inverse, from the CLI's file as read_image reads it
    cli("polar", "--inverse", cli.path("p.png"), "-o", cli.path("back.exr"), "--depth", "float")
    back = bumpkit.polar_to_normals(stored, info["attributes"],
                                    channel_names=info["channel_names"])
    np.testing.assert_array_equal(back, read(cli.path("back.exr")))
    # and from the binding's own dict: the same normals
    np.testing.assert_array_equal(bumpkit.polar_to_normals(p["samples"], p["metadata"]), back)


def test_sincos_table_and_lut_match_cli(cli):
    cli("lut", "--size", 256, "--format", "json", "-o", cli.path("t.json"))
    t = cli.json("t.json")
    s, c = bumpkit.sincos_table(256)
    assert s.shape == (257,) and c.dtype == np.float32
    np.testing.assert_array_equal(s, np.float32(t["sin"]))
    np.testing.assert_array_equal(c, np.float32(t["cos"]))
    with open(cli.path("t.json")) as f:
        assert bumpkit.lut(size=256, format="json") == f.read()
    cli("lut", "--size", 64, "--format", "bin", "--interp", "nearest", "-o", cli.path("t.bin"))
    with open(cli.path("t.bin"), "rb") as f:
        assert bumpkit.lut(size=64, format="bin", interp="nearest") == f.read()


def test_shade_matches_cli(cli, normals16):
    normals, path = normals16
    cli("shade", path, "-o", cli.path("s.exr"), "--depth", "float", "--method", "tbn",
        "--light", "0.3,0.4,1", "--light", "-1,0,0.5", "--intensity", "0.8",
        "--light-color", "1,0.9,0.8", "--kd", "0.8", "--shininess", "32", "--ambient", "0.05")
    mine = bumpkit.shade(normals, method="tbn", light=[(0.3, 0.4, 1), "-1,0,0.5"],
                         intensity=0.8, light_color=(1, 0.9, 0.8), kd=0.8, shininess=32,
                         ambient=0.05)
    assert mine.shape == (48, 64, 3) and mine.dtype == np.float32
    np.testing.assert_array_equal(mine, read(cli.path("s.exr")))


def test_shade_sphere_polar_map_matches_cli(cli, normals16):
    normals, path = normals16
    cli("polar", path, "-o", cli.path("p.png"), "--bits", "12")
    cli("shade", cli.path("p.png"), "-o", cli.path("s.exr"), "--depth", "float",
        "--geometry", "sphere", "--size", "40x30", "--method", "polar-lut",
        "--background", "transparent", "--view", "0,0.2,1")
    stored, info = bumpkit.read_image(cli.path("p.png"))
    mine = bumpkit.shade(stored, polar_metadata=info["attributes"], geometry="sphere",
                         size="40x30", method="polar-lut", background="transparent",
                         view=(0, 0.2, 1))
    assert mine.shape == (30, 40, 4)
    np.testing.assert_array_equal(mine, read(cli.path("s.exr")))


def test_mip_matches_cli(cli, normals16):
    normals, path = normals16
    cli("mip", path, "-o", cli.path("m.png"), "--filter", "kaiser", "--levels", 3, "--gloss",
        cli.path("g.png"), "--shininess", "16")
    m = bumpkit.mip(normals, filter="kaiser", levels=3, depth="16", shininess=16)
    assert len(m["levels"]) == 3
    cli("mip", path, "-o", cli.path("a.png"), "--levels", 2, "--length-in-alpha", "--edge",
        "clamp")
    a = bumpkit.mip(normals, levels=2, length_in_alpha=True, edge="clamp", depth="16")
    for k in range(2):
        np.testing.assert_array_equal(a["levels"][k], read(cli.path(f"a_mip{k}.png")))
    for k in range(3):
        np.testing.assert_array_equal(m["levels"][k], read(cli.path(f"m_mip{k}.png")))
        np.testing.assert_array_equal(m["gloss"][k], read(cli.path(f"g_mip{k}.png")))
    assert m["levels"][2].shape == (12, 16, 3)


def test_convert_matches_cli(cli, normals16):
    normals, path = normals16
    cli("convert", path, "-o", cli.path("c.png"), "--to", "octahedral", "--output-y", "down",
        "--depth", "8", "--json", cli.path("c.json"))
    mine, report = bumpkit.convert(normals, to="octahedral", output_y="down", depth="8")
    assert mine.dtype == np.uint8
    np.testing.assert_array_equal(mine, read(cli.path("c.png")))
    assert report["error"]["max_deg"] == printed(cli.json("c.json")["max_deg"])
    # and back, with from_ (--from)
    cli("convert", cli.path("c.png"), "-o", cli.path("r.png"), "--from", "octahedral",
        "--y", "down", "--depth", "16")
    back, _ = bumpkit.convert(mine, from_="octahedral", y="down", depth="16")
    np.testing.assert_array_equal(back, read(cli.path("r.png")))


def test_blend_matches_cli(cli, normals16, height16):
    normals, path = normals16
    cli("from-height", height16[1], "-o", cli.path("d.png"), "--kernel", "central",
        "--strength", "0.2")
    detail = read(cli.path("d.png"))
    cli("blend", path, cli.path("d.png"), "-o", cli.path("b.png"), "--mode", "whiteout",
        "--detail-strength", "0.5", "--detail-y", "down")
    mine, _ = bumpkit.blend(normals, detail, mode="whiteout", detail_strength=0.5,
                            detail_y="down")
    np.testing.assert_array_equal(mine, read(cli.path("b.png")))


def test_validate_report_matches_cli(cli, normals16):
    normals, path = normals16
    cli("validate", path, "--json", cli.path("v.json"))
    rep = cli.json("v.json")
    mine = bumpkit.validate(normals)
    for key in ("kind", "texels", "zero", "nonfinite", "negative_z", "non_unit",
                "median_length", "y_confidence", "data_bits"):
        assert mine[key] == printed(rep[key]), key
    assert mine["passed"] and mine["findings"].shape == (48, 64, 1)
    # a failing map: --strict's findings
    bad = normals.copy()
    bad[0, 0] = (32768, 32768, 0)
    bumpkit.write_image(cli.path("bad.png"), bad)
    cli("validate", cli.path("bad.png"), "--strict", check_exit=1)
    assert not bumpkit.validate(bad)["passed"]
    # --expect-y: the map was made Y up, so expecting down fails like --strict --expect-y down
    cli("validate", path, "--strict", "--expect-y", "up")
    cli("validate", path, "--strict", "--expect-y", "down", check_exit=1)
    assert bumpkit.validate(normals, expect_y="up")["passed"]
    assert not bumpkit.validate(normals, expect_y="down")["passed"]


def test_compare_report_matches_cli(cli, normals16, height16):
    normals, path = normals16
    cli("from-height", height16[1], "-o", cli.path("o.png"), "--kernel", "sobel")
    other = read(cli.path("o.png"))
    cli("compare", path, cli.path("o.png"), "--json", cli.path("c.json"))
    rep = cli.json("c.json")
    mine = bumpkit.compare(normals, other, tolerance=0.001)
    assert mine["as"] == "normals"
    for key in ("max_deg", "mean_deg", "p99_deg", "texels"):
        assert mine[key] == printed(rep[key]), key
    assert mine["passed"] is False
    img = bumpkit.compare(normals, other, as_="image")
    assert img["max_levels"] > 0 and len(img["channels"]) == 3


def test_bc_encoders_match_cli(cli, height16):
    heights, _ = height16
    h8 = bumpkit.synth(pattern="noise", width=64, height=48, seed=3, depth="8")
    bumpkit.write_image(cli.path("h8.png"), h8)
    cli("encode", cli.path("h8.png"), "-o", cli.path("e.dds"), "--format", "bc4",
        "--levels", 1, "--quality", "best")
    blocks = bumpkit.bc_encode(h8, format="bc4", quality="best")
    assert len(blocks) == 16 * 12 * 8
    with open(cli.path("e.dds"), "rb") as f:
        assert f.read()[-len(blocks):] == blocks
    decoded = bumpkit.bc_decode(blocks, format="bc4", width=64, height=48)
    assert decoded.shape == (48, 64, 1)
    assert np.abs(decoded.astype(int) - h8.astype(int)).max() <= 16


def test_read_write_round_trip_of_every_depth(tmp_path):
    h = bumpkit.synth(size=32)
    for depth, ext, dtype in (("8", "png", np.uint8), ("16", "png", np.uint16),
                              ("half", "exr", np.float16), ("float", "exr", np.float32)):
        p = str(tmp_path / f"x{depth}.{ext}")
        bumpkit.write_image(p, h, depth=depth, metadata={"note": "hi"})
        back, info = bumpkit.read_image(p)
        assert back.dtype == dtype and info["depth"] == depth
        assert bumpkit.read_image_info(p)["depth"] == depth and info["width"] == 32
        assert info["attributes"].get("note") == "hi"
        tol = {"8": 0.5 / 255, "16": 0.5 / 65535, "half": 1e-3, "float": 0}[depth]
        scale = {"8": 255.0, "16": 65535.0}.get(depth, 1.0)
        assert np.abs(back.astype(np.float64) / scale - h).max() <= tol + 1e-7


def test_shade_display_samples_albedo_gloss_match_cli(cli, normals16, height16):
    normals, path = normals16
    albedo = np.zeros((48, 64, 3), np.uint8)
    albedo[..., 0] = np.arange(64, dtype=np.uint8)[None, :] * 4
    albedo[..., 1] = 200
    albedo[..., 2] = np.arange(48, dtype=np.uint8)[:, None] * 5
    bumpkit.write_image(cli.path("albedo.png"), albedo)
    # the CLI's default output: 8-bit sRGB texture, with an sRGB albedo and a gloss map
    cli("shade", path, "-o", cli.path("s.png"), "--albedo", cli.path("albedo.png"),
        "--gloss", height16[1], "--method", "polar")
    mine = bumpkit.shade(normals, albedo=albedo, gloss=height16[0], method="polar", depth="8")
    assert mine.dtype == np.uint8
    np.testing.assert_array_equal(mine, read(cli.path("s.png")))
    # polar-table straight to 16-bit display samples (the CLI's table path)
    cli("shade", path, "-o", cli.path("t.png"), "--method", "polar-table", "--depth", "16",
        "--table-bits", "8")
    mine = bumpkit.shade(normals, method="polar-table", depth="16", table_bits="8")
    np.testing.assert_array_equal(mine, read(cli.path("t.png")))
    with pytest.raises(bumpkit.UsageError, match="no colour space"):
        bumpkit.shade(normals, depth="8", output_colorspace="nope")


def test_astc_encoder_matches_cli(cli, normals16):
    normals, path = normals16
    cli("encode", path, "-o", cli.path("a.ktx2"), "--format", "astc5x5", "--levels", 1,
        "--quality", "fast")
    # encode decodes and renormalizes the map, then stores 16-bit samples.
    stored = bumpkit.encode_normals(bumpkit.decode_normals(normals), depth="16")
    blocks = bumpkit.astc_encode(stored, block="5x5", quality="fast")
    assert len(blocks) == 16 * 13 * 10  # 64x48 in 5x5 blocks
    with open(cli.path("a.ktx2"), "rb") as f:
        assert f.read()[-len(blocks):] == blocks
    xy = bumpkit.astc_decode(blocks, block="5x5", width=64, height=48)
    assert xy.shape == (48, 64, 2) and xy.dtype == np.float32
    back, _ = bumpkit.read_image(cli.path("a.ktx2"))  # 8-bit codes, as decoded for files
    assert back.dtype == np.uint8
    assert np.abs(back[..., :2] / 255.0 - xy).max() <= 0.5 / 255 + 1e-6
    xyz = bumpkit.astc_decode(blocks, block="5x5", width=64, height=48, rebuild_z=True)
    assert xyz.shape == (48, 64, 3)
    assert np.abs(xy - stored[..., :2] / 65535.0).max() < 0.1
    with pytest.raises(bumpkit.InputError):
        bumpkit.astc_decode(blocks[:-1], block="5x5", width=64, height=48)
    with pytest.raises(bumpkit.UsageError):
        bumpkit.astc_encode(stored, block="7x7")
