// Private: finding and loading the OpenImageIO module (bumpkit_oiio.so, see
// codec.hpp) on first need, and its build identity for cache keys.
#pragma once

#include <string>
#include <vector>

#include "codec.hpp"

namespace bumpkit::detail {

/// The places the module is looked for, in order: $BUMPKIT_OIIO_MODULE
/// alone when set; else beside the object holding libbumpkit's code (the
/// program, or libbumpkit.so) and in its bumpkit/ subfolder, in
/// ../lib/bumpkit/ and ../<libdir>/bumpkit/ from there, in the install
/// libdir compiled in, and last in the build tree.
std::vector<std::string> oiio_module_candidates();

/// The first candidate that exists ("" when none does), without loading it.
std::string oiio_module_path();

/// The module, loaded on the first call (thread-safe); null with `error`
/// (one line naming the path looked for and dlopen's cause) when it is
/// missing or broken. The result is kept: a failure is not retried.
codec::CodecModule* oiio_module(std::string& error);

/// True once oiio_module() loaded it.
bool oiio_module_loaded() noexcept;

/// The GNU build ID (hex) of the ELF file at `path`, read from the file
/// without loading it; "" when it has none or cannot be read.
std::string elf_build_id(const std::string& path);

/// What makes the module's output what it is, without loading it: the
/// module file's path and build ID and those of the OpenImageIO libraries
/// it was linked with; "none" when no module file is found.
std::string oiio_module_identity();

}  // namespace bumpkit::detail
