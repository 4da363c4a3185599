#!/usr/bin/python3
"""focusdvr's CPU full focus against VTK's CPU ray caster (vtkFixedPointVolumeRayCastMapper), same machine, same
run, interleaved: round after round, VTK renders each scan, then focusdvr-bench renders it, so both see the same
load on a shared machine and the ratio within a round is what counts.

VTK gets exactly our view: focusdvr-render --json prints the camera the renderer casts (patient mm) and the volume's
index-to-patient map; VTK's volume gets that map as its user matrix (so VTK's world is our patient space) and its
camera our position, view direction, up vector and vertical view angle, with no ResetCamera. Its sample count is
checked, not assumed: a constant volume with the scan's geometry and a per-sample opacity a (opacity unit distance =
sample distance, so no correction) renders 1 - (1 - a)^N per pixel; N is read back from the image and compared, per
pixel, with the chord of our rays through VTK's volume box divided by the sample distance. The same pass checks the
camera: the pixels VTK covers must be the pixels our rays cover.

Needs Debian's python3-vtk9 and python3-numpy and an X display (run under xvfb-run), and built focusdvr-render and
focusdvr-bench (CUDA off is fine):

    xvfb-run -a scripts/bench/vtk-compare.py --build build --rounds 6 --repeats 3 --json OUT.json

Times: wall ms per frame (VTK: around vtkRenderWindow::Render, which includes drawing the cast image; also the
mapper's own GetTimeToDraw; focusdvr: focusdvr-bench's CPU full-focus cell, the renderer's frame time), and CPU ms
per frame (user + system of all threads: VTK in this process, focusdvr from focusdvr-render runs with 1 and 1 + R
frames), which other load on a shared machine disturbs less than wall time.

Prints a Markdown report on stdout (progress on stderr)."""
import argparse
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import tomllib

import numpy as np
import vtk  # noqa: E402  (Debian python3-vtk9)
from vtk.util import numpy_support

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENES = ["engine", "ct-angio-avm"]


def log(*a):
    print(*a, file=sys.stderr, flush=True)


def scene_tf(scene):
    """Opacity and colour points of a bench scene's materials (values in the scene's units)."""
    opacity, colour = [], []
    for m in scene["tf"]["material"]:
        pts = m["opacity"]
        opacity += [(float(v), float(a)) for v, a in pts]
        r, g, b = m.get("color", [1.0, 1.0, 1.0])
        colour += [(float(pts[0][0]), r, g, b), (float(pts[-1][0]), r, g, b)]
    return sorted(opacity), sorted(colour)


def our_settings(size, step):
    return ["--set", 'effects.dof="off"', "--set", "quality.samples_per_ray=0", "--set", f"quality.step_mm={step}",
            "--set", f"quality.width={size}", "--set", f"quality.height={size}"]


def our_view(build, scene_file, volume, size, step, tmp):
    """The camera and geometry focusdvr renders the scene with (focusdvr-render --json)."""
    out = os.path.join(tmp, "view.pfm")
    cmd = [os.path.join(build, "app/cli/focusdvr-render"), scene_file, "--volume", volume, "--out", out, "--json"]
    return json.loads(subprocess.check_output(cmd + our_settings(size, step)))


def vtk_camera(ren, view, size):
    """Our camera, unchanged: position, focal point along our view axis, up vector, vertical view angle."""
    c = view["camera"]
    pos, fwd, up = np.array(c["position"]), np.array(c["forward"]), np.array(c["up"])
    cam = ren.GetActiveCamera()
    cam.SetPosition(*pos)
    cam.SetFocalPoint(*(pos + fwd * 100.0))
    cam.SetViewUp(*up)
    cam.UseHorizontalViewAngleOff()
    cam.SetViewAngle(math.degrees(2.0 * math.atan(0.5 * c["pixel_pitch"] * size)))
    cam.SetClippingRange(0.1, 1.0e5)  # never cuts the volume
    return cam


def user_matrix(view, image):
    """VTK data coordinates (origin + spacing * index) -> our patient mm."""
    m = np.array(view["index_to_patient"])
    A, t = m[:, :3], m[:, 3]
    s, o = np.array(image.GetSpacing()), np.array(image.GetOrigin())
    B = A / s  # columns scaled: index = (p - o) / s
    mat = vtk.vtkMatrix4x4()
    for r in range(3):
        for col in range(3):
            mat.SetElement(r, col, B[r, col])
        mat.SetElement(r, 3, t[r] - B[r] @ o)
    return mat


class VtkScene:
    """One scan in VTK: reader, mapper, property, an off-screen window of our size, our camera."""

    def __init__(self, path, view, opacity, colour, threads, size, step):
        self.reader = vtk.vtkNIFTIImageReader()
        self.reader.SetFileName(path)
        self.reader.Update()
        self.image = self.reader.GetOutput()
        if list(self.image.GetDimensions()) != list(view["dims"]):
            raise SystemExit(f"{path}: VTK reads dims {self.image.GetDimensions()}, focusdvr {view['dims']}")
        # The reader leaves scl_slope/scl_inter unapplied; focusdvr's "raw" values include them.
        slope = self.reader.GetRescaleSlope() or 1.0
        inter = self.reader.GetRescaleIntercept()
        self.mapper = vtk.vtkFixedPointVolumeRayCastMapper()
        self.mapper.SetInputData(self.image)
        self.mapper.SetNumberOfThreads(threads)
        self.mapper.AutoAdjustSampleDistancesOff()
        self.mapper.LockSampleDistanceToInputSpacingOff()
        self.mapper.SetSampleDistance(step)
        self.mapper.SetInteractiveSampleDistance(step)
        self.mapper.SetImageSampleDistance(1.0)
        self.mapper.IntermixIntersectingGeometryOff()  # nothing to intermix; spares it the depth buffer read
        otf = vtk.vtkPiecewiseFunction()
        for v, a in opacity:
            otf.AddPoint((v - inter) / slope, a)
        ctf = vtk.vtkColorTransferFunction()
        for v, r, g, b in colour:
            ctf.AddRGBPoint((v - inter) / slope, r, g, b)
        self.prop = vtk.vtkVolumeProperty()
        self.prop.SetScalarOpacity(otf)
        self.prop.SetColor(ctf)
        self.prop.SetInterpolationTypeToLinear()
        self.prop.ShadeOff()
        self.prop.SetScalarOpacityUnitDistance(1.0)  # our TFs give opacity per 1 mm (tf.reference_step_mm)
        self.volume = vtk.vtkVolume()
        self.volume.SetMapper(self.mapper)
        self.volume.SetProperty(self.prop)
        self.volume.SetUserMatrix(user_matrix(view, self.image))
        self.ren = vtk.vtkRenderer()
        self.ren.SetBackground(0, 0, 0)
        self.ren.AddVolume(self.volume)
        self.win = vtk.vtkRenderWindow()
        self.win.SetOffScreenRendering(1)
        self.win.SetSize(size, size)
        self.win.AddRenderer(self.ren)
        vtk_camera(self.ren, view, size)
        self.size = size

    def time_frames(self, repeats):
        """Wall ms per frame, the mapper's own ray-cast ms, and CPU ms (all threads of this process) per frame."""
        wall, cast, cpu = [], [], []
        for _ in range(repeats):
            self.volume.Modified()
            c, t = time.process_time(), time.perf_counter()
            self.win.Render()
            wall.append((time.perf_counter() - t) * 1000.0)
            cpu.append((time.process_time() - c) * 1000.0)
            cast.append(self.mapper.GetTimeToDraw() * 1000.0)  # the ray cast alone, as the mapper measured it
        return wall, cast, cpu

    def red(self):
        grab = vtk.vtkWindowToImageFilter()
        grab.SetInput(self.win)
        grab.ReadFrontBufferOff()
        grab.SetInputBufferTypeToRGB()
        grab.Update()
        a = numpy_support.vtk_to_numpy(grab.GetOutput().GetPointData().GetScalars())
        return a.reshape(self.size, self.size, 3)[:, :, 0].astype(np.float64) / 255.0  # bottom row first


def vtk_samples_per_pixel(view, image, threads, size, step, a=0.0012):
    """VTK's samples per ray, read back from a constant volume with the scan's geometry: with per-sample opacity a,
    white colour and a black background a pixel is 1 - (1 - a)^N."""
    const = vtk.vtkImageData()
    const.SetDimensions(image.GetDimensions())
    const.SetSpacing(image.GetSpacing())
    const.SetOrigin(image.GetOrigin())
    const.AllocateScalars(vtk.VTK_UNSIGNED_SHORT, 1)
    const.GetPointData().GetScalars().Fill(1000)
    mapper = vtk.vtkFixedPointVolumeRayCastMapper()
    mapper.SetInputData(const)
    mapper.SetNumberOfThreads(threads)
    mapper.AutoAdjustSampleDistancesOff()
    mapper.SetSampleDistance(step)
    mapper.SetInteractiveSampleDistance(step)
    mapper.SetImageSampleDistance(1.0)
    mapper.IntermixIntersectingGeometryOff()
    otf = vtk.vtkPiecewiseFunction()
    otf.AddPoint(0, a)
    otf.AddPoint(65535, a)
    ctf = vtk.vtkColorTransferFunction()
    ctf.AddRGBPoint(0, 1, 1, 1)
    ctf.AddRGBPoint(65535, 1, 1, 1)
    prop = vtk.vtkVolumeProperty()
    prop.SetScalarOpacity(otf)
    prop.SetColor(ctf)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()
    prop.SetScalarOpacityUnitDistance(step)  # a is the opacity of one sample: no distance correction
    vol = vtk.vtkVolume()
    vol.SetMapper(mapper)
    vol.SetProperty(prop)
    vol.SetUserMatrix(user_matrix(view, image))
    ren = vtk.vtkRenderer()
    ren.SetBackground(0, 0, 0)
    ren.AddVolume(vol)
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(size, size)
    win.AddRenderer(ren)
    vtk_camera(ren, view, size)
    win.Render()
    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.ReadFrontBufferOff()
    grab.SetInputBufferTypeToRGB()
    grab.Update()
    px = numpy_support.vtk_to_numpy(grab.GetOutput().GetPointData().GetScalars()).reshape(size, size, 3)
    alpha = np.clip(px[:, :, 0].astype(np.float64) / 255.0, 0.0, 0.999)
    return np.log1p(-alpha) / math.log1p(-a)  # bottom row first


def our_chord_samples(view, dims, size, step, lo_pad):
    """Per pixel (bottom row first, like VTK's image): the chord of our ray through the index box
    [-lo_pad, dims - 1 + lo_pad] divided by the step (lo_pad 0: VTK's box of voxel centres; 0.5: ours)."""
    c = view["camera"]
    pos, r, u, f = (np.array(c[k]) for k in ("position", "right", "up", "forward"))
    m = np.array(view["index_to_patient"])
    A, t = m[:, :3], m[:, 3]
    Ainv = np.linalg.inv(A)
    px = (np.arange(size) + 0.5 - 0.5 * size) * c["pixel_pitch"]
    py = (0.5 * size - np.arange(size) - 0.5) * c["pixel_pitch"]  # top row first
    d = f[None, None, :] + r[None, None, :] * px[None, :, None] + u[None, None, :] * py[:, None, None]
    d /= np.linalg.norm(d, axis=2, keepdims=True)
    o = Ainv @ (pos - t)
    di = d @ Ainv.T
    lo = np.full(3, -lo_pad)
    hi = np.array(dims, dtype=np.float64) - 1.0 + lo_pad
    with np.errstate(divide="ignore", invalid="ignore"):
        ta = (lo - o) / di
        tb = (hi - o) / di
    t0 = np.nanmax(np.minimum(ta, tb), axis=2).clip(min=0.0)
    t1 = np.nanmin(np.maximum(ta, tb), axis=2)
    chord = np.clip(t1 - t0, 0.0, None)
    return (chord / step)[::-1, :]  # bottom row first


def child_cpu_ms(cmd):
    """CPU time (user + system, all threads) of a child process, in ms."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.check_call(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return 1000.0 * ((after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))


def our_cpu_per_frame(build, scene_file, volume, size, step, frames, baseline_ms, tmp):
    """focusdvr's CPU ms per full-focus frame: focusdvr-render with 1 + frames frames, less the 1-frame run's CPU
    time (loading, set-up, the first frame), divided by frames."""
    cmd = [os.path.join(build, "app/cli/focusdvr-render"), scene_file, "--volume", volume,
           "--out", os.path.join(tmp, "cpu.pfm"), "--frames", str(1 + frames)] + our_settings(size, step)
    return (child_cpu_ms(cmd) - baseline_ms) / frames


def our_cpu_baseline(build, scene_file, volume, size, step, tmp):
    cmd = [os.path.join(build, "app/cli/focusdvr-render"), scene_file, "--volume", volume,
           "--out", os.path.join(tmp, "cpu.pfm"), "--frames", "1"] + our_settings(size, step)
    return min(child_cpu_ms(cmd) for _ in range(3))


def bench_once(build, data, scene, size, step, repeats, out):
    """focusdvr-bench's CPU full-focus cell for one scene: median ms, its ms list, ray steps, fetch-only steps."""
    cmd = [os.path.join(build, "app/bench/focusdvr-bench"), "--backends", "cpu", "--methods", "full-focus",
           "--scenes", scene, "--sizes", f"{size}x{size}", "--data", data, "--set", "quality.samples_per_ray=0",
           "--set", f"quality.step_mm={step}", "--repeats", str(repeats), "--cpu-window", "full", "--quiet",
           "--out", out]
    subprocess.check_call(cmd, stdout=subprocess.DEVNULL, cwd=ROOT)
    with open(os.path.join(out, "report.json")) as f:
        rep = json.load(f)
    cells = {c["method"]: c for c in rep["cells"] if c["scene"] == scene}
    ff, fo = cells["full-focus"], cells.get("fetch-only", {})
    return ff["ms"], ff["steps"], fo.get("steps"), ff["device"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", default=os.path.join(ROOT, "../shared/data"))
    ap.add_argument("--build", default=os.path.join(ROOT, "build"), help="focusdvr build folder")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=6, help="interleaved rounds (VTK, focusdvr) per scan")
    ap.add_argument("--repeats", type=int, default=3, help="timed frames per tool per round")
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--step", type=float, default=0.5, help="sample distance in mm for both")
    ap.add_argument("--scenes", default=",".join(SCENES))
    ap.add_argument("--json", help="also write every number here")
    a = ap.parse_args()
    data, build = os.path.abspath(a.data), os.path.abspath(a.build)
    result = {"vtk": vtk.vtkVersion.GetVTKVersion(), "threads": a.threads, "size": a.size, "step_mm": a.step,
              "rounds": a.rounds, "repeats": a.repeats, "loadavg_before": open("/proc/loadavg").read().strip(),
              "scenes": {}}
    tmp = tempfile.mkdtemp(prefix="vtk-compare-")
    scenes = {}
    for name in a.scenes.split(","):
        scene_file = os.path.join(ROOT, "app/bench/scenes", name + ".toml")
        with open(scene_file, "rb") as f:
            scene = tomllib.load(f)
        volume = os.path.join(data, scene["volume"]["source"])
        view = our_view(build, scene_file, volume, a.size, a.step, tmp)
        op, col = scene_tf(scene)
        vs = VtkScene(volume, view, op, col, a.threads, a.size, a.step)
        # The sample-count and camera check (once; untimed).
        n_vtk = vtk_samples_per_pixel(view, vs.image, a.threads, a.size, a.step)
        n_box = our_chord_samples(view, view["dims"], a.size, a.step, 0.0)
        n_ours_box = our_chord_samples(view, view["dims"], a.size, a.step, 0.5)
        cover_vtk, cover_ours = n_vtk > 0.5, n_box > 0.5
        inter = int(np.sum(cover_vtk & cover_ours))
        union = int(np.sum(cover_vtk | cover_ours))
        both = cover_vtk & cover_ours & (n_box > 20)
        rel = np.abs(n_vtk[both] - n_box[both]) / n_box[both]
        check = {
            "vtk_samples_plain_march": float(n_vtk.sum()),
            "expected_samples_vtk_box": float(n_box.sum()),
            "ratio": float(n_vtk.sum() / max(n_box.sum(), 1.0)),
            "coverage_iou": inter / max(union, 1),
            "median_rel_diff_per_pixel": float(np.median(rel)) if rel.size else None,
            "p95_rel_diff_per_pixel": float(np.percentile(rel, 95)) if rel.size else None,
            "our_box_plain_march_samples": float(n_ours_box.sum()),
        }
        log(f"{name}: sample check {check}")
        vs.time_frames(2)  # warm-up
        baseline = our_cpu_baseline(build, scene_file, volume, a.size, a.step, tmp)
        scenes[name] = (vs, check, scene_file, volume, baseline)
        result["scenes"][name] = {"check": check, "rounds": []}

    for rnd in range(a.rounds):
        for name, (vs, _, scene_file, volume, baseline) in scenes.items():
            wall, cast, cpu = vs.time_frames(a.repeats)
            ours, steps, fetch_steps, device = bench_once(build, data, name, a.size, a.step, a.repeats,
                                                          os.path.join(tmp, f"bench-{name}-{rnd}"))
            ours_cpu = our_cpu_per_frame(build, scene_file, volume, a.size, a.step, a.repeats, baseline, tmp)
            r = {"vtk_wall_ms": wall, "vtk_cast_ms": cast, "vtk_cpu_ms": cpu, "focusdvr_ms": ours,
                 "focusdvr_cpu_ms_per_frame": ours_cpu, "focusdvr_steps": steps,
                 "focusdvr_fetch_only_steps": fetch_steps, "focusdvr_device": device,
                 "ratio_focusdvr_over_vtk_wall": statistics.median(ours) / statistics.median(wall),
                 "ratio_focusdvr_over_vtk_cpu": ours_cpu / statistics.median(cpu)}
            log(f"round {rnd} {name}: VTK {statistics.median(wall):.1f} ms (cast {statistics.median(cast):.1f}, "
                f"CPU {statistics.median(cpu):.1f}), focusdvr {statistics.median(ours):.1f} ms (CPU {ours_cpu:.1f}), "
                f"wall ratio {r['ratio_focusdvr_over_vtk_wall']:.2f}, CPU ratio {r['ratio_focusdvr_over_vtk_cpu']:.2f}")
            result["scenes"][name]["rounds"].append(r)
    result["loadavg_after"] = open("/proc/loadavg").read().strip()

    print(f"VTK {result['vtk']} vtkFixedPointVolumeRayCastMapper vs focusdvr CPU full focus, {a.threads} threads, "
          f"{a.size}x{a.size}, sample distance {a.step} mm, {a.rounds} interleaved rounds x {a.repeats} frames")
    print(f"load average before: {result['loadavg_before']}; after: {result['loadavg_after']}\n")
    print("Wall ms per frame (each tool's median over all rounds, and its best frame), the per-round ratio of "
          "medians, and CPU ms per frame (user + system, both threads):\n")
    print("| scan | VTK ms median / best | VTK ray cast ms | focusdvr ms median / best | focusdvr / VTK: rounds "
          "(median) | best / best | VTK CPU ms | focusdvr CPU ms | CPU ratio: rounds (median) |")
    print("|---|---:|---:|---:|---|---:|---:|---:|---|")
    for name, s in result["scenes"].items():
        rs = s["rounds"]
        wall = [x for r in rs for x in r["vtk_wall_ms"]]
        cast = [x for r in rs for x in r["vtk_cast_ms"]]
        cpu = [x for r in rs for x in r["vtk_cpu_ms"]]
        ours = [x for r in rs for x in r["focusdvr_ms"]]
        ours_cpu = [r["focusdvr_cpu_ms_per_frame"] for r in rs]
        wr = [r["ratio_focusdvr_over_vtk_wall"] for r in rs]
        cr = [r["ratio_focusdvr_over_vtk_cpu"] for r in rs]
        s["summary"] = {"vtk_wall_ms_median": statistics.median(wall), "vtk_wall_ms_min": min(wall),
                        "vtk_cast_ms_median": statistics.median(cast), "vtk_cpu_ms_median": statistics.median(cpu),
                        "focusdvr_ms_median": statistics.median(ours), "focusdvr_ms_min": min(ours),
                        "focusdvr_cpu_ms_median": statistics.median(ours_cpu),
                        "wall_ratio_median_of_rounds": statistics.median(wr), "wall_ratio_best": min(ours) / min(wall),
                        "cpu_ratio_median_of_rounds": statistics.median(cr)}
        m = s["summary"]
        print(f"| {name} | {m['vtk_wall_ms_median']:.1f} / {m['vtk_wall_ms_min']:.1f} | "
              f"{m['vtk_cast_ms_median']:.1f} | "
              f"{m['focusdvr_ms_median']:.1f} / {m['focusdvr_ms_min']:.1f} | "
              f"{', '.join(f'{x:.2f}' for x in wr)} ({m['wall_ratio_median_of_rounds']:.2f}) | "
              f"{m['wall_ratio_best']:.2f} | {m['vtk_cpu_ms_median']:.1f} | {m['focusdvr_cpu_ms_median']:.1f} | "
              f"{', '.join(f'{x:.2f}' for x in cr)} ({m['cpu_ratio_median_of_rounds']:.2f}) |")
    print("\nSample counts per frame (plain march: no skipping, no early termination):\n")
    print("| scan | VTK, read back | expected for VTK's box | VTK / expected | per-pixel median / p95 rel. diff | "
          "coverage IoU | focusdvr fetch-only steps | focusdvr steps (skipping, early termination) |")
    print("|---|---:|---:|---:|---|---:|---:|---:|")
    for name, s in result["scenes"].items():
        c, r0 = s["check"], s["rounds"][0]
        print(f"| {name} | {c['vtk_samples_plain_march']:.4g} | {c['expected_samples_vtk_box']:.4g} | "
              f"{c['ratio']:.3f} | {c['median_rel_diff_per_pixel']:.3f} / {c['p95_rel_diff_per_pixel']:.3f} | "
              f"{c['coverage_iou']:.4f} | {r0['focusdvr_fetch_only_steps']:.4g} | {r0['focusdvr_steps']:.4g} |")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(result, f, indent=2)


if __name__ == "__main__":
    main()
