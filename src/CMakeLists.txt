# Static by default; shared with -DBUILD_SHARED_LIBS=ON (default symbol
# visibility: the CLI and the tests also call internal functions).
add_library(bumpkit
  allocator.cpp
  bench.cpp
  bench_extremes.cpp
  bench_report.cpp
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
  io_oiio.cpp
  lut.cpp
  mip.cpp
  mip_reference.cpp
  normal_codec.cpp
  parse.cpp
  polar.cpp
  shade.cpp
  shade_auto.cpp
  shade_kernels.cpp
  shade_reference.cpp
  status.cpp
  synth.cpp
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
target_link_libraries(bumpkit
  PRIVATE PkgConfig::OIIO PkgConfig::OCIO PkgConfig::OPENEXR PkgConfig::FFTW PkgConfig::XXHASH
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
