cmake_minimum_required(VERSION 3.25)
project(bumpkit VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Normal maps for texture and asset pipelines")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# Settings for bumpkit's own builds only: a parent project that
# add_subdirectory()s bumpkit keeps its build type and gets no tests,
# benchmarks or fuzzers (tests/install/ checks this).
if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
endif()

option(BUMPKIT_WERROR "Treat warnings as errors (CI)" OFF)
option(BUMPKIT_SANITIZE "Build with AddressSanitizer + UBSan" OFF)
option(BUMPKIT_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang only)" OFF)
option(BUMPKIT_BUILD_CLI "Build and install the bumpkit command-line tool" ON)
# The tests run the tool, so a library-only build has none by default.
if(PROJECT_IS_TOP_LEVEL AND BUMPKIT_BUILD_CLI)
  set(bumpkit_tests_default ON)
else()
  set(bumpkit_tests_default OFF)
endif()
option(BUMPKIT_BUILD_TESTS "Build the test suites" ${bumpkit_tests_default})
option(BUMPKIT_BUILD_BENCH "Build the Google Benchmark suites (with the tests)" ${PROJECT_IS_TOP_LEVEL})
# BUILD_SHARED_LIBS (CMake's own switch, default OFF) makes libbumpkit shared.
if(NOT BUMPKIT_BUILD_CLI AND (BUMPKIT_BUILD_TESTS OR BUMPKIT_FUZZ))
  message(FATAL_ERROR "the tests and fuzz harnesses run the command-line tool: "
                      "BUMPKIT_BUILD_CLI=OFF needs BUMPKIT_BUILD_TESTS=OFF and BUMPKIT_FUZZ=OFF")
endif()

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
# bumpkit's own PNG codec (src/png_codec.cpp): libdeflate (levels 2-9, whole-
# image inflate), ISA-L igzip (level 1), zlib (streaming inflate, Adler-32).
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
pkg_check_modules(ISAL REQUIRED IMPORTED_TARGET libisal)
pkg_check_modules(ZLIB REQUIRED IMPORTED_TARGET zlib)
# KTX2 supercompression (src/texture_file.cpp).
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
# ASTC encoding and decoding (src/astc.cpp): libastcenc's CMake package
# (Debian's libastcenc-dev 4.2) exports the shared library astcenc::astcenc.
find_package(astcenc 4.2 REQUIRED CONFIG)
if(BUMPKIT_BUILD_CLI)
  find_package(CLI11 REQUIRED)
endif()
find_package(glm REQUIRED)
find_package(Threads REQUIRED)

configure_file(cmake/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/bumpkit/version.hpp @ONLY)

add_subdirectory(src)
if(BUMPKIT_BUILD_CLI)
  add_subdirectory(cli)
endif()

# Python bindings (python/): on when pybind11 (pybind11-dev) and Debian's
# python3 with its development files and numpy are found; never in the
# sanitizer and fuzz builds (an ASan module loads into python only with
# LD_PRELOAD, and they would cost CI time for nothing); nor by default in a
# parent project that add_subdirectory()s bumpkit.
set(bumpkit_python_default OFF)
if(PROJECT_IS_TOP_LEVEL AND NOT BUMPKIT_SANITIZE AND NOT BUMPKIT_FUZZ)
  # Debian's interpreter (the one python3-numpy and pybind11-dev are for),
  # not one earlier on PATH (pyenv); -DPython3_EXECUTABLE=... picks another.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
  if(Python3_FOUND)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    set(bumpkit_python_default ON)
  else()
    message(STATUS "bumpkit: no Python bindings (needs pybind11-dev, python3-dev and "
                   "python3-numpy): BUMPKIT_PYTHON is OFF")
  endif()
endif()
option(BUMPKIT_PYTHON "Build the Python module bumpkit (pybind11)" ${bumpkit_python_default})
if(BUMPKIT_PYTHON)
  if(BUMPKIT_SANITIZE OR BUMPKIT_FUZZ)
    message(FATAL_ERROR "BUMPKIT_PYTHON is not built with BUMPKIT_SANITIZE or BUMPKIT_FUZZ")
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
  find_package(pybind11 CONFIG REQUIRED)
endif()

if(BUMPKIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BUMPKIT_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()
if(BUMPKIT_PYTHON)  # after enable_testing(): it registers the pytest suites
  add_subdirectory(python)
endif()

# --- install + package config ------------------------------------------------
include(CMakePackageConfigHelpers)
set(installed_targets bumpkit)
if(BUMPKIT_BUILD_CLI)
  list(APPEND installed_targets bumpkit_cli)
endif()
install(TARGETS ${installed_targets} EXPORT bumpkitTargets
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/bumpkit DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/bumpkit/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/bumpkit)
install(EXPORT bumpkitTargets NAMESPACE bumpkit::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bumpkit)
# A static libbumpkit carries its private dependencies into the consumer's
# link (the export lists them as $<LINK_ONLY:...>), so the package config
# must find them; a shared one has them as DT_NEEDED entries and exports none.
get_target_property(library_type bumpkit TYPE)
if(library_type STREQUAL "STATIC_LIBRARY")
  set(BUMPKIT_STATIC_LIBRARY TRUE)
else()
  set(BUMPKIT_STATIC_LIBRARY FALSE)
endif()
configure_package_config_file(cmake/bumpkitConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/bumpkitConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bumpkit)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/bumpkitConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/bumpkitConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/bumpkitConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bumpkit)
