# Warning flags live in one INTERFACE target that every bumpkit target links.
add_library(bumpkit_warnings INTERFACE)
target_compile_options(bumpkit_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
  -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
# clang's -Wdouble-promotion also flags exact float -> double initializations
# (`const double x = p[0];`, over 100 in the float64 references); gcc's, which
# the -Werror CI build runs, flags the promotions that matter (float operands
# in double arithmetic), so clang builds (sanitizers, fuzzing) leave it to gcc.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  target_compile_options(bumpkit_warnings INTERFACE -Wno-double-promotion)
endif()
if(BUMPKIT_WERROR)
  target_compile_options(bumpkit_warnings INTERFACE -Werror)
endif()

# Numerics: no FMA contraction and no fast-math anywhere, so the AVX2 and the
# baseline x86-64 code paths give bit-identical results (goldens depend on it).
# -fno-math-errno and -fno-trapping-math change no result (bumpkit reads
# neither errno nor FP exception flags); they let branch-free selects around
# sqrt and division vectorize.
add_library(bumpkit_numerics INTERFACE)
target_compile_options(bumpkit_numerics INTERFACE -ffp-contract=off -fno-math-errno -fno-trapping-math)

if(BUMPKIT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(BUMPKIT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BUMPKIT_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  # Coverage instrumentation everywhere; only the harnesses link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# bumpkit_compile_only(<target> <dependency>...): compiles <target> with the
# usage requirements (include directories, definitions, options) of each
# dependency without linking it; for the build-only flag sets above and for
# header-only glm. A PRIVATE link of a static library is exported as
# $<LINK_ONLY:dependency> (so a consumer would need glm's package), and with
# $<BUILD_INTERFACE:dependency> as an empty $<LINK_ONLY:>.
function(bumpkit_compile_only target)
  foreach(dep IN LISTS ARGN)
    target_include_directories(${target} SYSTEM PRIVATE
                               $<TARGET_PROPERTY:${dep},INTERFACE_INCLUDE_DIRECTORIES>)
    target_compile_definitions(${target} PRIVATE
                               $<TARGET_PROPERTY:${dep},INTERFACE_COMPILE_DEFINITIONS>)
    target_compile_options(${target} PRIVATE $<TARGET_PROPERTY:${dep},INTERFACE_COMPILE_OPTIONS>)
  endforeach()
endfunction()
