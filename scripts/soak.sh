#!/usr/bin/env bash
# Soak test of tarsus-sim: N creatures for S simulated seconds on the
# playground scene (its moving platform, roller and sweeper move all along), then:
#   - no NaN (report metrics.nan_count == 0);
#   - no creature lost: the report's lost_count (tarsus-sim checks every body at every
#     timeline sample: finite, inside the terrain's bounds, no terrain above it) is 0
#     and, unless --no-trace, every body segment and leg joint of every frame is finite,
#     inside the terrain's square and not below it (from the --record file), and the report's
#     deepest penetration (feet and leg joints below the surface) under
#     --max-penetration-mm (default 1000: a leg a metre deep is a creature lost; more
#     than 50 mm is printed as a note, a locomotion quality problem);
#   - memory flat after warm-up: resident set size at 1/10 of the simulated time and at
#     its end within 5 % (tarsus-sim's report timeline; the script also samples /proc
#     while it runs, as a cross-check it prints).
# The record is written in a second, identical run (same seed: the pose hash must
# match), so that its buffers do not count in the memory check.
#
#   scripts/soak.sh [--sim PATH] [--creatures N] [--seconds S] [--threads T]
#                   [--out DIR] [--result FILE.json] [--no-trace]
#                   [--max-penetration-mm MM] [--rss-tolerance PCT]
# Defaults: build/release/bin/tarsus-sim, 48 creatures, 60 s, all cores, a temporary
# folder. Exit status 0 when every check passes, 1 when one fails, 2 on bad usage.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

sim="$root/build/release/bin/tarsus-sim"
creatures=48
seconds=60
threads=""
out=""
result=""
trace=1
max_pen_mm=1000
note_pen_mm=50
rss_tol=5
usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "${BASH_SOURCE[0]}"; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --sim) sim="$2"; shift 2 ;;
    --creatures) creatures="$2"; shift 2 ;;
    --seconds) seconds="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --result) result="$2"; shift 2 ;;
    --no-trace) trace=0; shift ;;
    --max-penetration-mm) max_pen_mm="$2"; shift 2 ;;
    --rss-tolerance) rss_tol="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "soak.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ -x "$sim" ]] || { echo "soak.sh: no tarsus-sim at '$sim' (build it, or pass --sim)" >&2; exit 2; }
[[ "$creatures" =~ ^[0-9]+$ && "$creatures" -ge 8 ]] ||
  { echo "soak.sh: --creatures must be a whole number >= 8, got '$creatures'" >&2; exit 2; }
[[ "$seconds" =~ ^[0-9]+([.][0-9]+)?$ ]] ||
  { echo "soak.sh: --seconds must be a positive number, got '$seconds'" >&2; exit 2; }
if [[ -z "$out" ]]; then out="$(mktemp -d)"; fi
mkdir -p "$out"
scene="$root/assets/scenes/playground.json"
export TARSUS_ASSETS="${TARSUS_ASSETS:-$root/assets}"

# The playground has 8 spawn groups; --count sets the size of each.
groups=8
per_group=$(( (creatures + groups - 1) / groups ))
args=(--scene "$scene" --count "$per_group" --seconds "$seconds")
[[ -n "$threads" ]] && args+=(--threads "$threads")

# Runs tarsus-sim in the background and samples its RSS every 0.2 s into $2.
# Prints nothing; the report goes to $1.
run_sampled() {
  local report="$1" samples="$2"
  shift 2
  local start
  start=$(date +%s.%N)
  "$sim" "${args[@]}" --json "$report" "$@" >"$report.stdout" 2>"$report.stderr" &
  local pid=$!
  : >"$samples"
  while kill -0 "$pid" 2>/dev/null; do
    local rss
    rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
    [[ -n "$rss" ]] && echo "$(echo "$(date +%s.%N) - $start" | bc) $rss" >>"$samples"
    sleep 0.2
  done
  local rc=0
  wait "$pid" || rc=$?
  echo "$(echo "$(date +%s.%N) - $start" | bc) end" >>"$samples"
  return $rc
}

json_number() {  # json_number FILE KEY: the first "KEY": number in FILE
  grep -o "\"$1\": *[-0-9.eE+a-z]*" "$2" | head -1 | sed 's/.*: *//'
}

fail=0
check() {  # check NAME OK(0/1) DETAIL
  if [[ "$2" == 1 ]]; then echo "  ok    $1: $3"; else echo "  FAIL  $1: $3"; fail=1; fi
}

echo "soak: $per_group x $groups creatures, $seconds s simulated, playground, out $out"
rc=0
run_sampled "$out/report.json" "$out/rss.txt" || rc=$?
if [[ $rc -ne 0 ]]; then
  echo "soak: tarsus-sim failed (exit $rc):" >&2
  cat "$out/report.json.stderr" >&2
  exit 1
fi
cat "$out/report.json.stdout"

report="$out/report.json"
n=$(json_number creatures "$report")
frames=$(json_number frames "$report")
wall=$(json_number wall_seconds "$report")
nan=$(json_number nan_count "$report")
pen=$(json_number penetration_mm_max "$report")
hash=$(grep -o '"pose_hash": *"[0-9a-f]*"' "$report" | sed 's/.*"\([0-9a-f]*\)"$/\1/')

# RSS: the stepping loop is the last `wall_seconds` of the process's life (then only
# the report is written). Compare the sample at 1/10 of the loop with the last one.
read -r rss_warm rss_end total <<<"$(awk -v wall="$wall" '
  $2 == "end" { total = $1; next }
  { t[NR] = $1; r[NR] = $2; n = NR }
  END {
    start = total - wall; warm_t = start + wall / 10
    warm = ""; for (i = 1; i <= n; ++i) if (t[i] >= warm_t) { warm = r[i]; break }
    if (warm == "") warm = r[n]
    print warm, r[n], total
  }' "$out/rss.txt")"
samples=$(grep -vc end "$out/rss.txt" || true)
# The report's own timeline: its first sample is at 1/10 of the simulated time (minute
# 1 of 10 in the full soak), its last at the end.
tl_rss=$(grep -o '"rss_kb": *-\?[0-9]*' "$report" | sed 's/.*: *//')
tl_first=$(echo "$tl_rss" | head -1)
tl_last=$(echo "$tl_rss" | tail -1)
# (timeline samples' "lost" counts; the report's "lost" list of who is lost at the end
# starts with a bracket and is left out)
lost=$(grep -o '"lost": *[0-9][0-9]*' "$report" | sed 's/.*: *//' | sort -n | tail -1)
lost=${lost:-$(json_number lost_count "$report")}
proc_warm=$rss_warm
proc_end=$rss_end
if [[ -n "$tl_first" && "$tl_first" -gt 0 ]]; then rss_warm=$tl_first; rss_end=$tl_last; fi
rss_ok=$(awk -v a="$rss_warm" -v b="$rss_end" -v tol="$rss_tol" \
  'BEGIN { d = (b - a) / a * 100; if (d < 0) d = -d; print (d <= tol) ? 1 : 0 }')
rss_pct=$(awk -v a="$rss_warm" -v b="$rss_end" 'BEGIN { printf "%+.2f", (b - a) / a * 100 }')
rss_pct_json=$(awk -v a="$rss_warm" -v b="$rss_end" 'BEGIN { printf "%.2f", (b - a) / a * 100 }')

echo "soak checks:"
if awk -v p="$pen" -v m="$note_pen_mm" 'BEGIN { exit !(p > m) }'; then
  echo "  note  penetration $pen mm is over $note_pen_mm mm (a quality problem, not a lost creature)"
fi
check "creatures" "$([[ "$n" -ge "$creatures" ]] && echo 1 || echo 0)" "$n simulated"
check "no NaN" "$([[ "$nan" == 0 ]] && echo 1 || echo 0)" "metrics.nan_count = $nan"
check "penetration" "$(awk -v p="$pen" -v m="$max_pen_mm" 'BEGIN { print (p <= m) ? 1 : 0 }')" \
  "deepest foot or joint below the surface: $pen mm (limit $max_pen_mm mm)"
check "RSS flat" "$rss_ok" \
  "$rss_warm kB at 1/10 of the simulated time, $rss_end kB at its end ($rss_pct %, limit $rss_tol %; /proc cross-check: $proc_warm -> $proc_end kB over $samples samples)"
check "none lost (report)" "$([[ "$lost" == 0 ]] && echo 1 || echo 0)" \
  "at most $lost lost at any timeline sample (bodies non-finite, outside the terrain or under it)"

trace_rows=0
outside="not traced"
if [[ $trace -eq 1 ]]; then
  rc=0
  run_sampled "$out/report-trace.json" "$out/rss-trace.txt" --record "$out/trace.csv" || rc=$?
  [[ $rc -eq 0 ]] || { echo "soak: traced run failed (exit $rc)" >&2; cat "$out/report-trace.json.stderr" >&2; exit 1; }
  hash2=$(grep -o '"pose_hash": *"[0-9a-f]*"' "$out/report-trace.json" | sed 's/.*"\([0-9a-f]*\)"$/\1/')
  check "deterministic" "$([[ "$hash" == "$hash2" ]] && echo 1 || echo 0)" \
    "pose hash $hash, traced rerun $hash2"
  # The playground is a square terrain of "size" meters centred on the origin; its
  # lowest point is the bottom of its gaps (above -5 m).
  size=$(grep -o '"size": *[0-9.]*' "$scene" | head -1 | sed 's/.*: *//')
  read -r trace_rows outside <<<"$(awk -F, -v half="$(echo "$size / 2 + 0.5" | bc -l)" '
    NR == 1 { next }
    {
      rows++
      x = $8 + 0; y = $9 + 0; z = $10 + 0
      bad = ($8 !~ /^-?[0-9]/ || $9 !~ /^-?[0-9]/ || $10 !~ /^-?[0-9]/)
      if (bad || x < -half || x > half || z < -half || z > half || y < -5)
        if (!seen[$3]++) { lost = lost (lost == "" ? "" : ";") $3 "@" $2 ":" $8 "," $9 "," $10 }
    }
    END { print rows + 0, (lost == "" ? "none" : lost) }' "$out/trace.csv")"
  check "no creature lost" "$([[ "$outside" == none ]] && echo 1 || echo 0)" \
    "$trace_rows body and joint positions, creatures with one non-finite, outside the terrain or below it: $outside"
  rm -f "$out/trace.csv"
fi

if [[ -n "$result" ]]; then
  mkdir -p "$(dirname "$result")"
  cat >"$result" <<EOF
{
  "what": "scripts/soak.sh: tarsus-sim on the playground scene with its moving obstacles",
  "date": "$(date -u +%Y-%m-%dT%H:%M:%SZ)",
  "machine": "$(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), $(nproc) hardware threads",
  "git_commit": "$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)",
  "creatures": $n,
  "seconds_simulated": $(json_number seconds_simulated "$report"),
  "frames": $frames,
  "wall_seconds": $wall,
  "us_per_creature_step": $(awk -v w="$wall" -v n="$n" -v f="$frames" 'BEGIN { printf "%.1f", w * 1e6 / (n * f) }'),
  "threads": $(json_number threads "$report"),
  "pose_hash": "$hash",
  "nan_count": $nan,
  "penetration_mm_max": $pen,
  "rss_kb_at_tenth": $rss_warm,
  "rss_kb_at_end": $rss_end,
  "rss_change_percent": $rss_pct_json,
  "rss_samples": $samples,
  "rss_kb_proc_at_tenth": $proc_warm,
  "rss_kb_proc_at_end": $proc_end,
  "lost_max_over_timeline": $lost,
  "trace_rows_checked": $trace_rows,
  "creatures_lost_in_trace": "$outside",
  "report": "$(basename "${result%.json}")-report.json",
  "passed": $([[ $fail -eq 0 ]] && echo true || echo false)
}
EOF
  # tarsus-sim's own report beside it: the timeline, and who is lost and why.
  cp "$report" "${result%.json}-report.json"
  echo "soak: result written to $result (tarsus-sim's report: ${result%.json}-report.json)"
fi
if [[ $fail -ne 0 ]]; then echo "soak: FAILED"; exit 1; fi
echo "soak: passed"
