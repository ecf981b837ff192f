"""Throughput of `animkit batch solve` on the embedded LocalCluster (1 and 2 workers), and the
runner's overhead per item against the bare CLI run serially. Prints a table; not a test.

    PYTHONPATH=build/python ANIMKIT_CLI=build/animkit /usr/bin/python3 bench/python/bench_batch.py

Items (--source cmu, the default): 8 takes of 1200 frames (10 s at 120 Hz, the length of a
short CMU take) cut from CMU 01_01's markers, solved on CMU's own 01_01 skeleton with the
shipped subject marker set, per-frame solve, one thread each: CPU-bound items of about a
second. --source gait: 16 two-second windows (120 frames at 60 Hz) of the OpenSim gait2354
walking trial on its subject01_simbody.osim model with --smooth, items of a few tenths of a
second whose fixed cost (process start, model load) is a third of the total.
"""
import argparse
import concurrent.futures
import contextlib
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
GAIT = ROOT.parent / "shared" / "data" / "markers" / "opensim" / "gait2354_walk"
TRIAL, MODEL = GAIT / "subject01_walk1.trc", GAIT / "subject01_simbody.osim"
CMU_C3D = ROOT.parent / "shared" / "data" / "markers" / "cmu_01_01" / "01_01.c3d"
CMU_BVH = ROOT.parent / "shared" / "data" / "bvh" / "cmu" / "01_01.bvh"
CMU_SET = ROOT / "data" / "markersets" / "cmu41_subject01.json"
CMU_UNITS = 0.0254 / 0.45  # CMU's length unit: 1/0.45 inch


class Source:
    """Takes cut from one marker file (through animkit.markers), written as TRC files."""

    def __init__(self, path, options):
        import animkit
        self.animkit = animkit
        self.markers = animkit.markers.load(str(path))
        self.total = self.markers.positions.shape[0]
        self.options = options

    def cut(self, dst, first, count):
        m = self.markers
        part = self.animkit.markers.Markers(m.names, m.rate, m.positions[first:first + count],
                                            m.valid[first:first + count], units=m.source_units or "m")
        self.animkit.markers.save(str(dst), part)


def cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--source", choices=["cmu", "gait"], default="cmu")
    ap.add_argument("--items", type=int, help="default 8 (cmu), 16 (gait)")
    ap.add_argument("--frames", type=int, help="frames per take (default 1200 of CMU's 2751, 120 of the gait's 151)")
    ap.add_argument("--repeats", type=int, default=3, help="best of this many runs")
    ap.add_argument("--no-smooth", action="store_true", help="gait: per-frame solve only (lighter items)")
    args = ap.parse_args()
    if args.source == "cmu":
        source = Source(CMU_C3D, ["--skeleton", str(CMU_BVH), "--markerset", str(CMU_SET), "--skeleton-units",
                                  repr(CMU_UNITS), "--marker-up", "z"])
    else:
        source = Source(TRIAL, ["--skeleton", str(MODEL)] + ([] if args.no_smooth else ["--smooth"]))
    args.items = args.items or (8 if args.source == "cmu" else 16)
    args.frames = args.frames or (1200 if args.source == "cmu" else 120)

    import logging
    import distributed
    from animkit import batch
    from animkit._cli import cli_path
    logging.getLogger("distributed").setLevel(logging.CRITICAL)
    cli = cli_path()
    options = source.options

    load_start = os.getloadavg()[0]  # before this script's own processes
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        takes = tmp / "takes"
        takes.mkdir()
        total = source.total
        span = total - args.frames
        for i in range(args.items):
            source.cut(takes / f"take_{i:02d}.trc", span * i // max(1, args.items - 1), args.frames)
        inputs = sorted(takes.glob("*.trc"))

        def solve(t):
            subprocess.run([cli, "solve", str(t), *options, "--threads", "1", "--json",
                            "--out", str(tmp / "serial" / f"{t.stem}.glb")],
                           check=True, capture_output=True)

        def serial():
            (tmp / "serial").mkdir(exist_ok=True)
            start, cpu = time.perf_counter(), os.times()
            for t in inputs:
                solve(t)
            wall, after = time.perf_counter() - start, os.times()
            # CPU time / wall time of one-thread runs: about 1 on an idle machine, less when
            # other processes take the cores.
            busy.append((after.children_user + after.children_system
                         - cpu.children_user - cpu.children_system) / wall)
            return wall

        def two_at_once():
            """The machine's own ceiling: the bare CLI, two processes at a time, no Dask."""
            start = time.perf_counter()
            with concurrent.futures.ThreadPoolExecutor(2) as pool:
                list(pool.map(solve, inputs))
            return time.perf_counter() - start

        def batched(address):
            start = time.perf_counter()
            s = batch.run("solve", str(takes / "*.trc"), tmp / "out", options=options,
                          scheduler=address, force=True, progress=False)
            assert s["ok"] == len(inputs), s
            return time.perf_counter() - start

        def local_cluster(n):
            return distributed.LocalCluster(
                n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                silence_logs=logging.ERROR, host="127.0.0.1", worker_dashboard_address="127.0.0.1:0",
                scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"})

        cli_times, pair_times, times, startup, busy = [], [], {1: [], 2: []}, {}, []
        with contextlib.ExitStack() as stack:
            clusters = {}
            for n in (1, 2):
                start = time.perf_counter()
                clusters[n] = stack.enter_context(local_cluster(n))
                with distributed.Client(clusters[n]) as client:
                    client.wait_for_workers(n)
                startup[n] = time.perf_counter() - start
                batched(clusters[n].scheduler_address)  # warm-up: imports on the workers
            # Interleaved, best of each: all three see the same load of the machine.
            for _ in range(args.repeats):
                cli_times.append(serial())
                pair_times.append(two_at_once())
                for n in (1, 2):
                    times[n].append(batched(clusters[n].scheduler_address))
        rows = {n: (min(times[n]), startup[n]) for n in (1, 2)}
        cli_best, pair_best = min(cli_times), min(pair_times)
        # A cost model for longer takes: fixed cost per item + cost per frame, from the bare
        # CLI on a short and a long take.
        model = {}
        for frames in (30, total):
            source.cut(tmp / f"len_{frames}.trc", 0, frames)
            runs = []
            for _ in range(max(5, args.repeats)):
                start = time.perf_counter()
                subprocess.run([cli, "solve", str(tmp / f"len_{frames}.trc"), *options, "--threads",
                                "1", "--out", str(tmp / "len.glb")], check=True, capture_output=True)
                runs.append(time.perf_counter() - start)
            model[frames] = min(runs)
        per_frame = (model[total] - model[30]) / (total - 30)
        fixed = model[30] - 30 * per_frame
        # The whole command, embedded cluster start and stop included.
        start = time.perf_counter()
        s = batch.run("solve", str(takes / "*.trc"), tmp / "cold", options=options, workers=2,
                      progress=False)
        assert s["ok"] == len(inputs), s
        cold = time.perf_counter() - start

    n = len(inputs)
    one, two = rows[1][0], rows[2][0]
    print(f"CPU: {cpu_model()} ({os.cpu_count()} logical cores), Python {platform.python_version()}, "
          f"distributed {distributed.__version__}")
    share = max(busy)
    print(f"load average (1 min) at start: {load_start:.2f}; serial CLI CPU/wall: {share:.2f}"
          + ("  -- other processes share the cores: the figures understate the scaling"
             if share < 0.9 else ""))
    print(f"items: {n} {args.source} solves of {args.frames} frames, "
          f"{'--smooth' if '--smooth' in options else 'no --smooth'}, --threads 1; best of {args.repeats}")
    print()
    print(f"{'':34} {'seconds':>8} {'items/s':>8} {'ms/item':>8}")
    print(f"{'bare CLI, serial':34} {cli_best:8.2f} {n / cli_best:8.2f} {1000 * cli_best / n:8.1f}")
    print(f"{'bare CLI, 2 at a time (no Dask)':34} {pair_best:8.2f} {n / pair_best:8.2f} "
          f"{1000 * pair_best / n:8.1f}")
    for k in (1, 2):
        print(f"{f'batch, {k} worker(s)':34} {rows[k][0]:8.2f} {n / rows[k][0]:8.2f} "
              f"{1000 * rows[k][0] / n:8.1f}")
    print(f"{'batch --workers 2, cold (cluster)':34} {cold:8.2f} {n / cold:8.2f} {1000 * cold / n:8.1f}")
    print()
    print(f"speed-up, 2 workers vs 1:      {one / two:.2f}x "
          f"(the bare CLI, 2 at a time vs serial: {cli_best / pair_best:.2f}x)")
    print(f"runner overhead per item:      {1000 * (one - cli_best) / n:.1f} ms "
          f"(batch with 1 worker vs bare CLI, serial)")
    print(f"cluster start (1 / 2 workers): {rows[1][1]:.2f} s / {rows[2][1]:.2f} s")
    print(f"CLI cost model (one thread):   {1000 * fixed:.0f} ms per take + {1000 * per_frame:.2f} ms "
          f"per frame (from {1000 * model[30]:.0f} ms at 30 frames, {1000 * model[total]:.0f} ms at "
          f"{total})")


if __name__ == "__main__":
    sys.exit(main())
