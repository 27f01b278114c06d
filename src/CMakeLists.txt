add_library(bumpkit STATIC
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
  PRIVATE
    PkgConfig::OIIO PkgConfig::OCIO PkgConfig::OPENEXR PkgConfig::FFTW PkgConfig::XXHASH glm::glm
    $<BUILD_INTERFACE:bumpkit_warnings> $<BUILD_INTERFACE:bumpkit_numerics>
  PUBLIC Threads::Threads)
