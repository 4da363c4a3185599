# Shared by the guest scripts (sourced; they run as root inside the guest, the host's root read-only around them).
# $1 of the script is the run's folder (OUT), writable and shared with the host test; env.sh there says where the
# build and the sources are.
OUT="$1"
# shellcheck disable=SC1091
. "$OUT/env.sh"
export PATH=/usr/sbin:/usr/bin:/sbin:/bin
VT_STATE="$BUILD/tests/vmlab/vmlab-vt-state"
KIOSK="$BUILD/app/kiosk/focusdvr"
# The scene every lab kiosk shows: the first-run scene made cheap. The guest is emulated, and the suites check the
# display and input paths, not the picture. With the first-run scene (192 voxels, 0.5 mm steps, a 60 mm aperture,
# shading) a 320x200 frame took about 15 s in the guest: the render thread held the only vCPU so long that device
# scans, control updates and state dumps waited on it, and the hid suite ran past its time on a slower machine.
# Natively, on one core (focusdvr --config kiosk-kms.toml --display headless --size 320x200 --backend cpu) the
# frame costs 69 ms with these settings instead of 443-471 ms.
KIOSK_LAB_SCENE=(--set volume.phantom_size=96 --set quality.step_mm=1.5 --set effects.shading=false
                 --set lens.aperture_mm=2)

log() { echo "guest: $*"; }

# Asks the host test to run QEMU monitor commands (one an argument; "sleep S" pauses) and waits until it has.
ask_host() {
  local name="$1"; shift
  { printf '%s\n' "$@" > "$OUT/req.$name.tmp" && mv "$OUT/req.$name.tmp" "$OUT/req.$name"; } || {
    log "cannot write to $OUT: giving up"; exit 1; }
  local i=0
  while [ ! -e "$OUT/ack.$name" ]; do
    sleep 0.1; i=$((i + 1))
    if [ $i -gt 300 ]; then log "host never answered $name: giving up"; exit 1; fi
  done
}

# Waits until the kiosk's state dump (written on SIGUSR1) says `"KEY": VALUE`; gives up after N seconds.
# The kiosk takes SIGUSR1 once it logs its display (before that the signal would end it).
wait_dump() {
  local pid="$1" dump="$2" pattern="$3" secs="$4" i=0
  wait_kiosk_up "$pid" || return 1
  while [ $i -lt "$secs" ]; do
    kill -USR1 "$pid" 2>/dev/null || return 1
    sleep 1
    grep -q "$pattern" "$dump" 2>/dev/null && return 0
    i=$((i + 1))
  done
  return 1
}

UHID_PLAY="$BUILD/input/focusdvr-uhid-play"
FIXTURES="$SRC/tests/input/fixtures"

# Waits until the kiosk (pid $1) has logged its display line: from then on it takes SIGUSR1. Gives up when the
# kiosk ends first or after ${2:-120} seconds.
wait_kiosk_up() {
  local i=0
  while ! grep -q 'display: ' "$OUT/kiosk.log" 2>/dev/null; do
    kill -0 "$1" 2>/dev/null || return 1
    sleep 0.5; i=$((i + 1))
    if [ $i -gt $((${2:-120} * 2)) ]; then log "the kiosk logged no display line in ${2:-120} s"; return 1; fi
  done
}

# A fresh state dump from the running kiosk (pid $1) into $OUT/$2: removes the old one, asks with SIGUSR1 and waits
# for the new one (written atomically, so once it exists it is whole).
snapshot_dump() {
  local pid="$1" name="$2" i=0
  rm -f "$OUT/kiosk-state.json"
  kill -USR1 "$pid" || return 1
  while [ ! -e "$OUT/kiosk-state.json" ] && [ $i -lt 600 ]; do sleep 0.1; i=$((i + 1)); done
  cp "$OUT/kiosk-state.json" "$OUT/$name"
}

# Waits until the kiosk's log has a line matching the regular expression $1; gives up after $2 seconds.
wait_log() {
  local i=0
  while ! grep -q "$1" "$OUT/kiosk.log" 2>/dev/null; do
    sleep 0.2; i=$((i + 1))
    if [ $i -gt $(($2 * 5)) ]; then log "no \"$1\" in the kiosk log after $2 s"; return 1; fi
  done
}
