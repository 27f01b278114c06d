find_package(GTest REQUIRED)
include(GoogleTest)

# Support code shared by the suites: running the CLI, temp folders, testdata.
add_library(bumpkit_test_support STATIC support/run.cpp support/contract.cpp support/fit.cpp)
target_include_directories(bumpkit_test_support PUBLIC support)
target_compile_definitions(bumpkit_test_support PUBLIC
  BUMPKIT_EXE="$<TARGET_FILE:bumpkit_cli>"
  BUMPKIT_TESTDATA="${PROJECT_SOURCE_DIR}/testdata"
  BUMPKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bumpkit_test_support PUBLIC bumpkit::bumpkit GTest::gtest bumpkit_warnings)

# Tier 1: analytic unit tests of the library.
add_executable(bumpkit_unit_tests
  unit/test_astc.cpp
  unit/test_atomic_file_writer.cpp
  unit/test_bcn.cpp
  unit/test_bench.cpp
  unit/test_blend.cpp
  unit/test_compare.cpp
  unit/test_conventions.cpp
  unit/test_convert.cpp
  unit/test_format_guard.cpp
  unit/test_height_stream.cpp
  unit/test_height_to_normal.cpp
  unit/test_io.cpp
  unit/test_io_reliability.cpp
  unit/test_io_exr.cpp
  unit/test_json_writer.cpp
  unit/test_lut.cpp
  unit/test_mip.cpp
  unit/test_png_codec.cpp
  unit/test_pipeline_fast.cpp
  unit/test_polar.cpp
  unit/test_shade.cpp
  unit/test_shade_auto.cpp
  unit/test_shade_table.cpp
  unit/test_synth.cpp
  unit/test_texture.cpp
  unit/test_to_height.cpp
  unit/test_validate.cpp
)
target_link_libraries(bumpkit_unit_tests PRIVATE bumpkit_test_support GTest::gtest_main)
# White-box tests of internal pieces (format_guard.hpp).
target_include_directories(bumpkit_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
# test_io_reliability.cpp, test_io_exr.cpp and test_png_codec.cpp compare
# bumpkit's reads and writes with OpenImageIO's own; test_png_codec.cpp also
# checks its output with zlib and libdeflate.
target_link_libraries(bumpkit_unit_tests PRIVATE PkgConfig::OIIO PkgConfig::ZLIB PkgConfig::LIBDEFLATE)
add_dependencies(bumpkit_unit_tests bumpkit_cli)
gtest_discover_tests(bumpkit_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# Tier 2: golden images compared by stated metrics and tolerances.
add_executable(bumpkit_golden_tests golden/test_golden.cpp golden/test_golden_shade.cpp)
target_link_libraries(bumpkit_golden_tests PRIVATE bumpkit_test_support GTest::gtest_main)
add_dependencies(bumpkit_golden_tests bumpkit_cli)
gtest_discover_tests(bumpkit_golden_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS golden)

# Tier 3: the CLI end to end, including every bad input.
add_executable(bumpkit_cli_tests cli/test_cli_from_height.cpp cli/test_cli_bad_input.cpp
  cli/test_cli_polar_lut.cpp cli/test_cli_shade.cpp cli/test_cli_shade_table.cpp cli/test_cli_bench.cpp
  cli/test_cli_chain.cpp cli/test_cli_batch.cpp
  cli/test_cli_hostile.cpp cli/test_cli_compare.cpp
  cli/test_cli_convert.cpp cli/test_cli_mip.cpp
  cli/test_cli_validate.cpp cli/test_cli_to_height.cpp
  cli/test_cli_build_steps.cpp cli/test_cli_process.cpp cli/test_cli_values.cpp
  cli/test_cli_codec_module.cpp cli/test_cli_encode.cpp cli/test_cli_astc.cpp)
target_link_libraries(bumpkit_cli_tests PRIVATE bumpkit_test_support GTest::gtest_main)
# test_cli_codec_module.cpp reads the dynamic sections of these.
target_compile_definitions(bumpkit_cli_tests PRIVATE
  BUMPKIT_LIBRARY_FILE="$<TARGET_FILE:bumpkit>"
  BUMPKIT_OIIO_MODULE_FILE="$<TARGET_FILE:bumpkit_oiio>")
add_dependencies(bumpkit_cli_tests bumpkit_cli)
gtest_discover_tests(bumpkit_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cli)

# Tier 1 for the command line's own logic (batch plan, scheduler, keys),
# linked with the CLI's objects.
add_executable(bumpkit_cli_unit_tests cli_unit/test_batch_parts.cpp)
target_link_libraries(bumpkit_cli_unit_tests PRIVATE bumpkit_cli_objects bumpkit_test_support
                      GTest::gtest_main)
gtest_discover_tests(bumpkit_cli_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# Every `bumpkit ...` command in README.md's code blocks, run in order in a
# scratch folder (scripts/readme-examples.sh): no example can break unseen.
if(BUMPKIT_BUILD_CLI)
  add_test(NAME readme_examples
           COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/readme-examples.sh $<TARGET_FILE:bumpkit_cli>
                   ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/testdata)
  set_tests_properties(readme_examples PROPERTIES LABELS cli TIMEOUT 600)
endif()

# Repository checks: formatting of every C++ file.
find_program(CLANG_FORMAT NAMES clang-format clang-format-14)
if(CLANG_FORMAT)
  add_test(NAME clang_format
           COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${CLANG_FORMAT} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -P ${PROJECT_SOURCE_DIR}/cmake/check_format.cmake)
  set_tests_properties(clang_format PROPERTIES LABELS format)
endif()

if(BUMPKIT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(bumpkit_bench bench/bench_from_height.cpp bench/bench_polar.cpp
    bench/bench_shade.cpp bench/bench_mip.cpp bench/bench_check.cpp bench/bench_convert_blend.cpp
    bench/bench_to_height.cpp bench/bench_png.cpp bench/bench_pipeline.cpp bench/bench_shade_table.cpp
    bench/bench_bcn.cpp
    bench/main.cpp)
  target_link_libraries(bumpkit_bench PRIVATE bumpkit::bumpkit benchmark::benchmark bumpkit_warnings)
  # bench_png.cpp: the internal PNG codec (src/) against OpenImageIO's PNG.
  target_include_directories(bumpkit_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(bumpkit_bench PRIVATE PkgConfig::OIIO)
  # bench_bcn.cpp: a real map from testdata (support/byte_image.hpp).
  target_include_directories(bumpkit_bench PRIVATE support)
  target_compile_definitions(bumpkit_bench PRIVATE BUMPKIT_TESTDATA="${PROJECT_SOURCE_DIR}/testdata")
endif()

# The accuracy tables of docs/accuracy.md (deterministic).
add_executable(bumpkit_accuracy bench/accuracy.cpp)
target_link_libraries(bumpkit_accuracy PRIVATE bumpkit::bumpkit bumpkit_warnings)

# The BCn tables (ratio to the exhaustive optimum, angular error) on testdata's
# real maps: build/tests/bumpkit_bcn_accuracy.
add_executable(bumpkit_bcn_accuracy bench/bcn_accuracy.cpp)
target_link_libraries(bumpkit_bcn_accuracy PRIVATE bumpkit::bumpkit bumpkit_warnings)
target_include_directories(bumpkit_bcn_accuracy PRIVATE ${PROJECT_SOURCE_DIR}/src support)
target_compile_definitions(bumpkit_bcn_accuracy PRIVATE BUMPKIT_TESTDATA="${PROJECT_SOURCE_DIR}/testdata")
# The ASTC rows (angular error, bytes per texel, encode Mpx/s on 2 threads):
# build/tests/bumpkit_astc_accuracy [runs, default 3].
add_executable(bumpkit_astc_accuracy bench/astc_accuracy.cpp)
target_link_libraries(bumpkit_astc_accuracy PRIVATE bumpkit::bumpkit bumpkit_warnings)
target_include_directories(bumpkit_astc_accuracy PRIVATE support)
target_compile_definitions(bumpkit_astc_accuracy PRIVATE BUMPKIT_TESTDATA="${PROJECT_SOURCE_DIR}/testdata")

# The CMake package and add_subdirectory() use (tests/install/): label
# "install". install_static installs this build tree into a scratch prefix and
# builds a consumer with find_package(bumpkit); install_shared builds a
# shared, library-only bumpkit inside a parent project (one more library build:
# on one core, ccache-launched when ccache exists) and installs that.
find_program(BUMPKIT_CCACHE ccache)
set(bumpkit_install_launcher ${CMAKE_CXX_COMPILER_LAUNCHER})
if(NOT bumpkit_install_launcher AND BUMPKIT_CCACHE)
  set(bumpkit_install_launcher ${BUMPKIT_CCACHE})
endif()
foreach(mode IN ITEMS static shared)
  add_test(NAME install_${mode}
           COMMAND ${CMAKE_COMMAND} -DMODE=${mode} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install
                   -DGENERATOR=${CMAKE_GENERATOR} -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                   "-DLAUNCHER=${bumpkit_install_launcher}" -DVERSION=${PROJECT_VERSION} -DJOBS=1
                   -P ${PROJECT_SOURCE_DIR}/tests/install/run_install_test.cmake)
  set_tests_properties(install_${mode} PROPERTIES LABELS install TIMEOUT 900)
endforeach()
