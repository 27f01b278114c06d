# A parent project that add_subdirectory()s the bumpkit source tree
# (BUMPKIT_SOURCE_DIR) and links bumpkit::bumpkit, configured with no build
# type and no bumpkit options but those the driver passes
# (../run_install_test.cmake): bumpkit must leave the parent's build type
# alone and add no tests, benchmarks, fuzzers or warnings-as-errors.
cmake_minimum_required(VERSION 3.25)
project(bumpkit_parent LANGUAGES CXX)

set(build_type_before "${CMAKE_BUILD_TYPE}")
add_subdirectory(${BUMPKIT_SOURCE_DIR} bumpkit)

set(problems "")
if(NOT "${CMAKE_BUILD_TYPE}" STREQUAL "${build_type_before}")
  list(APPEND problems "CMAKE_BUILD_TYPE became '${CMAKE_BUILD_TYPE}'")
endif()
foreach(option IN ITEMS BUMPKIT_BUILD_TESTS BUMPKIT_BUILD_BENCH BUMPKIT_FUZZ BUMPKIT_WERROR)
  if(${option})
    list(APPEND problems "${option} is ON")
  endif()
endforeach()
foreach(target IN ITEMS bumpkit_unit_tests bumpkit_golden_tests bumpkit_cli_tests
                        bumpkit_bench bumpkit_accuracy bumpkit_test_support)
  if(TARGET ${target})
    list(APPEND problems "target ${target} exists")
  endif()
endforeach()
if(NOT BUMPKIT_BUILD_CLI AND TARGET bumpkit_cli)
  list(APPEND problems "BUMPKIT_BUILD_CLI=OFF but target bumpkit_cli exists")
endif()
get_property(subdirs DIRECTORY ${BUMPKIT_SOURCE_DIR} PROPERTY SUBDIRECTORIES)
foreach(dir IN LISTS subdirs)
  if(dir MATCHES "/(tests|fuzz)$")
    list(APPEND problems "bumpkit added ${dir}")
  endif()
endforeach()
get_target_property(warning_flags bumpkit_warnings INTERFACE_COMPILE_OPTIONS)
if("-Werror" IN_LIST warning_flags)
  list(APPEND problems "bumpkit_warnings carries -Werror")
endif()
if(problems)
  string(REPLACE ";" "\n  " problems "${problems}")
  message(FATAL_ERROR "add_subdirectory(bumpkit) changed the parent's build:\n  ${problems}")
endif()

# The parent's own program on bumpkit::bumpkit (the consumer of ../consumer).
set(BUMPKIT_IN_TREE ON)
add_subdirectory(../consumer consumer)
