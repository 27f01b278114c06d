# Python bindings (issue 18): the package `bumpkit` = bumpkit/__init__.py and
# bumpkit/_errors.py (the Error hierarchy), the compiled bumpkit/_bumpkit
# (pybind11), and the type stubs _bumpkit.pyi + py.typed beside them. The
# build tree's ${CMAKE_CURRENT_BINARY_DIR} is an importable PYTHONPATH entry.
# NO_EXTRAS: no LTO (its link-time warnings, and the library is not LTO-built)
pybind11_add_module(bumpkit_python MODULE NO_EXTRAS
  src/module.cpp src/common.cpp src/bind_io.cpp src/bind_height.cpp src/bind_normals.cpp
  src/bind_shade.cpp src/bind_checks.cpp src/bind_bcn.cpp)
target_link_libraries(bumpkit_python PRIVATE bumpkit::bumpkit)
target_compile_features(bumpkit_python PRIVATE cxx_std_20)
bumpkit_compile_only(bumpkit_python bumpkit_warnings)
set(bumpkit_python_package ${CMAKE_CURRENT_BINARY_DIR}/bumpkit)
set_target_properties(bumpkit_python PROPERTIES
  OUTPUT_NAME _bumpkit
  LIBRARY_OUTPUT_DIRECTORY ${bumpkit_python_package})
set(bumpkit_python_files __init__.py _errors.py _bumpkit.pyi py.typed)
foreach(f IN LISTS bumpkit_python_files)
  configure_file(bumpkit/${f} ${bumpkit_python_package}/${f} COPYONLY)
endforeach()

# Where Debian's python3 looks: /usr/lib/python3/dist-packages for the
# prefix /usr, <prefix>/lib/python3.X/dist-packages for /usr/local (and any
# other prefix, which then needs PYTHONPATH=<prefix>/lib/python3.X/dist-packages).
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(bumpkit_python_dir_default lib/python3/dist-packages)
else()
  set(bumpkit_python_dir_default
      lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
endif()
set(BUMPKIT_PYTHON_INSTALL_DIR ${bumpkit_python_dir_default} CACHE STRING
    "Install folder of the bumpkit Python package (relative to the prefix)")
# A shared libbumpkit (BUILD_SHARED_LIBS) is found from the module's folder.
file(RELATIVE_PATH bumpkit_python_to_libdir
     /prefix/${BUMPKIT_PYTHON_INSTALL_DIR}/bumpkit /prefix/${CMAKE_INSTALL_LIBDIR})
set_target_properties(bumpkit_python PROPERTIES INSTALL_RPATH "$ORIGIN/${bumpkit_python_to_libdir}")
install(TARGETS bumpkit_python LIBRARY DESTINATION ${BUMPKIT_PYTHON_INSTALL_DIR}/bumpkit)
list(TRANSFORM bumpkit_python_files PREPEND bumpkit/)
install(FILES ${bumpkit_python_files} DESTINATION ${BUMPKIT_PYTHON_INSTALL_DIR}/bumpkit)

# pytest suites of tests/python/ (label python), one ctest test per file,
# against this build tree: PYTHONPATH is this folder, BUMPKIT_CLI the built
# tool the equivalence tests compare with; each file has its own scratch
# folder (--basetemp), so parallel ctest runs never share one.
if(BUMPKIT_BUILD_TESTS)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/pytest)  # pytest makes no parents
  file(GLOB bumpkit_python_tests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/python/test_*.py)
  foreach(test_file IN LISTS bumpkit_python_tests)
    get_filename_component(test_name ${test_file} NAME_WE)
    add_test(NAME python_${test_name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest/${test_name} ${test_file}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/tests/python)
    set_tests_properties(python_${test_name} PROPERTIES LABELS python TIMEOUT 120
      ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};BUMPKIT_CLI=$<TARGET_FILE:bumpkit_cli>;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()

# The C++ baseline of the binding benchmark (tests/python/bench_from_height.py):
# build/python/bumpkit_py_baseline.
if(BUMPKIT_BUILD_TESTS)
  add_executable(bumpkit_py_baseline ${PROJECT_SOURCE_DIR}/tests/bench/python_from_height_baseline.cpp)
  target_link_libraries(bumpkit_py_baseline PRIVATE bumpkit::bumpkit bumpkit_warnings)
endif()
