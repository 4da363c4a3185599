#!/usr/bin/env python3
"""The DoF speed targets, read from one sitting's bench reports (scripts/device/gpu-perf.sh's reports/ folder).

    scripts/bench/gpu-targets.py REPORTS_DIR > targets.md

REPORTS_DIR holds the step folders gpu-perf.sh writes (micro/, rocking/, skip-off/, skip-on/, n30/, n-thesis/,
...), each with report.json (or rocking.json). Prints one markdown table: each target, the measured value per
scene and size, the device it ran on, and whether it is met; each DoF share with the step and fetch counts that
bound it (step_balance). A step that did not run is said to be missing, never guessed. Only numbers from the same
folder tree are compared (one GPU, one sitting).
"""
import json
import os
import sys


def load(folder, name="report.json"):
    path = os.path.join(folder, name)
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def size(v):
    return "%dx%d" % tuple(v)


def row(rows, target, where, value, goal, met, device):
    rows.append((target, where, value, goal, "yes" if met else "**no**", device))


def cell(report, scene, backend, image, method):
    for c in report["cells"]:
        if c["scene"] == scene and c["backend"] == backend and size(c["image"]) == image and c["method"] == method:
            return c
    return None


def step_balance(report, q):
    """What bounds a DoF share: the steps and the texture fetches each method really made (the counting twins'
    counts) and each one's time per step. share = (FF steps / DoF steps) / (DoF time a step / FF time a step), so a
    DoF step as cheap as a full-focus step would give at most FF steps / DoF steps, and a DoF fetch as cheap as a
    full-focus one (every step without a fetch free) at most FF fetches / DoF fetches."""
    where = (q["scene"], q["backend"], size(q["image"]))
    ff, st = cell(report, *where, "full-focus"), cell(report, *where, "stochastic")
    if not ff or not st or not ff.get("steps") or not st.get("steps"):
        return ""
    steps = st["steps"] / ff["steps"]
    per_step = (st["ms_median"] / st["steps"]) / (ff["ms_median"] / ff["steps"])
    text = "; DoF: %.2fx the steps at %.2fx the time a step (at equal cost a step at most %.0f%%" % (
        steps, per_step, 100 / steps)
    if ff.get("volume_fetches") and st.get("volume_fetches"):
        text += "; %.2fx the fetches, at equal cost a fetch at most %.0f%%" % (
            st["volume_fetches"] / ff["volume_fetches"], 100 * ff["volume_fetches"] / st["volume_fetches"])
    return text + ")"


def main():
    root = sys.argv[1]
    rows, missing = [], []

    def ratios(step, target, key, goal, fmt, better):
        r = load(os.path.join(root, step))
        if r is None:
            missing.append("%s (%s/)" % (target, step))
            return
        device = "; ".join(r["machine"]["devices"])
        for q in r["ratios"]:
            v = q.get(key, 0)
            if v <= 0:
                continue
            extra = ""
            if q.get("full_kernel_points_per_step", 0) > 0:
                extra = ", mean n^2 %.0f" % q["full_kernel_points_per_step"]
            elif q.get("full_kernel_fetches_per_step", 0) > 0:
                extra = ", full-kernel fetches/step %.0f" % q["full_kernel_fetches_per_step"]
            if key == "dof_share_of_full_focus":
                extra += step_balance(r, q)
            row(rows, target, "%s %s %s" % (q["scene"], q["backend"], size(q["image"])), fmt(v) + extra,
                goal, better(v), device)

    pct = lambda v: "%.1f%%" % (100 * v)
    ratios("skip-off", "DoF share, skipping off", "dof_share_of_full_focus", ">= 80%", pct, lambda v: v >= 0.8)
    ratios("skip-on", "DoF share, skipping on", "dof_share_of_full_focus", ">= 50%", pct, lambda v: v >= 0.5)
    ratios("n30", "stochastic vs full kernel, n = 30", "stochastic_over_full_kernel", ">= 268x",
           lambda v: "%.0fx" % v, lambda v: v >= 268)
    ratios("n30-skip", "stochastic vs full kernel, n = 30, skipping on", "stochastic_over_full_kernel", "reported",
           lambda v: "%.0fx" % v, lambda v: True)
    # The prefiltered estimator (a bench method, not the default: kernels/prefilter.h): its own share of full focus,
    # where the report timed it.
    for step, target in (("skip-off", "prefiltered share, skipping off"), ("skip-on", "prefiltered share, skipping on")):
        r = load(os.path.join(root, step))
        for ff in (r or {}).get("cells", []):
            if ff["method"] != "full-focus" or ff["backend"] != "cuda":
                continue
            pf = cell(r, ff["scene"], ff["backend"], size(ff["image"]), "prefiltered")
            if pf and pf.get("ms_median", 0) > 0:
                row(rows, target, "%s %s %s" % (ff["scene"], ff["backend"], size(ff["image"])),
                    "%.1f%% (%.3f vs %.3f ms)" % (100 * ff["ms_median"] / pf["ms_median"], pf["ms_median"],
                                                  ff["ms_median"]),
                    "reported (its error is in the report's error-against-time table)", True,
                    "; ".join(r["machine"]["devices"]))
    # The thesis scene at growing apertures (n-thesis-A/): the speed-up against the full kernel's mean n^2.
    for d in sorted((d for d in os.listdir(root) if d.startswith("n-thesis")), key=lambda d: int(d.split("-")[-1])
                    if d.split("-")[-1].isdigit() else 0):
        ratios(d, "stochastic vs full kernel, thesis scene, aperture %s mm" % d.split("-")[-1],
               "stochastic_over_full_kernel", "reported (thesis 268x at mean n^2 about 535)", lambda v: "%.1fx" % v,
               lambda v: True)

    # "auto" skipping (app/kiosk/skip_choice.h) keeps whichever way is faster for each kind of frame: what it
    # picks for each cell timed both ways in this sitting.
    on, off = load(os.path.join(root, "skip-on")), load(os.path.join(root, "skip-off"))
    if on and off:
        for c in on["cells"]:
            if c["method"] in ("fetch-only", "full-kernel") or c["backend"] != "cuda":
                continue
            o = cell(off, c["scene"], c["backend"], size(c["image"]), c["method"])
            if o is None:
                continue
            keep = "on" if c["ms_median"] <= o["ms_median"] else "off"
            row(rows, "empty-space skipping \"auto\" keeps", "%s %s %s" % (c["scene"], size(c["image"]), c["method"]),
                "%s: on %.2f ms, off %.2f ms" % (keep, c["ms_median"], o["ms_median"]), "the faster way", True,
                c["device"])

    micro = load(os.path.join(root, "micro"))
    if micro is None:
        missing.append("1080p frame times, ceiling and 16-SM proxy (micro/)")
    else:
        dev = micro["machine"]["devices"][0]  # the whole GPU: the texture microbench runs there
        for scene, method, goal in (("ct-angio-avm", "stochastic", 2.0), ("phantom-large", "full-pipeline", 1.0)):
            c = cell(micro, scene, "cuda", "1920x1080", method)
            if c:
                row(rows, "1080p %s" % method, scene + " cuda", "%.2f ms" % c["ms_median"], "<= %.1f ms" % goal,
                    c["ms_median"] <= goal, c["device"])
        for scene in ("ct-angio-avm", "phantom-large"):
            c = cell(micro, scene, "cuda-sm16", "1920x1080", "full-pipeline")
            if c:
                fps = 1000.0 / c["ms_median"]
                row(rows, "16-SM proxy, 1080p full pipeline", scene, "%.2f ms = %.1f fps" % (c["ms_median"], fps),
                    ">= 30 fps", fps >= 30, c["device"])
        tc = [t for t in micro.get("texture_ceiling", []) if t["format"] == "u16"]
        for c in micro["cells"]:
            if c["method"] != "fetch-only" or c["backend"] != "cuda" or not tc:
                continue
            dim = max(c["volume"]["dims"])
            best = min(tc, key=lambda t: abs(t["size"] - dim))
            f = c["samples_per_s"] / best["samples_per_s"]
            row(rows, "fetch-only within 80% of the u16 ceiling", "%s %s" % (c["scene"], size(c["image"])),
                "%.3g vs %.3g samples/s = %.0f%%" % (c["samples_per_s"], best["samples_per_s"], 100 * f), ">= 80%",
                f >= 0.8, c["device"])
        for t in micro.get("texture_ceiling", []):
            row(rows, "texture ceiling", "%s %d^3" % (t["format"], t["size"]), "%.3g samples/s" % t["samples_per_s"],
                "measured", True, dev)

    rock = load(os.path.join(root, "rocking"), "rocking.json")
    if rock is None:
        missing.append("rocking cache, K = 16 at 1080p (rocking/)")
    else:
        for r in rock["records"]:
            gpu = ""
            if r.get("gpu_used_after_fill_bytes", -1) >= 0:
                gpu = ", GPU memory in use %.0f MiB (context alone %.0f MiB)" % (
                    r["gpu_used_after_fill_bytes"] / 2**20, r["gpu_used_before_renderer_bytes"] / 2**20)
            row(rows, "rocking K = %d" % r["poses"], "%s %s %s" % (r["scene"], r["backend"], r["size"]),
                "%.1f ms a converged pose (%d frames), cache filled in %.2f s; host cache %.1f MB%s" % (
                    r["pose_ms_median"], r["frames_per_pose"], r["fill_ms"] / 1000, r["cache_bytes_host"] / 1e6, gpu),
                "reported", True, r["device"])

    print("| target | where | measured | goal | met | device |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print("| " + " | ".join(r) + " |")
    for m in missing:
        print("\nnot measured: " + m)


if __name__ == "__main__":
    main()
