#!/bin/bash
# Guest script of the vmlab udev group: systemd-udevd (this machine's own) manages /dev, the kiosk runs as an
# unprivileged service user (groups video, render and focusdvr, as a kiosk needs; not `input`, which would open
# every event node regardless of the rules). First without the shipped rules (the kiosk must say why it cannot use
# the devices), then with config/udev/70-focusdvr-controls.rules installed: a ShuttleXpress (uhid) and a PowerMate
# (uinput), plugged, unplugged and plugged back while it runs.
. "$(dirname "$0")/lib.sh"
UINPUT="$BUILD/tests/vmlab/vmlab-uinput"

# The service user, as app/kiosk/README.md's step 1 makes it (here over read-only copies of passwd and group).
cp /etc/passwd /tmp/passwd && cp /etc/group /tmp/group
echo 'focusdvr:x:990:990:focusdvr kiosk:/nonexistent:/usr/sbin/nologin' >> /tmp/passwd
awk -F: -v OFS=: '$1 ~ /^(video|render)$/ { $4 = ($4 == "" ? "focusdvr" : $4 ",focusdvr") } { print }' /etc/group > /tmp/group
echo 'focusdvr:x:990:' >> /tmp/group
mount --bind /tmp/passwd /etc/passwd && mount --bind /tmp/group /etc/group
mkdir -p "$OUT/user" && chmod 0777 "$OUT/user"

UDEVD=/lib/systemd/systemd-udevd
[ -x "$UDEVD" ] || { log "no systemd-udevd on this machine (package udev)"; echo "no-udevd" > "$OUT/udevd"; exit 0; }
mkdir -p /run/udev
# The guest's PID 1 (the initramfs' busybox) has another root than this script: systemd tools take that for a
# chroot and do nothing unless told otherwise.
export SYSTEMD_IGNORE_CHROOT=1
"$UDEVD" --daemon 2> "$OUT/udevd.log"
if ! udevadm control --ping -t 10; then log "systemd-udevd did not start"; echo "not running" > "$OUT/udevd"; exit 0; fi
echo running > "$OUT/udevd"
udevadm trigger --action=add && udevadm settle -t 60
ls -l /dev/dri/ > "$OUT/dri.perms"
cat "$SRC"/config/bindings/{shuttle,powermate}.toml > /tmp/bindings.toml
{ cat "$(dirname "$0")/kiosk-kms.toml"; printf '\n[scene]\nbindings = "/tmp/bindings.toml"\n'; } > /tmp/kiosk.toml

node_perms() {  # the nodes of the virtual devices, as udev left them: name owner group mode
  udevadm settle -t 30
  for n in /dev/hidraw* /dev/input/event*; do [ -e "$n" ] && stat -c '%n %U %G %a' "$n"; done
}
start_kiosk() {  # as the service user; stdin is tty1, opened by root as systemd's TTYPath would be
  : > "$OUT/kiosk.log"
  setpriv --reuid=focusdvr --regid=focusdvr --init-groups "$KIOSK" --config /tmp/kiosk.toml "${KIOSK_LAB_SCENE[@]}" \
    --display kms --backend cpu --dump-state "$OUT/user/kiosk-state.json" < /dev/tty1 > "$OUT/kiosk.log" 2>&1 &
  kpid=$!
  wait_kiosk_up "$kpid"
  grep '^Uid:' "/proc/$kpid/status" > "$OUT/kiosk.uid"
}
dump_as() {
  rm -f "$OUT/user/kiosk-state.json"; kill -USR1 "$kpid"
  local i=0; while [ ! -e "$OUT/user/kiosk-state.json" ] && [ $i -lt 600 ]; do sleep 0.1; i=$((i + 1)); done
  cp "$OUT/user/kiosk-state.json" "$OUT/$1"
}

# 1. Without the rules.
"$UHID_PLAY" "$FIXTURES/shuttlexpress_unplug.hid" --wait-signal 40 > /dev/null 2> "$OUT/norules-uhid.err" & u=$!
"$UINPUT" powermate 1 > /dev/null 2> "$OUT/norules-uinput.err" & m=$!
sleep 1
node_perms > "$OUT/norules.perms"
start_kiosk
wait_log "device shuttle failed .* at /dev/hidraw[0-9]* \[shuttle\]: cannot open" 30
wait_log "device PowerMate failed .* at /dev/input/event[0-9]* \[evdev\]: cannot open" 30
kill -TERM "$kpid"; wait "$kpid"
cp "$OUT/kiosk.log" "$OUT/kiosk-norules.log"
kill "$u" "$m"; wait "$u" "$m" 2>/dev/null

# 2. With the shipped rules (the devices come after the rules, as after `udevadm control --reload`).
mkdir -p /run/udev/rules.d && cp "$SRC/config/udev/70-focusdvr-controls.rules" /run/udev/rules.d/
udevadm control --reload && udevadm settle -t 30
start_kiosk
play_with_rules() {  # ENTRY TOOL...: the device is created, then played when the kiosk has it open, twice
  local entry="$1" name="$2"; shift 2
  local base p k
  base=$(grep -c "device $entry connected " "$OUT/kiosk.log")
  "$@" > "$OUT/$name.out" 2> "$OUT/$name.err" & p=$!
  for k in 1 2; do
    wait_log "device $entry connected .*(connection $((base + k)))" 40 || { kill "$p"; break; }
    [ "$k" = 1 ] && node_perms > "$OUT/$name.perms"
    kill -USR1 "$p"
  done
  wait "$p"; echo $? > "$OUT/$name.rc"
  sleep 0.5
}
dump_as dump-0.json
play_with_rules shuttle shuttle "$UHID_PLAY" "$FIXTURES/shuttlexpress_unplug.hid" --wait-signal 60
dump_as dump-1-shuttle.json
play_with_rules PowerMate powermate "$UINPUT" powermate 2
dump_as dump-2-powermate.json
kill -TERM "$kpid"; wait "$kpid"; echo $? > "$OUT/kiosk.rc"
udevadm control --exit 2>/dev/null
