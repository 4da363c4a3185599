#!/usr/bin/env bash
# The main job on the embedded default: the kiosk on the built-in CT-angiography phantom, in a window when there is
# a display, headless otherwise (it then renders until the image has converged, writes focusdvr-headless.png and
# exits). Arguments go to the kiosk (see `build/app/kiosk/focusdvr --help`).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
exec build/app/kiosk/focusdvr "$@"
