"""bumpkit: normal maps from numpy.

The library of the bumpkit command-line tool, on numpy arrays: height maps
to normal maps (from_height), back (to_height), polar maps
(normals_to_polar, polar_to_normals, sincos_table, lut), lit previews
(shade), MIP chains (mip), re-encoding (convert), blending (blend), checks
(validate, compare: reports as dicts), synthetic height maps (synth), block
compression (bc_encode, bc_decode, astc_encode, astc_decode) and image files (read_image,
write_image). Keywords are the CLI's long options with _ for -; enum values
are the CLI's spellings ("sobel", "down", "polar-lut", "16", ...).

Arrays are (H, W) or (H, W, C). C-contiguous float32 input is read in place;
other dtypes and layouts are converted once (copy=False refuses that with a
UsageError). Integer arrays are stored codes: uint8 / uint16 read as
code / max, as the CLI reads 8- and 16-bit files. The GIL is released while
the library works, so Python threads run calls in parallel.

Errors raise bumpkit.Error subclasses, one per ErrorCode: UsageError,
InputError, OutputError, InternalError, with the CLI's message.
"""

from ._errors import Error, InputError, InternalError, OutputError, UsageError
from ._bumpkit import *  # noqa: F401,F403  (the compiled bindings)
from ._bumpkit import __version__  # noqa: F401
