# Stage timing for the build and test scripts (sourced, not run).
#   stage NAME COMMAND...   runs COMMAND, records its wall time under NAME
#   stage_summary           prints the table of recorded stages
# Stages go to $VVT_STAGE_LOG when it is set (so .ci/run can print one summary for everything),
# otherwise to a file of this shell's own.
: "${VVT_STAGE_LOG:=$(mktemp -t vvt-stages.XXXXXX)}"
export VVT_STAGE_LOG

stage() {
  local name=$1 start rc=0
  shift
  echo "== $name"
  start=$EPOCHREALTIME
  "$@" || rc=$?
  awk -v n="$name" -v a="$start" -v b="$EPOCHREALTIME" -v r="$rc" \
    'BEGIN { printf "%s\t%.1f\t%s\n", n, b - a, r == 0 ? "ok" : "failed (" r ")" }' >>"$VVT_STAGE_LOG"
  return "$rc"
}

stage_summary() {
  echo "== stage times"
  awk -F'\t' '{ printf "  %-34s %8.1f s  %s\n", $1, $2, $3; total += $2 }
              END { printf "  %-34s %8.1f s\n", "total", total }' "$VVT_STAGE_LOG"
}
