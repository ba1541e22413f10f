#!/usr/bin/env bash
# Whole-process comparison of `tunnelvis mesh` (grid CSV in, .tek out, hardware lines) with
# gnuplot 5.4's `set hidden3d` (tek410x terminal, output to a file) on the same two-bump grids,
# alternating the two programs grid by grid in one session (docs/mesh.md, "Speed"). Prints wall
# and CPU (user + sys) seconds and the ratios, best of REPEAT runs each (default 3). Needs
# gnuplot (`apt-get install -y gnuplot-nox`) and a release build:
#   cargo build --release -p tunnelvis && crates/mesh/benches/vs_gnuplot.sh
# Arguments name the grids: N (an N×N square), NXxNY (e.g. 20000x3), or gNXxNY (x graded:
# cosine clustering towards the leading edge x = −1, e.g. g400x100); default
#   50 200 500 1000 20000x3 g400x100
# GNUPLOT_TIMEOUT (seconds, default 300) stops a gnuplot run that takes longer (gnuplot does not
# finish 20000x3 in 20 min); its columns then read ">T" and the ratios are lower bounds, and it
# is not repeated.
set -euo pipefail
BIN=${TUNNELVIS:-target/release/tunnelvis}
OUT=${OUT:-target/mesh-vs-gnuplot}
REPEAT=${REPEAT:-3}
GNUPLOT_TIMEOUT=${GNUPLOT_TIMEOUT:-300}
mkdir -p "$OUT"
grids=("$@")
[ ${#grids[@]} -gt 0 ] || grids=(50 200 500 1000 20000x3 g400x100)
# the benchmark surface of benches/mesh.rs: two Gaussian bumps on [-1, 1]^2
gen() { # nx ny graded(0|1) format(csv|dat)
  awk -v nx="$1" -v ny="$2" -v g="$3" -v f="$4" 'BEGIN {
    pi = atan2(0, -1);
    if (f == "csv") print "x,y,z";
    for (j = 0; j < ny; j++) {
      y = -1 + 2 * j / (ny - 1);
      for (i = 0; i < nx; i++) {
        t = i / (nx - 1);
        x = g ? -1 + 2 * (1 - cos(t * pi / 2)) : -1 + 2 * t;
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
  /usr/bin/time -o "$OUT/time.txt" -f "%U %S" "$@" >/dev/null 2>&1 || true
  t1=$(date +%s.%N)
  echo "$(echo "$t1 - $t0" | bc -l) $(tail -1 "$OUT/time.txt")"
}
# best wall and best CPU of REPEAT runs (one run that reaches GNUPLOT_TIMEOUT ends the repeats)
best() {
  local bw="" bc="" w u s c
  for _ in $(seq "$REPEAT"); do
    read -r w u s < <(measure "$@")
    if [ "$1" = timeout ] && [ "$(echo "$w >= $GNUPLOT_TIMEOUT" | bc -l)" = 1 ]; then
      echo "timeout timeout"
      return
    fi
    c=$(echo "$u + $s" | bc -l)
    if [ -z "$bw" ] || [ "$(echo "$w < $bw" | bc -l)" = 1 ]; then bw=$w; fi
    if [ -z "$bc" ] || [ "$(echo "$c < $bc" | bc -l)" = 1 ]; then bc=$c; fi
  done
  echo "$bw $bc"
}
printf "%10s %12s %12s %12s %12s %9s %9s\n" grid tv_wall_s tv_cpu_s gp_wall_s gp_cpu_s wall_x cpu_x
for spec in "${grids[@]}"; do
  graded=0
  name=$spec
  if [[ $spec == g* ]]; then graded=1; spec=${spec#g}; fi
  if [[ $spec == *x* ]]; then nx=${spec%x*}; ny=${spec#*x}; else nx=$spec; ny=$spec; fi
  gen "$nx" "$ny" "$graded" csv > "$OUT/g$name.csv"
  gen "$nx" "$ny" "$graded" dat > "$OUT/g$name.dat"
  cat > "$OUT/g$name.gp" <<GP
set terminal tek410x
set output '$OUT/gnuplot$name.tek'
set hidden3d
set view 65, 60
unset key
splot '$OUT/g$name.dat' with lines
GP
  read -r tw tc < <(best "$BIN" mesh "$OUT/g$name.csv" -o "$OUT/tunnelvis$name.tek")
  read -r gw gc < <(best timeout "$GNUPLOT_TIMEOUT" gnuplot "$OUT/g$name.gp")
  if [ "$gw" = timeout ]; then
    printf "%10s %12.3f %12.3f %12s %12s %9s %9s\n" "$name" "$tw" "$tc" ">$GNUPLOT_TIMEOUT" \
      "-" ">$(echo "$GNUPLOT_TIMEOUT / $tw" | bc -l | cut -d. -f1)" "-"
  else
    # CPU below /usr/bin/time's 10 ms resolution reads 0: no CPU ratio then
    cpu_x=-
    if [ "$(echo "$tc > 0" | bc -l)" = 1 ]; then
      cpu_x=$(printf "%.1f" "$(echo "$gc / $tc" | bc -l)")
    fi
    printf "%10s %12.3f %12.3f %12.3f %12.3f %9.1f %9s\n" "$name" "$tw" "$tc" "$gw" "$gc" \
      "$(echo "$gw / $tw" | bc -l)" "$cpu_x"
  fi
done
