#!/usr/bin/env bash
# Measure what `tunnelvis send` delivers through a pseudo-terminal into `tunnelvis term`
# (docs/wire.md, "Measured"): the --pace rate at several baud rates and the unpaced rate.
# Usage: tools/measure_wire.sh [path/to/tunnelvis]   (default: target/release/tunnelvis)
set -euo pipefail
BIN=${1:-target/release/tunnelvis}
DIR=$(mktemp -d)
trap 'rm -rf "$DIR"' EXIT
# A 150³ plume in the report's RUNLENGTH WRITE scheme (~140 kB); cut to what each rate sends in
# about 5 s so every run is short.
"$BIN" volume --synthetic sphere -o "$DIR/plume.tek" 2>/dev/null
run() { # label, bytes, send flags...
  local label=$1 bytes=$2; shift 2
  head -c "$bytes" "$DIR/plume.tek" >"$DIR/cut.tek"
  "$BIN" term --pty --once --drain 100000000 --buffer 65536 >"$DIR/term.out" 2>"$DIR/term.err" &
  local term=$!
  while ! grep -q '^pty: ' "$DIR/term.out" 2>/dev/null; do sleep 0.05; done
  local pty; pty=$(sed -n 's/^pty: //p' "$DIR/term.out")
  "$BIN" send "$DIR/cut.tek" --port "$pty" "$@" 2>&1 | grep '^sent:' | sed "s|^|$label: |"
  wait "$term"
  grep '^received:' "$DIR/term.out" | sed "s|^|$label: |"
}
run "9600 --pace" 4800 --baud 9600 --pace
run "38400 --pace" 19200 --baud 38400 --pace
run "115200 --pace" 57600 --baud 115200 --pace
run "unpaced" 140000 --baud 9600
