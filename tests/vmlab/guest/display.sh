#!/bin/bash
# Guest script of the vmlab display group: the kiosk on virtio-gpu through KMS, the console lock, and what the
# kiosk leaves behind. Everything is recorded in $OUT for tests/vmlab/test_vmlab_display.cpp to check.
. "$(dirname "$0")/lib.sh"
mount -t debugfs none /sys/kernel/debug 2>/dev/null
drm_state() { cat /sys/kernel/debug/dri/0/state 2>/dev/null; }

# Something to see on the console, so that its return after the kiosk can be checked on the screen.
printf '\033[2J\033[Hfocusdvr vmlab: the console of tty1\n' > /dev/tty1
for i in 1 2 3 4 5 6; do echo "line $i: the kiosk must give this console back as it found it" > /dev/tty1; done
"$VT_STATE" /dev/tty1 > "$OUT/vt.before"
drm_state > "$OUT/drm.before"
ask_host 01-console-before "screendump $OUT/console-before.ppm"

# Stand-ins for a getty on tty1 and tty2: whatever the console's keyboard delivers to either VT lands in a file.
cat /dev/tty1 > "$OUT/tty1.keys" 2>/dev/null & r1=$!
cat /dev/tty2 > "$OUT/tty2.keys" 2>/dev/null & r2=$!

start=$(cut -d' ' -f1 /proc/uptime)
"$KIOSK" --config "$(dirname "$0")/kiosk-kms.toml" "${KIOSK_LAB_SCENE[@]}" --display kms --backend cpu \
  --screenshot "$OUT/kiosk-shot.png" --dump-state "$OUT/kiosk-state.json" < /dev/tty1 > "$OUT/kiosk.log" 2>&1 &
kpid=$!
if wait_dump "$kpid" "$OUT/kiosk-state.json" '"converged": true' 240; then
  echo "converged after $(awk -v s="$start" '{print $1 - s}' /proc/uptime) s guest time" > "$OUT/converged"
fi
"$VT_STATE" /dev/tty1 > "$OUT/vt.during"
drm_state > "$OUT/drm.during"
ask_host 02-kiosk-screen "screendump $OUT/kiosk-screen.ppm"
# Ctrl+Alt+F2 and typing while the kiosk runs.
ask_host 03-keys-during "sendkey ctrl-alt-f2" "sleep 0.5" "sendkey a" "sendkey b" "sendkey c" "sendkey ret" "sleep 1"
"$VT_STATE" /dev/tty1 > "$OUT/vt.after-keys"
cp "$OUT/kiosk-state.json" "$OUT/kiosk-state-running.json"
kill -TERM "$kpid"
wait "$kpid"; echo $? > "$OUT/kiosk.rc"
"$VT_STATE" /dev/tty1 > "$OUT/vt.after"
drm_state > "$OUT/drm.after"
ask_host 04-console-after "sleep 0.5" "screendump $OUT/console-after.ppm"
# The control: the same keys now reach tty1's reader, and Ctrl+Alt+F2 switches VTs.
ask_host 05-keys-after "sendkey x" "sendkey y" "sendkey ret" "sleep 1" "sendkey ctrl-alt-f2" "sleep 1"
"$VT_STATE" /dev/tty1 > "$OUT/vt.control"
kill "$r1" "$r2" 2>/dev/null
sync
