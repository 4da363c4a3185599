#!/usr/bin/env python3
"""Soak test of the headless kiosk (issue "Hardening", part 4): one kiosk process runs for DURATION seconds of wall
time with random control events every ~200 ms (time-compressed use), preset, FBCC, edge and blur changes, focus
sweeps, progressive refinement between bursts, volume changes (the config's scene is switched and the kiosk
reloaded with SIGHUP every 5 minutes) and a replayed ShuttleXpress capture that unplugs and replugs CYCLES times.
Every 10 s it samples the kiosk's resident memory, open file descriptors and (CUDA backend) GPU memory; every 60 s
it asks the kiosk for its state dump (SIGUSR1) to follow frames presented and render times. At the end it writes a
markdown report and exits 0 only when the kiosk exited cleanly and memory stayed flat.

    scripts/soak/soak.py [--duration 3700] [--cycles 1000] [--out results/soak-DATE.md] [--kiosk build/app/kiosk/focusdvr]
                         [--backend cpu|cuda] [--size 160x120] [--threads 1] [--warmup 300] [--reload-every 300]

The CPU kiosk runs with one OpenMP thread at low priority so the machine stays usable."""
import argparse
import datetime
import json
import os
import random
import signal
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

SCENE_A = """[volume]\nsource = "phantom:ct-angiography"\nphantom_size = %d\n[tf]\npreset = "ct-angiography"\n"""
SCENE_B = """[volume]\nsource = "phantom:sphere"\nphantom_size = 48\n[tf]\nunits = "raw"\n[[tf.material]]
name = "ball"\ncolor = [0.9, 0.8, 0.6]\nopacity = [[0.2, 0.0], [1.0, 0.1]]\nblur = 4\n"""


def make_capture(path, cycles, duration):
    """A ShuttleXpress capture (hid-recorder format) with `cycles` unplug/replug pairs spread over `duration`."""
    header = [l for l in open(os.path.join(ROOT, "tests/input/fixtures/shuttlexpress_unplug.hid")) if l[:2] in ("R:", "N:", "I:")]
    period = duration / cycles
    jog = 0
    with open(path, "w") as f:
        f.write("# soak: %d unplug/replug cycles\n" % cycles)
        f.writelines(header)
        for i in range(cycles):
            t = i * period
            for k in range(2):
                jog = (jog + 1) % 256
                f.write("E: %013.6f 5 00 %02x 00 00 00\n" % (t + 0.05 * k, jog))
            f.write("# focusdvr: unplug\n# focusdvr: replug\n")


def make_script(path, duration, rng):
    lines, t = [], 0
    controls = [("camera.yaw", "add", lambda: rng.uniform(-20, 20)), ("camera.pitch", "add", lambda: rng.uniform(-5, 5)),
                ("focus_distance", "add", lambda: rng.uniform(-30, 30)), ("aperture", "set", lambda: rng.uniform(0, 40)),
                ("focus_half_range", "set", lambda: rng.uniform(0, 20)), ("material.blur", "add", lambda: rng.choice([-1, 1])),
                ("material.select", "add", lambda: 1), ("camera.zoom", "add", lambda: rng.uniform(-0.2, 0.2))]
    triggers = ["fbcc.mode", "edge.color", "preset.next", "focus.pick"]
    while t < duration * 1000:
        burst = rng.randint(5, 40)  # a burst of moves, then a pause for progressive refinement
        for _ in range(burst):
            t += rng.randint(30, 250)
            r = rng.random()
            if r < 0.75:
                name, change, val = rng.choice(controls)
                lines.append("%d %s %s %.3f" % (t, name, change, val()))
            elif r < 0.95:
                lines.append("%d %s trigger" % (t, rng.choice(triggers)))
            else:
                lines.append("%d focus.sweep hold 1" % t)
                t += rng.randint(500, 3000)
                lines.append("%d focus.sweep hold 0" % t)
        t += rng.randint(500, 4000)
        if rng.random() < 0.02:
            lines.append("%d reset trigger" % t)
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return len(lines)


def gpu_memory_mib(pid):
    """The GPU memory nvidia-smi accounts to the process; where it lists no processes (a container's own pid
    namespace), the memory used on the first GPU, which the kiosk alone uses during a soak. None without nvidia-smi."""
    def query(args):
        try:
            return subprocess.run(["nvidia-smi"] + args + ["--format=csv,noheader,nounits"], capture_output=True,
                                  text=True, timeout=20).stdout
        except (OSError, subprocess.SubprocessError):
            return ""
    for line in query(["--query-compute-apps=pid,used_memory"]).splitlines():
        parts = [p.strip() for p in line.split(",")]
        if len(parts) == 2 and parts[0] == str(pid):
            return int(parts[1])
    used = query(["--query-gpu=memory.used"]).split()
    return int(used[0]) if used and used[0].isdigit() else None


def read_dump(path):
    try:
        return json.load(open(path))
    except (OSError, ValueError):
        return None


def sample(pid):
    with open("/proc/%d/status" % pid) as f:
        rss = next(int(l.split()[1]) for l in f if l.startswith("VmRSS:"))
    return rss, len(os.listdir("/proc/%d/fd" % pid))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=3700.0)
    ap.add_argument("--cycles", type=int, default=1000)
    ap.add_argument("--kiosk", default=os.path.join(ROOT, "build/app/kiosk/focusdvr"))
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "soak-%s.md" % datetime.date.today().isoformat()))
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--backend", default="cpu", choices=["cpu", "cuda"])
    ap.add_argument("--size", default="160x120")
    ap.add_argument("--threads", type=int, default=1, help="OpenMP threads of the CPU backend")
    ap.add_argument("--warmup", type=float, default=300.0, help="seconds before memory growth is counted")
    ap.add_argument("--reload-every", type=float, default=300.0, help="seconds between volume changes")
    ap.add_argument("--phantom-size", type=int, default=64, help="voxels per side of the CT-angiography phantom")
    a = ap.parse_args()
    rng = random.Random(a.seed)
    work = tempfile.mkdtemp(prefix="focusdvr-soak-")
    for name, text in (("a.toml", SCENE_A % a.phantom_size), ("b.toml", SCENE_B)):
        open(os.path.join(work, name), "w").write(text)
    config = os.path.join(work, "kiosk.toml")

    def write_config(scene):  # without unplug cycles no bindings: a build without the input hub can soak too
        bindings = 'bindings = "%s"\n' % os.path.join(ROOT, "config/bindings/shuttle.toml") if a.cycles else ""
        open(config, "w").write('[scene]\npath = "%s"\n%s' % (os.path.join(work, scene), bindings))

    write_config("a.toml")
    capture = os.path.join(work, "soak.hid")
    if a.cycles:
        make_capture(capture, a.cycles, max(a.duration - 60, a.duration / 2))
    script = os.path.join(work, "soak.script")
    events = make_script(script, a.duration, rng)
    env = dict(os.environ, OMP_NUM_THREADS=str(a.threads))
    dump_path = os.path.join(work, "dump.json")
    cmd = ["nice", "-n", "10", a.kiosk, "--config", config, "--display", "headless", "--size", a.size, "--backend",
           a.backend, "--script", script, "--dump-state", dump_path,
           "--state-file", os.path.join(work, "state.toml"), "--snapshot-dir", work] + (["--replay", capture] if a.cycles else [])
    log = open(os.path.join(work, "kiosk.log"), "w")
    proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)
    pid = proc.pid
    try:  # nice execs the kiosk, so the pid is the kiosk's
        start = time.time()
        samples, dumps, reloads, scene = [], [], 0, "a.toml"
        next_reload, next_dump = start + a.reload_every, start + 60
        while proc.poll() is None:
            now = time.time()
            try:
                rss, fds = sample(pid)
                gpu = gpu_memory_mib(pid) if a.backend == "cuda" else None
                samples.append((now - start, rss, fds, gpu))
            except (OSError, StopIteration):
                pass
            d = read_dump(dump_path)
            if d and (not dumps or d.get("frames") != dumps[-1][1].get("frames")):
                dumps.append((now - start, d))
            if now >= next_dump:
                os.kill(pid, signal.SIGUSR1)
                next_dump += 60
            if now >= next_reload:
                scene = "b.toml" if scene == "a.toml" else "a.toml"
                write_config(scene)
                os.kill(pid, signal.SIGHUP)
                reloads += 1
                next_reload += a.reload_every
            if now - start > a.duration + 600:
                proc.send_signal(signal.SIGTERM)
                break
            time.sleep(10)
        rc = proc.wait(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    elapsed = time.time() - start
    dump = read_dump(dump_path) or {}
    warm = [s for s in samples if s[0] >= a.warmup] or samples
    rss0, rss1 = warm[0][1], warm[-1][1]
    growth = 100.0 * (rss1 - rss0) / rss0 if rss0 else 0.0
    peak = max(s[1] for s in samples) if samples else 0
    fds = [s[2] for s in samples]
    gpus = [s[3] for s in warm if s[3] is not None]
    with open(a.out, "w") as f:
        f.write("# Kiosk soak, %s\n\n" % datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"))
        shown, argv = [], sys.argv[1:]  # without --kiosk/--out: no machine paths in a committed report
        while argv:
            x = argv.pop(0)
            if x in ("--kiosk", "--out"):
                argv = argv[1:]
            elif not x.startswith(("--kiosk=", "--out=")):
                shown.append(x)
        f.write("Command: `scripts/soak/soak.py %s` (headless kiosk, %s backend, %s, %s OpenMP thread(s) at nice 10).\n\n" % (
            " ".join(shown), a.backend.upper(), a.size, a.threads))
        f.write("| measure | value |\n|---|---|\n")
        f.write("| wall time | %.0f s |\n| exit code | %s |\n| scripted control events | %d |\n" % (elapsed, rc, events))
        f.write("| unplug/replug cycles in the replayed capture | %d |\n| volume changes (config switch + SIGHUP) | %d |\n" % (a.cycles, reloads))
        f.write("| resident memory after %.0f s warm-up / at the end / peak | %d / %d / %d KiB |\n" % (a.warmup, rss0, rss1, peak))
        f.write("| resident memory growth after warm-up | %.2f %% (target < 1 %%) |\n" % growth)
        f.write("| open file descriptors min / max | %s / %s |\n" % (min(fds) if fds else "-", max(fds) if fds else "-"))
        if gpus:
            f.write("| GPU memory of the process after warm-up min / max (nvidia-smi) | %d / %d MiB |\n" % (min(gpus), max(gpus)))
        f.write("| frames presented | %s |\n" % dump.get("frames", "-"))
        lat = dump.get("latency_ms", {})
        f.write("| control-to-present latency p50 / p99 (last %s of %s updates) | %.1f / %.1f ms |\n" % (
            min(lat.get("count", 0), 16384), lat.get("count", "-"), lat.get("p50", 0), lat.get("p99", 0)))
        if dumps:
            f.write("\nFrame rate and render time over the run (from the kiosk's state dump, SIGUSR1 every 60 s; render "
                    "p50 is over its last 16384 frames), one row per ~10 min:\n\n")
            f.write("| t s | frames | frames/s since last row | render p50 ms | frame p50 ms | heap in use KiB | heap arena KiB |\n"
                    "|---|---|---|---|---|---|---|\n")
            last = None
            for t, d in dumps:
                if last is not None and t - last[0] < 570 and (t, d) != dumps[-1]:
                    continue
                fps = (d["frames"] - last[1]["frames"]) / (t - last[0]) if last else d["frames"] / t
                tm = d.get("timing_ms", {})
                heap = d.get("heap", {})
                f.write("| %.0f | %d | %.1f | %.2f | %.2f | %d | %d |\n" % (
                    t, d["frames"], fps, tm.get("render", {}).get("p50", 0), tm.get("frame", {}).get("p50", 0),
                    heap.get("in_use_bytes", 0) // 1024, heap.get("arena_bytes", 0) // 1024))
                last = (t, d)
        f.write("\nResident memory, descriptors and GPU memory every 10 s (t s, RSS KiB, fds, GPU MiB), first and last 5 "
                "samples:\n\n```\n")
        for s in samples[:5] + [None] + samples[-5:]:
            f.write("...\n" if s is None else "%7.0f %8d %4d %s\n" % (s[0], s[1], s[2], "-" if s[3] is None else s[3]))
        f.write("```\n")
    print(open(a.out).read())
    kiosk_log = open(os.path.join(work, "kiosk.log")).read()
    open(a.out + ".kiosk.log", "w").write(kiosk_log)  # beside the report
    if rc != 0:
        print("kiosk exited with %s; the end of its log:\n%s" % (rc, "\n".join(kiosk_log.splitlines()[-30:])))
    sys.exit(0 if rc == 0 and growth < 1.0 else 1)


if __name__ == "__main__":
    main()
