# Stage timing for the build and test scripts (sourced, not run).
#   stage NAME COMMAND...   runs COMMAND, records its wall time under NAME
#   stage_summary           prints the table of recorded stages
# Stages go to $VVT_STAGE_LOG when it is set (so that .ci/run prints one summary covering the
# stages of deploy/test.sh too), otherwise to a file of this shell's own. A stage run inside
# another one is recorded one level deeper, indented, and not added to the total again.
: "${VVT_STAGE_LOG:=$(mktemp -t vvt-stages.XXXXXX)}"
: "${VVT_STAGE_DEPTH:=0}"
export VVT_STAGE_LOG VVT_STAGE_DEPTH

stage() {
  local name=$1 start rc=0
  shift
  echo "== $name"
  start=$EPOCHREALTIME
  VVT_STAGE_DEPTH=$((VVT_STAGE_DEPTH + 1)) "$@" || rc=$?
  awk -v n="$name" -v d="$VVT_STAGE_DEPTH" -v a="$start" -v b="$EPOCHREALTIME" -v r="$rc" \
    'BEGIN { printf "%s\t%s\t%.1f\t%s\n", d, n, b - a, r == 0 ? "ok" : "failed (" r ")" }' \
    >>"$VVT_STAGE_LOG"
  return "$rc"
}

stage_summary() {
  echo "== stage times"
  awk -F'\t' '{ rows[NR] = $0 }
    END {
      # An inner stage finishes (and is logged) before the stage around it, so it is listed
      # above it, indented.
      for (i = 1; i <= NR; ++i) {
        split(rows[i], f, "\t")
        if (f[1] == 0) total += f[3]
      }
      for (i = 1; i <= NR; ++i) {
        split(rows[i], f, "\t")
        printf "  %*s%-*s %8.1f s  %s\n", 2 * f[1], "", 40 - 2 * f[1], f[2], f[3], f[4]
      }
      printf "  %-40s %8.1f s\n", "total", total
    }' "$VVT_STAGE_LOG"
}
