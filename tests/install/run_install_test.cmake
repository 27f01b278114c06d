# ctest driver of the install tests (label "install"; tests/CMakeLists.txt):
#   cmake -DMODE=static|shared -DSOURCE_DIR=<bumpkit> -DBUILD_DIR=<its build>
#         -DWORK_DIR=<scratch> -DGENERATOR=<gen> -DCXX_COMPILER=<c++>
#         -DLAUNCHER=<ccache or empty> -DVERSION=<x.y.z> [-DJOBS=<n>]
#         -P run_install_test.cmake
# static: `cmake --install` of the build the tests run from into a temporary
#   prefix; its bin/bumpkit --version; then consumer/ configured against that
#   prefix with find_package(bumpkit), built and run.
# shared: parent/ add_subdirectory()s the source tree with
#   BUILD_SHARED_LIBS=ON BUMPKIT_BUILD_CLI=OFF and nothing else (so it checks
#   that bumpkit adds no tests, benchmarks or -Werror to a parent, and leaves
#   its build type alone), builds libbumpkit.so and the in-tree consumer and
#   runs it; then installs that build tree and runs consumer/ against it.
cmake_minimum_required(VERSION 3.25)
foreach(var IN ITEMS MODE SOURCE_DIR BUILD_DIR WORK_DIR GENERATOR CXX_COMPILER VERSION)
  if("${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_install_test.cmake: -D${var}= is missing")
  endif()
endforeach()

# Runs a command; any failure ends the test with its output.
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " cmd "${ARGN}")
    message(FATAL_ERROR "${what} failed (${rc}): ${cmd}\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

set(tools -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX_COMPILER})
if(LAUNCHER)
  list(APPEND tools -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()

set(jobs "")
if(JOBS)
  set(jobs --parallel ${JOBS})
endif()

# Configures, builds and runs consumer/ against the bumpkit installed in prefix.
function(consume prefix type)
  set(build ${prefix}-consumer)
  run("configuring the consumer" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install/consumer
      -B ${build} ${tools} -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
      -DBUMPKIT_EXPECTED_VERSION=${VERSION} -DBUMPKIT_EXPECTED_TYPE=${type}
      -DBUMPKIT_EXPECTED_PREFIX=${prefix})
  run("building the consumer" ${CMAKE_COMMAND} --build ${build} ${jobs})
  run("running the consumer" ${build}/bumpkit_consumer)
  message(STATUS "consumer (${type}): ${run_output}")
endfunction()

set(dir ${WORK_DIR}/${MODE})
file(REMOVE_RECURSE ${dir})
file(MAKE_DIRECTORY ${dir})
set(prefix ${dir}/prefix)

if(MODE STREQUAL "static")
  run("installing ${BUILD_DIR}" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
  if(NOT EXISTS ${prefix}/include/bumpkit/version.hpp)
    message(FATAL_ERROR "the install has no include/bumpkit/version.hpp")
  endif()
  if(NOT EXISTS ${prefix}/lib/bumpkit/bumpkit_oiio.so)
    message(FATAL_ERROR "the install has no lib/bumpkit/bumpkit_oiio.so (the OpenImageIO module)")
  endif()
  run("the installed tool" ${prefix}/bin/bumpkit --version)
  if(NOT run_output MATCHES "^bumpkit ${VERSION}")
    message(FATAL_ERROR "bin/bumpkit --version printed '${run_output}', expected 'bumpkit ${VERSION}'")
  endif()
  consume(${prefix} STATIC_LIBRARY)
elseif(MODE STREQUAL "shared")
  set(build ${dir}/parent)
  run("configuring the parent project" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install/parent
      -B ${build} ${tools} -DBUMPKIT_SOURCE_DIR=${SOURCE_DIR} -DBUILD_SHARED_LIBS=ON
      -DBUMPKIT_BUILD_CLI=OFF -DBUMPKIT_EXPECTED_VERSION=${VERSION}
      -DBUMPKIT_EXPECTED_TYPE=SHARED_LIBRARY)
  if(EXISTS ${build}/build.ninja)
    file(READ ${build}/build.ninja ninja)
    if(ninja MATCHES "-Werror")
      message(FATAL_ERROR "the parent's build compiles with -Werror")
    endif()
  endif()
  run("building the parent project" ${CMAKE_COMMAND} --build ${build} ${jobs})
  run("running the parent's consumer" ${build}/consumer/bumpkit_consumer)
  message(STATUS "in-tree consumer: ${run_output}")

  run("installing ${build}" ${CMAKE_COMMAND} --install ${build} --prefix ${prefix})
  string(REGEX MATCH "^[0-9]+\\.[0-9]+" soversion "${VERSION}")
  foreach(name IN ITEMS libbumpkit.so libbumpkit.so.${soversion} libbumpkit.so.${VERSION})
    if(NOT EXISTS ${prefix}/lib/${name})
      message(FATAL_ERROR "the shared install has no lib/${name}")
    endif()
  endforeach()
  find_program(READELF readelf)
  if(READELF)
    run("readelf" ${READELF} -d ${prefix}/lib/libbumpkit.so.${VERSION})
    if(NOT run_output MATCHES "soname: \\[libbumpkit\\.so\\.${soversion}\\]")
      message(FATAL_ERROR "libbumpkit.so.${VERSION} lacks SONAME libbumpkit.so.${soversion}:\n${run_output}")
    endif()
  endif()
  if(NOT EXISTS ${prefix}/lib/bumpkit/bumpkit_oiio.so)
    message(FATAL_ERROR "the shared install has no lib/bumpkit/bumpkit_oiio.so (the OpenImageIO module)")
  endif()
  if(EXISTS ${prefix}/bin/bumpkit OR EXISTS ${prefix}/lib/libbumpkit.a)
    message(FATAL_ERROR "BUMPKIT_BUILD_CLI=OFF BUILD_SHARED_LIBS=ON installed more than the library")
  endif()
  consume(${prefix} SHARED_LIBRARY)
else()
  message(FATAL_ERROR "MODE must be static or shared, not '${MODE}'")
endif()
