#!/usr/bin/env bash
# Intake benchmark (a benchmark, not a test): an N-slice CT series (default 500) generated from the shared series
# into a temporary folder, pushed with DCMTK's storescu to `focusdvr-dicom listen`; then opened from the store.
# Prints: first C-STORE -> last acknowledgement, -> ready (settle time), -> parsed once (the store's cache),
# open -> first frame (through that parse, and through the loader on the files), and dcm2niix on the same files.
#   scripts/bench/dicom-intake.sh [N] [build-dir]
# With BASE_BUILD set (the build folder of an earlier commit), that build's open is run on the same store,
# alternating with this one's, for a same-run before/after.
set -euo pipefail
N=${1:-500}
BUILD=${2:-build}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
DATA="$ROOT/../shared/data/dicom/ct-head-ge-tilt"
TMP=$(mktemp -d /tmp/focusdvr-intake-XXXXXX)
trap 'kill $LISTENER 2>/dev/null || true; rm -rf "$TMP"' EXIT
now() { date +%s.%N; }
SERIES=$(/usr/bin/python3 "$ROOT/scripts/bench/make_long_series.py" "$DATA" "$TMP/src" "$N")
PORT=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
SETTLE=1
cat > "$TMP/kiosk.toml" <<TOML
[store]
folder = "$TMP/store"
settle_s = $SETTLE
[dicom]
port = $PORT
allowed_calling_aes = ["STORESCU"]
TOML
"$BUILD/app/focusdvr-dicom" --config "$TMP/kiosk.toml" listen 2> "$TMP/listen.log" &
LISTENER=$!
until grep -q listening "$TMP/listen.log"; do sleep 0.05; done
t0=$(now)
storescu -aet STORESCU -aec FOCUSDVR 127.0.0.1 "$PORT" "$TMP"/src/*.dcm
t1=$(now)
CACHE="$TMP/store/cache/$SERIES.vol"
until [ -f "$CACHE" ]; do sleep 0.02; done
t3=$(now)
kill $LISTENER; wait $LISTENER || true
# "ready" is logged by the store when the settle time has passed; its timestamp (spdlog, ms) gives t2.
t2=$(grep -m1 "series $SERIES ready" "$TMP/listen.log" | sed -E 's/^\[([^]]+)\].*/\1/' | xargs -I{} date -d {} +%s.%N)
# Twice: the first run reads files the page cache may not hold, the second finds them there (both reported).
OPEN=$("$BUILD/app/bench/focusdvr-bench-intake" --store "$TMP/store" --series "$SERIES" 2>/dev/null)
OPEN_WARM=$("$BUILD/app/bench/focusdvr-bench-intake" --store "$TMP/store" --series "$SERIES" 2>/dev/null)
if [ -n "${BASE_BUILD:-}" ]; then
  for round in 1 2 3; do
    echo "round $round, base ($BASE_BUILD):"
    "$BASE_BUILD/app/bench/focusdvr-bench-intake" --store "$TMP/store" --series "$SERIES" 2>/dev/null
    echo "round $round, this build:"
    "$BUILD/app/bench/focusdvr-bench-intake" --store "$TMP/store" --series "$SERIES" 2>/dev/null
  done
fi
FOLDER=$(dirname "$(ls "$TMP"/store/studies/*/"$SERIES"/*.dcm | head -1)")
mkdir -p "$TMP/nii"
d0=$(now); dcm2niix -z n -o "$TMP/nii" -f ref "$FOLDER" > /dev/null; d1=$(now)
d2=$(now); dcm2niix -z n -o "$TMP/nii" -f ref2 "$FOLDER" > /dev/null; d3=$(now)
echo "N=$N slices, $(nproc) cores, $(date -u +%Y-%m-%dT%H:%MZ)"
printf 'first C-STORE -> last ack:        %6.2f s (%d instances, %s)\n' "$(echo "$t1 - $t0" | bc)" "$N" "$(du -sh "$TMP/src" | cut -f1)"
printf 'first C-STORE -> ready:           %6.2f s (settle time %s s included)\n' "$(echo "$t2 - $t0" | bc)" "$SETTLE"
printf 'first C-STORE -> parsed once:     %6.2f s\n' "$(echo "$t3 - $t0" | bc)"
echo "open -> first frame (512x512, CPU):"
echo "$OPEN"
echo "again (warm page cache):"
echo "$OPEN_WARM"
printf 'dcm2niix on the same files:       %6.2f s, again %6.2f s (full conversion to an uncompressed .nii)\n' \
  "$(echo "$d1 - $d0" | bc)" "$(echo "$d3 - $d2" | bc)"
