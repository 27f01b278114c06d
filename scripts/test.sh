#!/usr/bin/env bash
# Quick start, part 2: install the Debian packages, build everything with
# warnings as errors, and run the whole test suite (unit, golden, CLI,
# formatting). Then the same suite again under ASan + UBSan (clang 14), and
# each libFuzzer harness for a short fixed budget. This is what CI runs
# (.ci/run). BUMPKIT_SKIP_SANITIZERS=1 runs only the first stage.
#
#   scripts/test.sh --quick   the inner loop (a few minutes): build/ (Release,
#                             -Werror, no benchmarks), then the ctest labels
#                             unit, golden, format and python and the CLI tests but
#                             the hostile corpus, the determinism matrices,
#                             the bench sweeps and the install tests.
# Labels: unit, golden, cli, format, python, install, fuzz (ctest -L NAME).
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install-deps.sh
if [[ "${1:-}" == "--quick" ]]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DBUMPKIT_WERROR=ON \
    -DBUMPKIT_BUILD_BENCH=OFF
  cmake --build build
  ctest --test-dir build --output-on-failure --timeout 900 -j "$(nproc)" -L 'unit|golden|format|python'
  ctest --test-dir build --output-on-failure --timeout 900 -j "$(nproc)" -L cli \
    -E 'CliHostileCorpus|ByteIdentical|DepthFollowsTheInputUnlessAsked|^CliBench\.|KilledWhileWriting'
  exit 0
fi
cmake -S . -B build-ci -G Ninja -DCMAKE_BUILD_TYPE=Release -DBUMPKIT_WERROR=ON
cmake --build build-ci
ctest --test-dir build-ci --output-on-failure --timeout 900 -j "$(nproc)"

[[ "${BUMPKIT_SKIP_SANITIZERS:-0}" == 1 ]] && exit 0

# Stage 2: the whole suite under AddressSanitizer + UndefinedBehaviorSanitizer
# (any report fails the test: UBSan does not recover, ASan aborts), built with
# clang so the same build also carries the libFuzzer harnesses (fuzz/).
CXX=clang++-14 cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DBUMPKIT_SANITIZE=ON -DBUMPKIT_FUZZ=ON -DBUMPKIT_BUILD_BENCH=OFF \
  -DBUMPKIT_FUZZ_SECONDS="${BUMPKIT_FUZZ_SECONDS:-10}"
cmake --build build-sanitize
# intercept_tls_get_addr=0: clang 14's runtime records the dynamic TLS of
# dlopen'd libraries wrongly under glibc 2.36, and LeakSanitizer's exit scan
# then crashes on a garbage range ("Tracer caught signal 11", "DTLS 13 at
# 0x4aa2-0x800005ba4") in any run that loaded the OpenImageIO module (a PNG
# with a colour profile, a TGA). Leaks in TLS are all it stops checking.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1:intercept_tls_get_addr=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$PWD/tests/sanitizer/lsan.supp:print_suppressions=0"
# Every test but these, which stage 1 ran and which add no sanitizer coverage
# for their cost (CI must stay under 30 minutes on 2 cores): clang_format;
# the README examples (commands the CLI tests cover, at larger sizes);
# the determinism matrices that rerun the same code per thread count, SIMD
# setting and depth; the bench sweeps (timing loops); the decoders' format
# tour (OIIO is not instrumented); the SIGKILL test; the corpus runs of
# bench and forward polar (the other five subcommands read the same corpus);
# and the install tests (label install: CMake packaging, no sanitizer code).
skip='^clang_format$|^readme_examples$|ByteIdenticalForEveryThreadCount|DepthFollowsTheInputUnlessAsked'
skip+='|ReadsTgaTiffJpegExrAndDds|^CliBench\.|KilledWhileWriting|CliHostileCorpus\.EveryFile/(bench|polar)( |$)'
# The build-step matrices rerun the same chain code per option and per
# neutral option; their batch, Ninja and shard cases still run here.
skip+='|CliBuildSteps\.(EveryChangedOptionRebuilds|OutputNeutralOptionsLeaveTheBytesAlone)'
# Label python: the bindings are not built here (a module built with ASan
# loads into python only with LD_PRELOAD of the runtime); stage 1 ran them.
ctest --test-dir build-sanitize --output-on-failure --timeout 900 -j "$(nproc)" -LE 'fuzz|install|python' -E "$skip"
ctest --test-dir build-sanitize --output-on-failure -j "$(nproc)" -L fuzz
