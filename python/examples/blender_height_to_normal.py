"""Blender: turn the image datablock 'height' into a normal map image 'normal'.

Run in Blender's Python console or Text Editor with bumpkit on sys.path
(built against the Python version of your Blender; see the README). Blender
stores pixel rows bottom-up as flat float RGBA; read top-down, the image is
mirrored vertically, which swaps the Y convention, so y="down" on Blender's
row order gives OpenGL (Y up) normals, Blender's convention, in Blender's
row order, with no flipping copy.
"""

import numpy as np

import bumpkit


def height_to_normal(bpy, source="height", target="normal", strength=1.0 / 32, kernel="sobel"):
    src = bpy.data.images[source]
    w, h = src.size
    pixels = np.empty(w * h * 4, dtype=np.float32)
    src.pixels.foreach_get(pixels)  # one copy out of Blender, float RGBA
    rgba = pixels.reshape(h, w, 4)  # a view: read in place by bumpkit
    normals = bumpkit.from_height(rgba, channel="r", strength=strength, kernel=kernel, y="down")
    out = np.ones((h, w, 4), dtype=np.float32)
    out[..., :3] = normals * 0.5 + 0.5  # signed -> the 0..1 colours a Normal Map node reads
    if target in bpy.data.images:
        bpy.data.images.remove(bpy.data.images[target])
    img = bpy.data.images.new(target, width=w, height=h, alpha=True, float_buffer=True)
    img.colorspace_settings.name = "Non-Color"
    img.pixels.foreach_set(out.ravel())
    return img


if __name__ == "__main__":
    import bpy  # noqa: E402  (only inside Blender)

    height_to_normal(bpy)
