#!/bin/bash
# Peridigm's example problems (issue 27): runs each of shared/peridigm-examples' four timed
# examples (tensile_test, disk_impact, twist_and_pull, fragmenting_cylinder; the ones upstream's
# test/performance/*/*.perf time) with `Verbose: true`, and prints its wall time, CPU time and
# peak memory (/usr/bin/time -v: the CPU time is the figure to trust on a loaded machine) and
# the run's Verbose breakdown (where the time went). Each run is in a fresh temporary folder
# (deck copied with `Verbose: true` added, meshes linked; the fragmenting cylinder's mesh made by
# benches/examples/fragmenting_cylinder_mesh.py), deleted afterwards; nothing is written into
# the repository.
# Usage: [EXAMPLES=/path/to/peridigm-examples] [ONLY="tensile_test disk_impact"]
#        [FINAL_SCALE=0.1] [THREADS=N] bash benches/examples.sh
# FINAL_SCALE < 1 shortens every solver's Final Time (and the twist_and_pull Verlet part's
# length, t - 0.2) by that factor: a quick look at the breakdown, not the examples' full times
# (an explicit solver takes that share of its steps; a QuasiStatic one keeps its load steps,
# each with that share of the load).
set -u
cd "$(dirname "$0")/.."
ROOT=$PWD
EXAMPLES=${EXAMPLES:-$ROOT/../shared/peridigm-examples}
[ -d "$EXAMPLES" ] || EXAMPLES=/work/shared/peridigm-examples
BIN=${BIN:-$ROOT/target/release/peridigm}
[ -x "$BIN" ] || cargo build --release --bin peridigm
ONLY=${ONLY:-tensile_test disk_impact twist_and_pull fragmenting_cylinder}
SCALE=${FINAL_SCALE:-1}
for ex in $ONLY; do
  src=$EXAMPLES/$ex
  dir=$(mktemp -d /tmp/peridigm-example-XXXXXX)
  for f in "$src"/*; do
    [ "${f##*.}" = yaml ] || ln -s "$f" "$dir/"
  done
  if [ $ex = fragmenting_cylinder ]; then
    python3 "$ROOT/benches/examples/fragmenting_cylinder_mesh.py" "$dir/fragmenting_cylinder.txt" >/dev/null
  fi
  # `Verbose: true` in every solver list (what turns on the per-iteration lines and the
  # breakdown), and the optional shortening.
  python3 - "$src/$ex.yaml" "$dir/$ex.yaml" "$SCALE" <<'PY'
import re, sys
lines, scale = open(sys.argv[1]).read().splitlines(), float(sys.argv[3])
out, t0 = [], 0.0
for k, line in enumerate(lines):
    if re.match(r"^\s+Verbose:", line):
        line = re.sub(r"Verbose:.*", "Verbose: true", line)
    m = re.match(r"^( +)Initial Time: *([-+.\deE]+)", line)
    if m:
        t0 = float(m.group(2))
    m = re.match(r"^( +)Final Time: *([-+.\deE]+)", line)
    if m and scale != 1:
        line = f"{m.group(1)}Final Time: {t0 + scale * (float(m.group(2)) - t0):.10g}"
        t0 = 0.0
    out.append(line)
    m = re.match(r"^( +)\S*Solver\S*: *$", line)
    if m:
        child = re.match(r"^( +)", lines[k + 1]).group(1)
        block = []
        for nxt in lines[k + 1:]:
            if nxt.strip() and not nxt.startswith(child):
                break
            block.append(nxt)
        if not any(re.match(child + "Verbose:", b) for b in block):
            out.append(child + "Verbose: true")
open(sys.argv[2], "w").write("\n".join(out) + "\n")
PY
  echo "## $ex — $(date -u +%H:%M:%S) UTC, load $(cut -d' ' -f1-3 /proc/loadavg)${FINAL_SCALE:+, Final Time scaled by $SCALE}"
  (cd "$dir" && /usr/bin/time -v "$BIN" "$ex.yaml" ${THREADS:+--threads $THREADS} \
     >stdout.txt 2>stderr.txt; echo "exit $?" >>stdout.txt)
  grep -E "^\s+(User time|System time|Elapsed|Maximum resident)" "$dir/stderr.txt" | sed 's/^\s*/  /'
  # The run's own summary, the Newton and linear-solver iterations of its implicit solvers
  # and the Verbose breakdown (not the per-iteration lines themselves).
  grep -E "^peridigm:|^exit" "$dir/stdout.txt" | sed 's/^/  /'
  grep -E "^(Load|Time) step [0-9]+, iteration [1-9]" "$dir/stderr.txt" | awk '
    { n++; for (i = 1; i <= NF; i++) if ($(i+1) ~ /^linear-solver/) lin += $i }
    END { if (n) printf "  %d Newton iterations, %d linear-solver iterations\n", n, lin }'
  grep -E "^time:" "$dir/stderr.txt" | sed 's/^/  /'
  rm -rf "$dir"
done
