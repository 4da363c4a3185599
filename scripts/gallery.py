#!/usr/bin/env python3
"""Renders the thesis-effects gallery for a scene: full focus, DoF focused near and far, TFBB with the lumen in
focus, TFBB with each FBCC mode, DoF+TFBB+FBCC, and the three blurred-edge highlights.

    scripts/gallery.py [--render build/app/cli/focusdvr-render] [--backend cpu] [--out out/gallery]

Scenes: the built-in phantom and config/scenes/ct-angio-avm.toml (skipped when ../shared/data is missing). One
PNG per image plus a contact sheet per scene (when ImageMagick's montage is installed)."""
import argparse
import json
import os
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def render(tool, scene, out, sets, backend, frames):
    cmd = [tool] + ([scene] if scene else []) + ["--out", out, "--json", "--backend", backend, "--frames", str(frames)]
    for s in sets:
        cmd += ["--set", s]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        sys.exit(f"gallery: {' '.join(cmd)} failed: {res.stderr.strip()}")
    return json.loads(res.stdout)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--render", default=os.path.join(ROOT, "build/app/cli/focusdvr-render"))
    ap.add_argument("--backend", default="cpu")
    ap.add_argument("--out", default=os.path.join(ROOT, "out/gallery"))
    ap.add_argument("--size", type=int, default=384)
    ap.add_argument("--frames", type=int, default=8, help="progressive frames per blurred image")
    ap.add_argument("--aperture", type=float, default=40.0)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    scenes = [("phantom", None, ["volume.phantom_size=192"])]
    avm = os.path.join(ROOT, "config/scenes/ct-angio-avm.toml")
    if os.path.exists(os.path.join(ROOT, "../shared/data/nifti/ct-angio-avm.nii.gz")):
        scenes.append(("ct-angio-avm", avm, []))
    for name, scene, base in scenes:
        base = base + [f"quality.width={a.size}", f"quality.height={a.size}", "effects.shading=true"]
        probe = render(a.render, scene, os.path.join(a.out, f"{name}-00-full-focus.png"), base, a.backend, 1)
        focus = probe["lens"]["focus_mm"]  # the camera's distance to the target: the middle of the volume
        dof = [f"lens.aperture_mm={a.aperture}", "effects.dof=stochastic"]
        tfbb = ["effects.tfbb=true", "tf.blur.vessel-wall=6", "tf.blur.bone=12"]
        images = [
            ("01-dof-near", dof + [f"lens.focus_mm={focus - 45}"]),
            ("02-dof-far", dof + [f"lens.focus_mm={focus + 45}"]),
            ("03-tfbb-lumen-in-focus", tfbb),
            ("04-tfbb-fbcc-gradient-red-blue", tfbb + ["effects.fbcc=gradient-red-blue"]),
            ("05-tfbb-fbcc-discrete-red-blue", tfbb + ["effects.fbcc=discrete-red-blue"]),
            ("06-tfbb-fbcc-discrete-yellow-cyan", tfbb + ["effects.fbcc=discrete-yellow-cyan"]),
            ("07-dof-tfbb-fbcc", dof + tfbb + [f"lens.focus_mm={focus - 45}", "effects.fbcc=discrete-red-blue"]),
            ("08-edge-neutral", dof + ["effects.edge=neutral", f"lens.focus_mm={focus - 80}"]),
            ("09-edge-dark", dof + ["effects.edge=dark", f"lens.focus_mm={focus - 80}"]),
            ("10-edge-light", dof + ["effects.edge=light", f"lens.focus_mm={focus - 80}"]),
        ]
        files = [os.path.join(a.out, f"{name}-00-full-focus.png")]
        for tag, sets in images:
            out = os.path.join(a.out, f"{name}-{tag}.png")
            info = render(a.render, scene, out, base + sets, a.backend, a.frames)
            print(f"{name} {tag}: {info['variant']} {info['render_ms_per_frame']:.1f} ms/frame on {info['device']}")
            files.append(out)
        if shutil.which("montage"):
            subprocess.run(["montage"] + files + ["-tile", "4x", "-geometry", "+2+2", "-background", "gray20",
                                                 os.path.join(a.out, f"{name}-sheet.png")], check=False)


if __name__ == "__main__":
    main()
