# Static by default; shared with -DBUILD_SHARED_LIBS=ON (default symbol
# visibility: the CLI and the tests also call internal functions).
add_library(bumpkit
  allocator.cpp
  astc.cpp
  bench.cpp
  bench_extremes.cpp
  bench_report.cpp
  bcn.cpp
  bcn_bc1.cpp
  bcn_bc4.cpp
  bcn_normal.cpp
  bcn_search.cpp
  blend.cpp
  color_ocio.cpp
  compare.cpp
  content_hash.cpp
  convert.cpp
  atomic_file.cpp
  format_guard.cpp
  conventions.cpp
  execution.cpp
  height_prep.cpp
  height_stream.cpp
  height_stream_png.cpp
  height_to_normal.cpp
  height_to_normal_reference.cpp
  image.cpp
  io.cpp
  io_exr.cpp
  io_png.cpp
  io_timings.cpp
  codec_module.cpp
  lut.cpp
  mip.cpp
  mip_linear.cpp
  mip_reference.cpp
  normal_codec.cpp
  parse.cpp
  png_codec.cpp
  polar.cpp
  shade.cpp
  shade_auto.cpp
  shade_kernels.cpp
  shade_reference.cpp
  shade_table.cpp
  status.cpp
  synth.cpp
  texture_file.cpp
  io_texture.cpp
  to_height.cpp
  to_height_reference.cpp
  validate.cpp
)
add_library(bumpkit::bumpkit ALIAS bumpkit)
target_include_directories(bumpkit
  PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(bumpkit PUBLIC cxx_std_20)
# No OpenImageIO here: its codecs are the module below, loaded on first need
# (codec_module.cpp), so start-up loads none of its ~260 libraries.
target_link_libraries(bumpkit
  PRIVATE PkgConfig::OCIO PkgConfig::OPENEXR PkgConfig::FFTW PkgConfig::XXHASH ${CMAKE_DL_LIBS}
          PkgConfig::LIBDEFLATE PkgConfig::ISAL PkgConfig::ZLIB PkgConfig::ZSTD astcenc::astcenc
  PUBLIC Threads::Threads)
# Compile-time only, so they stay out of the exported link interface: the
# flag sets, and glm (header-only: a consumer needs no glm package).
bumpkit_compile_only(bumpkit bumpkit_warnings bumpkit_numerics glm::glm)
# Position-independent, so the static archive also links into a consumer's
# shared library; without semantic interposition, so -fPIC costs no inlining.
set_target_properties(bumpkit PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_compile_options(bumpkit PRIVATE -fno-semantic-interposition)

# The OpenImageIO module (oiio_module.cpp): a self-contained shared object
# (no symbol of libbumpkit, -z defs checks that everything else resolves),
# found at run time next to libbumpkit's code, in ../lib/bumpkit/, in the
# install libdir compiled in, or in this build tree (codec_module.hpp).
add_library(bumpkit_oiio MODULE oiio_module.cpp)
set_target_properties(bumpkit_oiio PROPERTIES PREFIX "" OUTPUT_NAME bumpkit_oiio
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(bumpkit_oiio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(bumpkit_oiio PRIVATE cxx_std_20)
target_link_libraries(bumpkit_oiio PRIVATE PkgConfig::OIIO)
# (Sanitizer and fuzzer runtimes resolve only in the program: no check there.)
if(NOT BUMPKIT_SANITIZE AND NOT BUMPKIT_FUZZ)
  target_link_options(bumpkit_oiio PRIVATE -Wl,-z,defs)
endif()
bumpkit_compile_only(bumpkit_oiio bumpkit_warnings)
add_dependencies(bumpkit bumpkit_oiio)
string(REPLACE ";" ":" bumpkit_oiio_libraries "${OIIO_LINK_LIBRARIES}")
set_property(SOURCE codec_module.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  BUMPKIT_INSTALL_LIBDIR="${CMAKE_INSTALL_LIBDIR}"
  BUMPKIT_INSTALL_FULL_LIBDIR="${CMAKE_INSTALL_FULL_LIBDIR}"
  BUMPKIT_BUILD_MODULE_DIR="$<TARGET_FILE_DIR:bumpkit_oiio>"
  BUMPKIT_OIIO_LIBRARIES="${bumpkit_oiio_libraries}")
install(TARGETS bumpkit_oiio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/bumpkit)
