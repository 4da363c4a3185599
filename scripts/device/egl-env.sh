# Sourced by the device scripts that run the kiosk: makes the EGL/GLES runtime usable on a bare GPU machine and
# sets egl_lib / gles_lib (for FDVR_EGL_LIBRARY / FDVR_GLES_LIBRARY) and FOCUSDVR_EGL_PLATFORM.
# The EGL/GLES runtime: glvnd from the carried Debian packages when the image has none.
has_lib() { ldconfig -p | grep -q "^[[:space:]]*$1 "; }
if ! has_lib libEGL.so.1 || ! has_lib libGLESv2.so.2; then
  if ls .gl/*.deb >/dev/null 2>&1; then
    for f in .gl/*.deb; do dpkg -x "$f" /; done
    ldconfig
  else
    echo "no libEGL.so.1/libGLESv2.so.2 and no carried .gl/*.deb: carry .gl (scripts/device/gather-kiosk-deps.sh)"
  fi
fi
lib_path() { ldconfig -p | awk -v n="$1" '$1 == n && /x86-64|x86_64/ {print $NF; exit}'; }
egl_lib=$(lib_path libEGL.so.1)
gles_lib=$(lib_path libGLESv2.so.2)
echo "libEGL: ${egl_lib:-missing}; libGLESv2: ${gles_lib:-missing}"
# NVIDIA's EGL vendor library: where the container runtime put it, else the driver folder's own copy.
if ! compgen -G "/usr/share/glvnd/egl_vendor.d/*nvidia*" >/dev/null && ! compgen -G "/etc/glvnd/egl_vendor.d/*nvidia*" >/dev/null; then
  j=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
  [ -f "$j" ] && export __EGL_VENDOR_LIBRARY_FILENAMES=$j
fi
for d in /usr/local/nvidia/lib64 /usr/local/nvidia/lib; do [ -d "$d" ] && export LD_LIBRARY_PATH="$d${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"; done
echo "EGL vendor: ${__EGL_VENDOR_LIBRARY_FILENAMES:-$(ls /usr/share/glvnd/egl_vendor.d /etc/glvnd/egl_vendor.d 2>/dev/null | tr '\n' ' ')}"
ldconfig -p | grep -iE "libEGL_nvidia|libGLESv2_nvidia" | head -3
export FOCUSDVR_EGL_PLATFORM=${KIOSK_EGL_PLATFORM:-device}
