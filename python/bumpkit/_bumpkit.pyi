# Type stubs of the compiled bindings (bumpkit._bumpkit, python/src/).
# Arrays are numpy (H, W, C) arrays; integer dtypes hold stored codes.
from typing import Any, Literal, Mapping, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayIn = npt.ArrayLike
Samples = npt.NDArray[Any]  # uint8 / uint16 codes, float16 or float32
Floats = npt.NDArray[np.float32]
Depth = Literal["8", "16", "half", "float"]
YConvention = Literal["up", "down", "gl", "opengl", "dx", "directx"]
Encoding = Literal["auto", "signed", "unsigned"]
EdgeMode = Literal["wrap", "clamp", "mirror"] | str  # or "x,y": "wrap,clamp"
Simd = Literal["auto", "off"]
Vec3 = Union[Sequence[float], str]
Rgb = Union[Sequence[float], float, str]
Size = Union[int, Sequence[int], str]

def read_image(path: str, *, max_pixels: int = ..., max_memory: int = 0) -> Tuple[Samples, dict]: ...
def read_image_info(path: str, *, max_pixels: int = ...) -> dict: ...
def write_image(path: str, pixels: ArrayIn, *, depth: Depth | None = None, compression: int = -1,
                metadata: Mapping[str, str] | None = None,
                channel_names: Sequence[str] | None = None, threads: int = 0) -> None: ...

def from_height(height: ArrayIn, *,
                kernel: Literal["central", "sobel", "scharr", "prewitt", "sobel5",
                                "multiscale"] = "sobel",
                strength: float | None = None, texel_strength: float | None = None,
                edge: EdgeMode = "wrap", y: YConvention = "up",
                channel: Literal["r", "g", "b", "a", "luma", "avg"] = "luma",
                invert: bool = False, keep_alpha: bool = False, depth: Depth | None = None,
                nan_as: float | None = None, threads: int = 0, simd: Simd = "auto",
                copy: bool = True) -> Samples: ...
def to_height(normals: ArrayIn, *, strength: float | None = None,
              texel_strength: float | None = None, edge: EdgeMode = "wrap",
              range: Literal["normalize", "raw"] = "normalize", y: YConvention = "up",
              encoding: Encoding = "auto", reconstruct_z: bool = False,
              depth: Depth | None = None, threads: int = 0, simd: Simd = "auto",
              copy: bool = True) -> Tuple[Samples, dict]: ...
def synth(*, pattern: Literal["flat", "ramp", "bumps", "noise", "steep", "dome"] = "bumps",
          size: Size | None = None, width: int = 256, height: int = 256, seed: int = 1,
          depth: Depth | None = None) -> Samples: ...

def decode_normals(samples: ArrayIn, *, y: YConvention = "up", encoding: Encoding = "auto",
                   reconstruct_z: bool = False,
                   layout: Literal["auto", "xyz", "xy", "dxt5nm"] = "auto", threads: int = 0,
                   simd: Simd = "auto", copy: bool = True) -> Floats: ...
def encode_normals(normals: ArrayIn, *, depth: Depth | None = None, y: YConvention = "up",
                   threads: int = 0, simd: Simd = "auto", copy: bool = True) -> Samples: ...
def normals_to_polar(normals: ArrayIn, *, bits: Literal["8", "10", "12", "16", "float"] = "16",
                     b_range: Literal["180", "360", "auto"] = "auto", y: YConvention = "up",
                     encoding: Encoding = "auto", reconstruct_z: bool = False,
                     threads: int = 0, simd: Simd = "auto", copy: bool = True) -> dict: ...
def polar_to_normals(samples: ArrayIn, metadata: Mapping[str, str], *,
                     channel_names: Sequence[str] | None = None, depth: Depth | None = None,
                     output_y: YConvention | None = None, threads: int = 0,
                     simd: Simd = "auto", copy: bool = True) -> Samples: ...
def convert(normals: ArrayIn, *, to: Literal["rgb", "rg", "octahedral"] = "rgb",
            from_: Literal["rgb", "rg", "octahedral"] = "rgb", y: YConvention = "up",
            input_z_range: Literal["full", "positive"] = "full", input_swizzle: str = "",
            z_range: Literal["full", "positive"] = "full", output_y: YConvention | None = None,
            flip_y: bool = False, swizzle: str = "", keep_length: bool = False,
            drop_alpha: bool = False, depth: Depth | None = None, threads: int = 0,
            simd: Simd = "auto", copy: bool = True) -> Tuple[Samples, dict]: ...
def blend(base: ArrayIn, detail: ArrayIn, *,
          mode: Literal["rnm", "udn", "whiteout", "linear"] = "rnm",
          detail_strength: float = 1.0, detail_tile: Sequence[float] | str | None = None,
          y: YConvention = "up", detail_y: YConvention | None = None,
          output_y: YConvention | None = None, encoding: Encoding = "auto",
          reconstruct_z: bool = False, depth: Depth | None = None, threads: int = 0,
          simd: Simd = "auto", copy: bool = True) -> Tuple[Samples, dict]: ...
def mip(normals: ArrayIn, *, filter: Literal["box", "kaiser"] = "box", edge: EdgeMode = "wrap",
        levels: int = 0, kaiser_width: float = 3.0, kaiser_alpha: float = 4.0,
        y: YConvention = "up", encoding: Encoding = "auto", reconstruct_z: bool = False,
        shininess: float | None = None, length_in_alpha: bool = False,
        depth: Depth | None = None, threads: int = 0, simd: Simd = "auto",
        copy: bool = True) -> dict: ...

def shade(normals: ArrayIn, *, polar_metadata: Mapping[str, str] | None = None,
          geometry: Literal["plane", "sphere", "cylinder"] = "plane",
          tile: Sequence[float] | str | None = None, size: Size | None = None,
          background: Rgb | Literal["transparent"] | None = None,
          light: Vec3 | Sequence[Vec3] | None = None,
          light_type: Literal["directional", "point"] = "directional",
          light_color: Rgb | Sequence[Rgb] | None = None,
          intensity: float | Sequence[float] | None = None, ambient: Rgb | None = None,
          view: Vec3 | None = None, projection: Literal["ortho", "perspective"] = "ortho",
          distance: float = 3.0, kd: float = 0.7, ks: float = 0.25, shininess: float = 64.0,
          method: Literal["reference", "tbn", "polar", "polar-lut", "polar-table",
                          "auto"] = "auto",
          lut_size: int = 4096, lut_interp: Literal["nearest", "linear"] = "linear",
          table_bits: Literal["8", "10"] = "10", table_size: int = 0, tolerance: float = 0.5,
          auto_table: str = "", y: YConvention = "up", encoding: Encoding = "auto",
          reconstruct_z: bool = False, albedo: ArrayIn | None = None,
          albedo_colorspace: str = "sRGB texture", gloss: ArrayIn | None = None,
          depth: Depth | None = None, output_colorspace: str | None = None,
          ocio_config: str = "", explain: bool = False, threads: int = 0,
          simd: Simd = "auto", copy: bool = True) -> Union[Samples, Tuple[Samples, dict]]: ...
def sincos_table(size: int = 4096) -> Tuple[Floats, Floats]: ...
def lut(*, size: int = 4096, interp: Literal["nearest", "linear"] = "linear",
        format: Literal["bin", "c", "json"] = "json") -> Union[str, bytes]: ...

def validate(samples: ArrayIn, *, expect_y: YConvention | None = None, threads: int = 0,
             simd: Simd = "auto", copy: bool = True) -> dict: ...
def compare(a: ArrayIn, b: ArrayIn, *, as_: Literal["auto", "normals", "image"] = "auto",
            y: YConvention = "up", b_y: YConvention | None = None, reconstruct_z: bool = False,
            encoding: Encoding = "auto", tolerance: float | None = None, threads: int = 0,
            simd: Simd = "auto", copy: bool = True) -> dict: ...

BcFormat = Literal["bc1", "bc3n", "bc4", "bc5"]
def bc_encode(image: npt.NDArray[np.uint8], *, format: BcFormat = "bc5",
              quality: Literal["fast", "default", "best"] = "default",
              normal_aware: bool = False, threads: int = 0, simd: Simd = "auto",
              copy: bool = True) -> bytes: ...
def bc_decode(blocks: bytes, *, format: BcFormat, width: int, height: int) -> npt.NDArray[np.uint8]: ...
def bc_channels(format: BcFormat) -> int: ...
AstcBlockSize = Literal["4x4", "5x5", "6x6"]
def astc_encode(image: ArrayIn, *, block: AstcBlockSize = "4x4",
                quality: Literal["fast", "default", "best"] = "default", threads: int = 0,
                simd: Simd = "auto", copy: bool = True) -> bytes: ...
def astc_decode(blocks: bytes, *, block: AstcBlockSize = "4x4", width: int, height: int,
                rebuild_z: bool = False, threads: int = 0) -> npt.NDArray[np.float32]: ...
