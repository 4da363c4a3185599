#!/usr/bin/env bash
# Screenshots of the reader study's acknowledgement screens and of the study author's question editor, in a
# real window (GLFW under Xvfb, CPU backend), at each size given, from the demo study (a copy: the author
# screens save into it). Keys are real key presses through XTest (xdotool).
#
#   scripts/study-screenshots.sh [BUILD_DIR] [OUT_DIR] [SIZES...]     (defaults: build, study-screens,
#                                                                      1280x800 1920x1080)
# Each PNG is the kiosk's --screenshot (the framebuffer with everything drawn) taken when the kiosk exits on
# SIGTERM, sent as soon as its log says the screen is on display. Needs Xvfb and xdotool (install-deps.sh).
set -euo pipefail
BUILD=${1:-build}
OUT=${2:-study-screens}
shift $(( $# > 2 ? 2 : $# ))
SIZES=("$@")
[ ${#SIZES[@]} -gt 0 ] || SIZES=(1280x800 1920x1080)
BIN=$(realpath "$BUILD/app/kiosk/focusdvr")
DEMO=$(realpath "$(dirname "$0")/../config/studies/demo.toml")
mkdir -p "$OUT"
OUT=$(realpath "$OUT")
WORK=$(mktemp -d)
trap 'kill $XPID 2>/dev/null || true; rm -rf "$WORK"' EXIT

NUM=$((500 + $$ % 100))
while [ -e /tmp/.X11-unix/X$NUM ]; do NUM=$((NUM + 1)); done
Xvfb :$NUM -screen 0 1920x1200x24 -nolisten tcp >"$WORK/xvfb.log" 2>&1 &
XPID=$!
for _ in $(seq 100); do [ -e /tmp/.X11-unix/X$NUM ] && break; sleep 0.05; done
export DISPLAY=:$NUM
cd "$WORK"  # relative study paths: the screens' messages name the file as given, not this machine's folders
printf '[render]\nbackend = "cpu"\n' >"$WORK/kiosk.toml"

# Starts the kiosk (arguments after the name), waits for PATTERN in its log, then for SETTLE seconds, and takes
# the screenshot at exit. A function given as HOOK runs between (key presses) and waits for its own pattern.
KPID=
start() {  # name size args...
  local name=$1 size=$2
  shift 2
  rm -f "$WORK/state.json"
  "$BIN" --config "$WORK/kiosk.toml" --display window --size "$size" "$@" --screenshot "$OUT/$name-$size.png" \
    >"$WORK/$name-$size.log" 2>&1 &
  KPID=$!
  LOG="$WORK/$name-$size.log"
}
wait_log() {  # pattern [timeout_s]
  for _ in $(seq $((${2:-120} * 20))); do
    grep -q -- "$1" "$LOG" && return 0
    kill -0 $KPID 2>/dev/null || { cat "$LOG" >&2; return 1; }
    sleep 0.05
  done
  echo "timed out waiting for '$1' in $LOG" >&2
  return 1
}
finish() {
  kill -TERM $KPID
  wait $KPID || true
  echo "$(basename "$LOG" .log): $(grep -c . "$LOG") log lines"
}
converged() {  # the kiosk's view has converged (state dump on SIGUSR1)
  for _ in $(seq 600); do
    kill -USR1 $KPID
    sleep 0.2
    grep -q '"converged": true' "$WORK/state.json" 2>/dev/null && return 0
  done
  return 1
}

for SIZE in "${SIZES[@]}"; do
  # Reader screens: a fresh session each (its own database) on the demo's first case alone (with a next case,
  # its scene would load while the acknowledgement is up and the kiosk would see SIGTERM only after drawing
  # that case's question), time limit 3 s for the time-outs.
  for shot in answer-recorded time-is-up-no-answer time-is-up-after-yes; do
    rm -rf "$WORK/s"
    mkdir -p "$WORK/s"
    sed 's/^time_limit_s = 15$/time_limit_s = 3/' "$DEMO" | awk '/^\[\[case\]\]/ { n++ } n < 2' >s/demo.toml
    case $shot in
      answer-recorded) printf 'converged study.show trigger\n+1200 study.no trigger\n' ;;
      time-is-up-no-answer) printf 'converged study.show trigger\n' ;;
      time-is-up-after-yes) printf 'converged study.show trigger\n+800 study.yes trigger\n' ;;
    esac >"$WORK/s/s.script"
    start "study-$shot" "$SIZE" --study s/demo.toml --reader shots --script s/s.script
    case $shot in
      answer-recorded) wait_log "study: Answer recorded" ;;
      *) wait_log "study: Time is up" ;;
    esac
    wait_log "acknowledgement on screen"
    finish
  done

  # Author screens on a copy of the demo study.
  cp "$DEMO" "$WORK/author.toml"
  start "author-question-editor" "$SIZE" --study author.toml --author --dump-state "$WORK/state.json"
  wait_log "display: window"
  converged
  xdotool mousemove 300 300
  xdotool key ctrl+e
  xdotool key --delay 20 End BackSpace BackSpace BackSpace BackSpace BackSpace BackSpace BackSpace BackSpace BackSpace \
    BackSpace BackSpace BackSpace BackSpace BackSpace BackSpace BackSpace BackSpace BackSpace BackSpace BackSpace
  xdotool type --delay 30 "Is there a stenosis of "
  xdotool type --delay 300 "≥ 5"  # beyond ASCII: slowly (xdotool maps it to a spare key code for a moment)
  xdotool type --delay 30 "0 % (NASCET)?"
  xdotool key Tab End
  sleep 1
  finish

  start "author-question-refused" "$SIZE" --study author.toml --author --dump-state "$WORK/state.json"
  wait_log "display: window"
  converged
  xdotool mousemove 300 300
  xdotool key ctrl+e
  xdotool key --delay 10 $(printf 'BackSpace %.0s' $(seq 90)) Return
  wait_log "must not be empty"
  sleep 0.5
  finish

  start "author-question-saved" "$SIZE" --study author.toml --author --dump-state "$WORK/state.json"
  wait_log "display: window"
  converged
  xdotool mousemove 300 300
  xdotool key ctrl+e
  xdotool key --delay 10 $(printf 'BackSpace %.0s' $(seq 90))
  xdotool type --delay 30 'Is the renal branch narrowed by more than half ("significant")?'
  xdotool key Return
  wait_log "saved the questions"
  sleep 1
  finish
done
diff "$DEMO" "$WORK/author.toml" >"$OUT/author-edit.diff" || true  # what the author's edit changed in the file
# Palette PNGs (a few hundred colours suffice for these screens) when pngquant is there: a third of the size.
if command -v pngquant >/dev/null; then
  for f in "$OUT"/*.png; do pngquant --quality 70-95 --speed 1 --force --output "$f" "$f"; done
fi
echo "screenshots in $OUT"
