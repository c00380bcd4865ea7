#!/usr/bin/env bash
# Quick start 2: install what is needed, build everything, run the whole test suite.
# Real-data tests read ../shared/data (or $CANYON_SHARED_DATA) and skip with a message when
# it is absent.
#   ./scripts/test.sh [CTEST ARGS]             Release build in build/, every test
#   ./scripts/test.sh --sanitize [CTEST ARGS]  the sanitizer build (below)
#
# --sanitize: a Debug build (-O1 -g, asserts and Eigen's and libstdc++'s checks live) with
# AddressSanitizer, LeakSanitizer and UndefinedBehaviorSanitizer in build-sanitize/, and the
# tests run there. Every error stops its test (UBSan does not recover). The system libraries
# (Fast DDS, Embree, TBB, OpenCV, assimp, Ceres) are not instrumented; the leaks reported inside
# them are suppressed by name in scripts/lsan.supp, and Fast DDS's mismatched delete (below) is
# not checked; nothing else. Without CTEST ARGS it runs the
# unit tests (-LE realdata: every test but those that read ../shared/data); CTEST ARGS replace
# that choice (e.g. -R 'gnss\.', or -L realdata for the real-data tests).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh"
if [ "${1:-}" != "--sanitize" ]; then
  "$root/scripts/build.sh"
  cd "$root/build"
  exec ctest --output-on-failure -j"$(nproc)" "$@"
fi
shift
if [ $# -eq 0 ]; then set -- -LE realdata; fi
out="$root/build-sanitize"
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
sanitizers="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
cmake -S "$root" -B "$out" -G Ninja -DCMAKE_BUILD_TYPE=Debug "${launcher[@]}" \
  -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g -D_GLIBCXX_ASSERTIONS" \
  -DCMAKE_CXX_FLAGS="$sanitizers" -DCMAKE_EXE_LINKER_FLAGS="$sanitizers" \
  -DCANYON_BUILD_BENCHMARKS=OFF >/dev/null
ninja -C "$out" -j"$(nproc)"
# new_delete_type_mismatch=0: Fast DDS 2.9.1's statistics readers (StatisticsReaderImpl, built
# into Debian's libfastrtps) are allocated as one type and deleted through RTPSReader's sized
# delete with another size, inside the library, on every DataReader deleted; ASan cannot
# suppress that report by library, so the check is off for the whole run.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_init_order=1:detect_stack_use_after_return=0:new_delete_type_mismatch=0"
export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
cd "$out"
exec ctest --output-on-failure -j"$(nproc)" "$@"
