#!/bin/bash
# Guest script of the vmlab hid group: each shipped HID device family as a virtual device made by the kernel's
# uhid from a capture (focusdvr-uhid-play), found by the running kiosk through hidapi/hidraw, unplugged mid-stream
# and plugged back. A state dump after each device records what the kiosk made of it.
. "$(dirname "$0")/lib.sh"
# The shipped bindings, all of them, in one file (the kiosk reads one scene.bindings file).
cat "$SRC"/config/bindings/{spacemouse,shuttle,surface_dial,knob_box_example}.toml > /tmp/bindings.toml
{ cat "$(dirname "$0")/kiosk-kms.toml"; printf '\n[scene]\nbindings = "/tmp/bindings.toml"\n'; } > /tmp/kiosk.toml

"$KIOSK" --config /tmp/kiosk.toml "${KIOSK_LAB_SCENE[@]}" --display kms --backend cpu \
  --dump-state "$OUT/kiosk-state.json" < /dev/tty1 > "$OUT/kiosk.log" 2>&1 &
kpid=$!
wait_kiosk_up "$kpid" || { log "kiosk did not start"; cat "$OUT/kiosk.log"; exit 1; }
snapshot_dump "$kpid" dump-0-start.json

# play ENTRY NAME [player options]: one capture through /dev/uhid (created, unplugged mid-stream, created again),
# then a state dump named after it. After each creation the player waits until the kiosk's journal says that
# its bindings entry ENTRY is connected once more (its reader has the node open), so no report is sent to nobody.
n=0
play() {
  local entry="$1" name="$2"; shift 2
  n=$((n + 1))
  local base
  base=$(grep -c "device $entry connected " "$OUT/kiosk.log")
  "$UHID_PLAY" "$FIXTURES/$name.hid" --wait-signal 60 "$@" > "$OUT/$name.out" 2> "$OUT/$name.err" &
  local p=$! k
  for k in $((base + 1)) $((base + 2)); do
    if wait_log "device $entry connected .*(connection $k)" 60; then kill -USR1 "$p"; fi
  done
  wait "$p"; echo $? > "$OUT/$name.rc"
  sleep 0.5
  snapshot_dump "$kpid" "dump-$n-$name.json"
}
play "3D mouse" spacenavigator --unplug-at 30 --replug-after-ms 1500  # split report layout (ID 1 + ID 2)
play "3D mouse" spacemouse_wireless                                   # combined 13-byte report 1
play shuttle shuttlexpress_unplug
play "Surface Dial" surface_dial_bt                                      # Bluetooth bus, radial controller
play "knob box" knob_box                                              # unknown IDs: mapped by its descriptor only
ask_host 01-screen "screendump $OUT/hid-screen.ppm"
kill -TERM "$kpid"
wait "$kpid"; echo $? > "$OUT/kiosk.rc"
