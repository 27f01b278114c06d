# ctest -R clang_format: fails when any tracked C++ file differs from what
# clang-format (configured by .clang-format) would write. Fix with
#   clang-format -i $(git ls-files '*.cpp' '*.hpp')
file(GLOB_RECURSE files
  ${SOURCE_DIR}/src/*.cpp ${SOURCE_DIR}/src/*.hpp
  ${SOURCE_DIR}/include/*.hpp ${SOURCE_DIR}/cli/*.cpp ${SOURCE_DIR}/cli/*.hpp
  ${SOURCE_DIR}/tests/*.cpp ${SOURCE_DIR}/tests/*.hpp
  ${SOURCE_DIR}/fuzz/*.cpp ${SOURCE_DIR}/fuzz/*.hpp
  ${SOURCE_DIR}/python/*.cpp ${SOURCE_DIR}/python/*.hpp)
set(bad "")
foreach(f IN LISTS files)
  execute_process(COMMAND ${CLANG_FORMAT} --style=file --dry-run --Werror ${f}
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
  if(NOT rc EQUAL 0)
    list(APPEND bad ${f})
  endif()
endforeach()
if(bad)
  string(REPLACE ";" "\n  " bad "${bad}")
  message(FATAL_ERROR "clang-format would change:\n  ${bad}\nRun: clang-format -i <files>")
endif()
