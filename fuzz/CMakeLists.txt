# libFuzzer harnesses for the code that parses untrusted data (fuzz/README.md).
# Configure with clang: -DCMAKE_CXX_COMPILER=clang++-14 -DBUMPKIT_FUZZ=ON
# (BUMPKIT_SANITIZE=ON too, for ASan + UBSan). Every target is also a ctest
# test, label "fuzz", that runs the harness for a short fixed budget on its
# seed corpus in testdata/fuzz/<name>/, with a fixed libFuzzer seed so that CI
# replays the same mutations every time (new findings come from longer local
# runs, then join the seeds as regression inputs).
set(BUMPKIT_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzz harness runs under ctest")

set(harnesses image_read format_guard polar_metadata lut_bin options manifest chain png_decode
              ktx2)
foreach(name IN LISTS harnesses)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE bumpkit::bumpkit)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  # A scratch corpus in the build tree grows from the committed seeds.
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  file(MAKE_DIRECTORY ${work})
  add_test(NAME fuzz_${name}
           COMMAND fuzz_${name} -seed=1 -max_total_time=${BUMPKIT_FUZZ_SECONDS} -rss_limit_mb=2048
                   -timeout=10 -print_final_stats=1 ${work}
                   ${PROJECT_SOURCE_DIR}/testdata/fuzz/${name})
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz TIMEOUT 600)
endforeach()
target_link_libraries(fuzz_manifest PRIVATE bumpkit_cli_objects)
target_link_libraries(fuzz_chain PRIVATE bumpkit_cli_objects)
