#!/usr/bin/python3
"""Times VTK's CPU ray caster (vtkFixedPointVolumeRayCastMapper) on the same scans, image size and sample distance
as focusdvr-bench's CPU full-focus cells, on the same machine, for the side-by-side comparison of the issue
"Measure it" (part 3). Needs Debian's python3-vtk9 and an X display (run under xvfb-run).

    xvfb-run -a scripts/bench/vtk-compare.py [--data ../shared/data] [--threads 2] [--repeats 7]

The transfer functions and views are read from app/bench/scenes/{engine,ct-angio-avm}.toml (opacity per 1 mm there;
VTK's scalar opacity unit distance is set to 1 mm to match). Prints one line per scan: median ms per 512x512 frame.
Compare with, in the same session:
    focusdvr-bench --backends cpu --methods full-focus --scenes engine,ct-angio-avm --sizes 512x512 \
        --set quality.samples_per_ray=0 --set quality.step_mm=0.5 --repeats 5 --cpu-window full"""
import argparse
import os
import statistics
import time
import tomllib

import vtk  # noqa: E402  (Debian python3-vtk9)

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENES = ["engine", "ct-angio-avm"]


def scene_tf(scene):
    """Opacity and colour points of a bench scene's materials (values in the scene's units)."""
    opacity, colour = [], []
    for m in scene["tf"]["material"]:
        pts = m["opacity"]
        opacity += [(float(v), float(a)) for v, a in pts]
        r, g, b = m.get("color", [1.0, 1.0, 1.0])
        colour += [(float(pts[0][0]), r, g, b), (float(pts[-1][0]), r, g, b)]
    return sorted(opacity), sorted(colour)


def time_scene(path, azimuth, elevation, opacity, colour, threads, repeats, size=512):
    reader = vtk.vtkNIFTIImageReader()
    reader.SetFileName(path)
    reader.Update()
    # The reader leaves scl_slope/scl_inter unapplied; focusdvr's "raw" values include them.
    slope = reader.GetRescaleSlope() or 1.0
    inter = reader.GetRescaleIntercept()
    opacity = [((v - inter) / slope, a) for v, a in opacity]
    colour = [((v - inter) / slope, r, g, b) for v, r, g, b in colour]
    mapper = vtk.vtkFixedPointVolumeRayCastMapper()
    mapper.SetInputConnection(reader.GetOutputPort())
    mapper.SetNumberOfThreads(threads)
    mapper.AutoAdjustSampleDistancesOff()
    mapper.SetSampleDistance(0.5)
    mapper.SetInteractiveSampleDistance(0.5)
    mapper.SetImageSampleDistance(1.0)
    otf = vtk.vtkPiecewiseFunction()
    for v, a in opacity:
        otf.AddPoint(v, a)
    ctf = vtk.vtkColorTransferFunction()
    for v, r, g, b in colour:
        ctf.AddRGBPoint(v, r, g, b)
    prop = vtk.vtkVolumeProperty()
    prop.SetScalarOpacity(otf)
    prop.SetColor(ctf)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()
    prop.SetScalarOpacityUnitDistance(1.0)
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    ren = vtk.vtkRenderer()
    ren.AddVolume(volume)
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(size, size)
    win.AddRenderer(ren)
    ren.ResetCamera()
    cam = ren.GetActiveCamera()
    cam.SetViewAngle(30)
    cam.Azimuth(azimuth)
    cam.Elevation(elevation)
    ren.ResetCameraClippingRange()
    for _ in range(2):
        win.Render()  # warm-up
    times = []
    for i in range(repeats):
        volume.Modified()
        t = time.perf_counter()
        win.Render()
        times.append((time.perf_counter() - t) * 1000.0)
    return statistics.median(times), min(times)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", default=os.path.join(ROOT, "../shared/data"))
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=7)
    a = ap.parse_args()
    print(f"VTK {vtk.vtkVersion.GetVTKVersion()} vtkFixedPointVolumeRayCastMapper, {a.threads} threads, 512x512, "
          f"sample distance 0.5 mm")
    for name in SCENES:
        with open(os.path.join(ROOT, "app/bench/scenes", name + ".toml"), "rb") as f:
            scene = tomllib.load(f)
        op, col = scene_tf(scene)
        cam = scene.get("camera", {})
        med, best = time_scene(os.path.join(a.data, scene["volume"]["source"]), cam.get("yaw", 0), cam.get("pitch", 0),
                               op, col, a.threads, a.repeats)
        print(f"{name}: median {med:.1f} ms, min {best:.1f} ms")


if __name__ == "__main__":
    main()
