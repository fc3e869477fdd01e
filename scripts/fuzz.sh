#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz (loaders and, with fuzz-cli, every
# program's command-line parser) with clang (the libraries instrumented with
# -fsanitize=fuzzer-no-link,address,undefined) and runs each for SECONDS on a scratch
# copy of its seed corpus (tests/fuzz/corpus/<target>/, never modified), plus its saved
# reproducers (tests/fuzz/regressions/<target>/). Fails if any target finds a crash, a
# leak, undefined behaviour, a timeout or a broken loader promise (tests/fuzz/oracles.h);
# the input is then left in OUT/<target>/ as crash-*, leak-*, timeout-* or oom-*.
#
#   scripts/fuzz.sh [SECONDS] [TARGET...]     (default 60 s, every target)
# Environment: FUZZ_BUILD (build folder, default build/fuzz), FUZZ_OUT (where
# the scratch corpora, logs and findings go, default FUZZ_BUILD/runs), JOBS (build
# parallelism, default 2), FUZZ_KEEP_CORPUS=1 keeps the grown corpora in FUZZ_OUT,
# FUZZ_SEED=N fixes libFuzzer's random seed (CI pins one, so that a CI finding replays
# here with the same command; unset, every run explores afresh).
# Exit status: 0 nothing found, 1 a finding, 2 bad usage or build failure.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

seconds="${1:-60}"
[[ $# -gt 0 ]] && shift
[[ "$seconds" =~ ^[0-9]+$ && "$seconds" -ge 1 ]] ||
  { echo "fuzz.sh: SECONDS must be a whole number >= 1, got '$seconds'" >&2; exit 2; }
all_targets=(fuzz-mesh fuzz-creature fuzz-gait fuzz-scene fuzz-cli)
targets=("$@")
[[ ${#targets[@]} -eq 0 ]] && targets=("${all_targets[@]}")
for t in "${targets[@]}"; do
  [[ " ${all_targets[*]} " == *" $t "* ]] ||
    { echo "fuzz.sh: unknown target '$t' (known: ${all_targets[*]})" >&2; exit 2; }
done
command -v clang++ >/dev/null ||
  { echo "fuzz.sh: clang++ not found (apt-get install clang libclang-rt-14-dev)" >&2; exit 2; }

build="${FUZZ_BUILD:-$root/build/fuzz}"
out="${FUZZ_OUT:-$build/runs}"
jobs="${JOBS:-2}"
san="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"

mkdir -p "$build" "$out"
# Absolute: the targets run from inside their scratch folders.
build="$(cd "$build" && pwd)"
out="$(cd "$out" && pwd)"
if ! cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DTARSUS_FUZZ=ON \
    -DTARSUS_BUILD_APPS=OFF -DTARSUS_BUILD_TESTS=ON -DTARSUS_BUILD_BENCHMARKS=OFF \
    "-DCMAKE_CXX_FLAGS=$san" "-DCMAKE_C_FLAGS=$san" >"$build/configure.log" 2>&1; then
  cat "$build/configure.log" >&2
  echo "fuzz.sh: configure failed" >&2
  exit 2
fi
cmake --build "$build" -j "$jobs" --target "${targets[@]}" >/dev/null ||
  { echo "fuzz.sh: build failed (cmake --build $build --target ${targets[*]})" >&2; exit 2; }

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:allocator_may_return_null=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
found=0
summary=()
for t in "${targets[@]}"; do
  dir="$out/$t"
  rm -rf "$dir"
  mkdir -p "$dir/corpus"
  cp -r "$root/tests/fuzz/corpus/$t/." "$dir/corpus/"
  seeds=("$dir/corpus")
  [[ -d "$root/tests/fuzz/regressions/$t" ]] && seeds+=("$root/tests/fuzz/regressions/$t")
  echo "fuzz.sh: $t for $seconds s${FUZZ_SEED:+, seed $FUZZ_SEED}"
  rc=0
  # -timeout: one input taking over 10 s is a hang; -rss_limit_mb: a lying header that
  # allocates gigabytes is a finding (oom-*).
  seed_flag=()
  [[ -n "${FUZZ_SEED:-}" ]] && seed_flag=(-seed="$FUZZ_SEED")
  # A dictionary (tests/fuzz/<target>.dict: fuzz-cli's flags and names), when there is one.
  [[ -f "$root/tests/fuzz/$t.dict" ]] && seed_flag+=(-dict="$root/tests/fuzz/$t.dict")
  (cd "$dir" && "$build/fuzz/$t" "${seed_flag[@]}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -max_len=65536 -print_final_stats=1 "${seeds[@]}" >"$dir/log.txt" 2>&1) || rc=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$dir/log.txt" | grep -o '[0-9]*$' || echo "?")
  cov=$(grep -o 'cov: [0-9]*' "$dir/log.txt" | tail -1 | grep -o '[0-9]*' || echo "?")
  units=$(find "$dir/corpus" -type f | wc -l)
  findings=$(find "$dir" -maxdepth 1 \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' \
                 -o -name 'oom-*' \) | wc -l)
  if [[ $rc -ne 0 || $findings -ne 0 ]]; then
    found=1
    summary+=("$t: FOUND a problem (exit $rc, $findings input(s) in $dir); log: $dir/log.txt")
    grep -m3 -E 'ERROR: |tarsus fuzz oracle|SUMMARY: ' "$dir/log.txt" | sed 's/^/    /' || true
  else
    summary+=("$t: $execs executions in $seconds s, coverage $cov, corpus $units inputs, no finding")
  fi
  [[ "${FUZZ_KEEP_CORPUS:-0}" == 1 ]] || rm -rf "$dir/corpus"
done
echo "fuzz.sh summary:"
printf '  %s\n' "${summary[@]}"
exit $found
