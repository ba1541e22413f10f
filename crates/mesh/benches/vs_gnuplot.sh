#!/usr/bin/env bash
# Whole-process comparison of `tunnelvis mesh` (grid CSV in, .tek out, hardware lines) with
# gnuplot 5.4's `set hidden3d` (tek410x terminal, output to a file) on the same two-bump grids,
# measured in one session (docs/mesh.md, "Speed"). Prints wall and CPU (user + sys) seconds and
# the ratios. Needs gnuplot (gnuplot-nox) and a release build:
#   cargo build --release -p tunnelvis && crates/mesh/benches/vs_gnuplot.sh 50 200 500
set -euo pipefail
BIN=${TUNNELVIS:-target/release/tunnelvis}
OUT=${OUT:-target/mesh-vs-gnuplot}
mkdir -p "$OUT"
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(50 200 500)
# the benchmark surface of benches/mesh.rs: two Gaussian bumps on [-1, 1]^2
gen() { # n format(csv|dat)
  awk -v n="$1" -v f="$2" 'BEGIN {
    if (f == "csv") print "x,y,z";
    for (j = 0; j < n; j++) {
      y = -1 + 2 * j / (n - 1);
      for (i = 0; i < n; i++) {
        x = -1 + 2 * i / (n - 1);
        z = exp(-((x - 0.35)^2 + (y - 0.2)^2) * 8) - 0.7 * exp(-((x + 0.4)^2 + (y + 0.3)^2) * 6);
        if (f == "csv") printf "%.17g,%.17g,%.17g\n", x, y, z; else printf "%.17g %.17g %.17g\n", x, y, z;
      }
      if (f == "dat") print "";
    }
  }'
}
# seconds: wall user+sys of one command
measure() {
  local t0 t1
  t0=$(date +%s.%N)
  /usr/bin/time -o "$OUT/time.txt" -f "%U %S" "$@" >/dev/null 2>&1
  t1=$(date +%s.%N)
  echo "$(echo "$t1 - $t0" | bc -l) $(tail -1 "$OUT/time.txt")"
}
printf "%6s %12s %12s %12s %12s %9s %9s\n" grid tv_wall_s tv_cpu_s gp_wall_s gp_cpu_s wall_x cpu_x
for n in "${sizes[@]}"; do
  gen "$n" csv > "$OUT/g$n.csv"
  gen "$n" dat > "$OUT/g$n.dat"
  cat > "$OUT/g$n.gp" <<GP
set terminal tek410x
set output '$OUT/gnuplot$n.tek'
set hidden3d
set view 65, 60
unset key
splot '$OUT/g$n.dat' with lines
GP
  read -r tw tu ts < <(measure "$BIN" mesh "$OUT/g$n.csv" -o "$OUT/tunnelvis$n.tek")
  read -r gw gu gs < <(measure gnuplot "$OUT/g$n.gp")
  tc=$(echo "$tu + $ts" | bc -l); gc=$(echo "$gu + $gs" | bc -l)
  printf "%6s %12.3f %12.3f %12.3f %12.3f %9.1f %9.1f\n" "${n}²" "$tw" "$tc" "$gw" "$gc" \
    "$(echo "$gw / $tw" | bc -l)" "$(echo "$gc / $tc" | bc -l)"
done
