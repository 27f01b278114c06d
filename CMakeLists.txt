cmake_minimum_required(VERSION 3.25)
project(bumpkit VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Normal maps for texture and asset pipelines")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BUMPKIT_WERROR "Treat warnings as errors (CI)" OFF)
option(BUMPKIT_SANITIZE "Build with AddressSanitizer + UBSan" OFF)
option(BUMPKIT_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang only)" OFF)
option(BUMPKIT_BUILD_TESTS "Build the test suites" ON)
option(BUMPKIT_BUILD_BENCH "Build the Google Benchmark suites" ON)

include(GNUInstallDirs)
include(cmake/warnings.cmake)

find_package(PkgConfig REQUIRED)
# Debian 12's OpenImageIOConfig.cmake references /usr/include/opencv4 and
# breaks without libopencv-dev, so the image libraries come from pkg-config.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)
pkg_check_modules(OPENEXR REQUIRED IMPORTED_TARGET OpenEXR)
# to-height's Poisson solve (FFT / DCT), double precision.
pkg_check_modules(FFTW REQUIRED IMPORTED_TARGET fftw3)
# Content hashes of the bytes a run reads (batch and --if-changed keys).
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
find_package(CLI11 REQUIRED)
find_package(glm REQUIRED)
find_package(Threads REQUIRED)

configure_file(cmake/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/bumpkit/version.hpp @ONLY)

add_subdirectory(src)
add_subdirectory(cli)

if(BUMPKIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BUMPKIT_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()

# --- install + package config ------------------------------------------------
include(CMakePackageConfigHelpers)
install(TARGETS bumpkit bumpkit_cli EXPORT bumpkitTargets
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/bumpkit DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/bumpkit/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/bumpkit)
install(EXPORT bumpkitTargets NAMESPACE bumpkit::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bumpkit)
configure_package_config_file(cmake/bumpkitConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/bumpkitConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bumpkit)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/bumpkitConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/bumpkitConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/bumpkitConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bumpkit)
