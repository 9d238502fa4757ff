#!/usr/bin/env bash
# Fuzzes each target under libFuzzer for SECONDS (default 60): builds them with clang in
# build/fuzz (every library instrumented for coverage, ASan + UBSan; clang and libclang-rt-14-dev
# are installed first if missing), starts from the checked-in seed corpus tests/fuzz/corpus/<target>
# and keeps new inputs in build/fuzz/found/<target> (the checked-in corpus is only read). A crash
# leaves its input in build/fuzz/artifacts/<target>/ and makes the script fail. At the end it
# prints libFuzzer's final figures per target: executions, executions per second, coverage.
#   usage: bash tests/fuzz/run.sh [SECONDS]
set -euo pipefail

seconds=${1:-60}
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${VVT_FUZZ_BUILD_DIR:-$root/build/fuzz}
targets=(agent_message udp_frame json_body experiment_csv http_request)

if ! command -v clang++ >/dev/null ||
  ! compgen -G "/usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a" >/dev/null; then
  echo "run.sh: installing clang and libFuzzer (clang, libclang-rt-14-dev)"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq clang libclang-rt-14-dev
fi

cmake -S "$root" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=Sanitize -DVVT_SANITIZE=ON -DVVT_LIBFUZZER=ON -DVVT_WERROR=OFF \
  -DVVT_BUILD_BENCH=OFF -DVVT_UNITY=ON -DVVT_PCH=OFF >/dev/null
cmake --build "$build" -j "${VVT_FUZZ_JOBS:-2}" --target "${targets[@]/#/fuzz_}"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
summary=()
failed=0
for t in "${targets[@]}"; do
  mkdir -p "$build/found/$t" "$build/artifacts/$t"
  echo "run.sh: fuzzing $t for $seconds s"
  # -timeout: one input may take this long before it counts as a hang (generous: on a shared,
  # loaded machine a process can stall for seconds; a real hang still shows).
  if ! "$build/tests/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=30 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$build/artifacts/$t/" \
    "$build/found/$t" "$root/tests/fuzz/corpus/$t" >"$build/$t.log" 2>&1; then
    failed=1
    echo "run.sh: $t FAILED; input in $build/artifacts/$t/, log in $build/$t.log"
    grep -m 20 -E "ERROR|SUMMARY|fuzz property|terminate|#0 |#1 |#2 " "$build/$t.log" || true
  fi
  done_line=$(grep -E "^#[0-9]+[[:space:]]+DONE" "$build/$t.log" | tail -1 || true)
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$build/$t.log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$build/$t.log" | tail -1)
  cov=$(echo "$done_line" | sed -n 's/.*cov: \([0-9]*\).*/\1/p')
  ft=$(echo "$done_line" | sed -n 's/.* ft: \([0-9]*\).*/\1/p')
  corp=$(echo "$done_line" | sed -n 's/.* corp: \([^ ]*\).*/\1/p')
  summary+=("$t: ${runs:-?} executions in ${seconds} s, ${rate:-?} exec/s, cov ${cov:-?} edges, ft ${ft:-?}, corpus ${corp:-?}")
done
echo
printf '%s\n' "${summary[@]}"
exit $failed
