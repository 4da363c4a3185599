#!/bin/bash
# Guest script of the vmlab evdev group: a PowerMate and a keyboard-style foot switch made by uinput
# (vmlab-uinput), opened by the kiosk through evdev with the shipped bindings, each unplugged and plugged back.
. "$(dirname "$0")/lib.sh"
UINPUT="$BUILD/tests/vmlab/vmlab-uinput"
cat "$SRC"/config/bindings/{powermate,foot_pedal}.toml > /tmp/bindings.toml
{ cat "$(dirname "$0")/kiosk-kms.toml"; printf '\n[scene]\nbindings = "/tmp/bindings.toml"\n'; } > /tmp/kiosk.toml

# The control: with nobody grabbing it, the foot switch's keys do reach a second reader.
"$UINPUT" pedal 1 > "$OUT/pedal-control.out" 2> "$OUT/pedal-control.err" & p=$!
sleep 1; kill -USR1 "$p"; wait "$p"

"$KIOSK" --config /tmp/kiosk.toml "${KIOSK_LAB_SCENE[@]}" --display kms --backend cpu \
  --dump-state "$OUT/kiosk-state.json" < /dev/tty1 > "$OUT/kiosk.log" 2>&1 &
kpid=$!
wait_kiosk_up "$kpid" || { log "kiosk did not start"; cat "$OUT/kiosk.log"; exit 1; }
snapshot_dump "$kpid" dump-0-start.json

# uinput_play ENTRY KIND: two segments (plugged, unplugged, plugged back); state dumps after each.
uinput_play() {
  local entry="$1" kind="$2" base p k
  base=$(grep -c "device $entry connected " "$OUT/kiosk.log")
  "$UINPUT" "$kind" 2 > "$OUT/$kind.out" 2> "$OUT/$kind.err" & p=$!
  for k in 1 2; do
    wait_log "device $entry connected .*(connection $((base + k)))" 60 || break
    [ "$k" = 2 ] && snapshot_dump "$kpid" "dump-$kind-1.json"
    kill -USR1 "$p"
  done
  wait "$p"; echo $? > "$OUT/$kind.rc"
  sleep 0.5
  snapshot_dump "$kpid" "dump-$kind-2.json"
}
# The pedal first: the PowerMate's button ends with the focus locked, and a locked focus ignores the sweep.
uinput_play "foot switch (evdev)" pedal
uinput_play PowerMate powermate
kill -TERM "$kpid"
wait "$kpid"; echo $? > "$OUT/kiosk.rc"
