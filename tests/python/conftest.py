"""Shared fixtures of the Python binding tests (ctest sets PYTHONPATH to the
build tree's python/ folder and BUMPKIT_CLI to the built bumpkit binary)."""

import json
import os
import subprocess

import numpy as np
import pytest

import bumpkit


def _cli_path():
    path = os.environ.get("BUMPKIT_CLI", "")
    if not path or not os.access(path, os.X_OK):
        pytest.fail("BUMPKIT_CLI must name the built bumpkit binary (ctest sets it)")
    return path


class Cli:
    """Runs the built bumpkit binary in a scratch folder."""

    def __init__(self, folder):
        self.folder = folder
        self.exe = _cli_path()

    def path(self, name):
        return str(self.folder / name)

    def __call__(self, *args, check_exit=0):
        r = subprocess.run([self.exe, *map(str, args)], cwd=self.folder,
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == check_exit, (args, r.returncode, r.stderr)
        return r

    def json(self, name):
        with open(self.path(name)) as f:
            return json.load(f)


@pytest.fixture
def cli(tmp_path):
    return Cli(tmp_path)


@pytest.fixture
def height16(cli):
    """A 64x48 16-bit height map made by the CLI (synth), and its file."""
    cli("synth", "--pattern", "bumps", "--width", 64, "--height", 48, "--seed", 7,
        "-o", cli.path("h.png"))
    pixels, info = bumpkit.read_image(cli.path("h.png"))
    assert pixels.dtype == np.uint16 and info["depth"] == "16"
    return pixels, cli.path("h.png")


@pytest.fixture
def normals16(cli, height16):
    """A 16-bit normal map made by the CLI from height16, and its file."""
    cli("from-height", height16[1], "-o", cli.path("n.png"), "--kernel", "scharr")
    pixels, _ = bumpkit.read_image(cli.path("n.png"))
    return pixels, cli.path("n.png")


def read(path):
    return bumpkit.read_image(str(path))[0]
