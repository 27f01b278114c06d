# A project that uses bumpkit: find_package() of an installed bumpkit, or,
# with BUMPKIT_IN_TREE, the bumpkit::bumpkit of a parent that
# add_subdirectory()s the source tree (../parent). Driven by
# ../run_install_test.cmake, which passes BUMPKIT_EXPECTED_VERSION and
# BUMPKIT_EXPECTED_TYPE (STATIC_LIBRARY or SHARED_LIBRARY).
cmake_minimum_required(VERSION 3.25)
project(bumpkit_consumer LANGUAGES CXX)

if(NOT BUMPKIT_IN_TREE)
  find_package(bumpkit ${BUMPKIT_EXPECTED_VERSION} EXACT REQUIRED CONFIG)
  message(STATUS "bumpkit ${bumpkit_VERSION} from ${bumpkit_DIR}")
  if(BUMPKIT_EXPECTED_PREFIX)
    string(FIND "${bumpkit_DIR}" "${BUMPKIT_EXPECTED_PREFIX}/" at)
    if(NOT at EQUAL 0)
      message(FATAL_ERROR "found bumpkit in ${bumpkit_DIR}, not under ${BUMPKIT_EXPECTED_PREFIX}")
    endif()
  endif()
endif()

get_target_property(type bumpkit::bumpkit TYPE)
if(NOT type STREQUAL BUMPKIT_EXPECTED_TYPE)
  message(FATAL_ERROR "bumpkit::bumpkit is a ${type}, expected ${BUMPKIT_EXPECTED_TYPE}")
endif()
# A shared libbumpkit brings its image libraries along itself: its package
# must not make the consumer find them.
if(NOT BUMPKIT_IN_TREE AND type STREQUAL "SHARED_LIBRARY" AND TARGET PkgConfig::OIIO)
  message(FATAL_ERROR "the shared bumpkit package looked for its private dependencies")
endif()

add_executable(bumpkit_consumer main.cpp)
target_link_libraries(bumpkit_consumer PRIVATE bumpkit::bumpkit)
target_compile_definitions(bumpkit_consumer PRIVATE
                           BUMPKIT_EXPECTED_VERSION="${BUMPKIT_EXPECTED_VERSION}"
                           BUMPKIT_CONSUMER_DIR="${CMAKE_CURRENT_BINARY_DIR}")
