# Sourced by the device scripts that keep one log of their call.
# device_begin NAME: makes $OUT (default out-NAME), copies stdout and stderr to $OUT/NAME.log, and sets root (the
# checkout), data (the carried scans: $DATA, default .device-data) and t0 (the start, for elapsed times).
device_begin() {
  OUT=${OUT:-out-$1}
  mkdir -p "$OUT"
  exec > >(tee "$OUT/$1.log") 2>&1
  root=$(pwd)
  data=${DATA:-$root/.device-data}
  t0=$(date +%s)
}
