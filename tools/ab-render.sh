#!/bin/bash
# Two shadelab builds' path-tracing render times, alternating, on the
# Cornell box at 256×256 and 32 spp: the best and the median of each and
# their ratios (on a shared machine the best is the steadier figure).
# Usage: tools/ab-render.sh ROUNDS BINARY_A BINARY_B [more render options]
set -euo pipefail
rounds=$1 a=$2 b=$3
shift 3
for _ in $(seq "$rounds"); do
  for bin in "$a" "$b"; do
    out=$("$bin" render --preset cornell-box --method path --spp 32 \
      --width 256 --height 256 --out "${TMPDIR:-/tmp}/ab-render.png" "$@" 2>&1 | tail -1)
    # "… N rays in T s (…)": the render loop's time.
    echo "$bin $(grep -o 'rays in [0-9.]* s' <<<"$out" | grep -o '[0-9.]*')"
  done
done | python3 -c '
import statistics, sys
times = {}
for line in sys.stdin:
    name, t = line.rsplit(" ", 1)
    times.setdefault(name, []).append(float(t))
(a, ta), (b, tb) = times.items()
for name, t in times.items():
    print(f"{name}: best {min(t):.3f} s, median {statistics.median(t):.3f} s, {len(t)} runs")
print(f"A / B: best {min(ta) / min(tb):.3f}, median {statistics.median(ta) / statistics.median(tb):.3f}")
'
