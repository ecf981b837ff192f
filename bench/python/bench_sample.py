"""Scene.sample from Python against the same work in C++ (sampling_bench's BM_PoseSceneCmu0101):
CMU 01_01, 2752 frames x 31 joints, world matrices of every joint at every frame; and the
per-call overhead of small calls. Run (Release build with ANIMKIT_PYTHON=ON):

    PYTHONPATH=build/python /usr/bin/python3 bench/python/bench_sample.py [--cpp build/bench/sampling_bench]

Prints ns per joint and frame for both (the median of repetitions) and their ratio.
"""
import argparse
import json
import statistics
import subprocess
import time
from pathlib import Path

import numpy as np

import animkit

ROOT = Path(__file__).resolve().parents[2]
BVH = ROOT.parent / "shared" / "data" / "bvh" / "cmu" / "01_01.bvh"


def median_seconds(fn, repetitions, inner=1):
    samples = []
    for _ in range(repetitions):
        t0 = time.perf_counter()
        for _ in range(inner):
            fn()
        samples.append((time.perf_counter() - t0) / inner)
    return statistics.median(samples)


def cpu_name():
    fields = {}
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if ":" in line:
            k, v = (x.strip() for x in line.split(":", 1))
            fields.setdefault(k, v)
    return f"{fields.get('model name', 'unknown CPU')} (family {fields.get('cpu family')}, model {fields.get('model')})"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cpp", default=str(ROOT / "build" / "bench" / "sampling_bench"))
    ap.add_argument("--repetitions", type=int, default=15)
    args = ap.parse_args()
    scene = animkit.load(str(BVH))
    clip = scene.clips[0]
    frames = round(clip.duration / clip.sample_period) + 1
    times = np.arange(frames) * clip.sample_period
    joints = len(scene.joints)
    scene.sample(0, times)  # warm

    def cpp_ns():
        out = subprocess.run([args.cpp, "--benchmark_filter=BM_PoseSceneCmu0101", "--benchmark_format=json",
                              f"--benchmark_repetitions={args.repetitions}",
                              "--benchmark_report_aggregates_only=true"],
                             capture_output=True, text=True, check=True)
        return next(b["ns_per_joint"] for b in json.loads(out.stdout)["benchmarks"]
                    if b.get("aggregate_name") == "median")

    # Alternating rounds, the best of each: both see the same load of the machine.
    py_runs, cpp_runs = [], []
    for _ in range(3):
        py_runs.append(median_seconds(lambda: scene.sample(0, times), args.repetitions) * 1e9 / (frames * joints))
        cpp_runs.append(cpp_ns())
    py_ns, cpp_ns_best = min(py_runs), min(cpp_runs)
    small = median_seconds(lambda: scene.sample(0, [0.5]), 5, inner=2000)
    tiny = animkit.load(str(ROOT.parent / "shared" / "data" / "gltf" / "SimpleSkin.gltf"))
    pose_small = median_seconds(lambda: tiny.pose(0, 0.5), 5, inner=2000)
    info = animkit.build_info()
    print(f"CPU: {cpu_name()}; sampler {'AVX-512' if info['sampler_avx512'] else 'portable'}, "
          f"FK {'AVX-512' if info['fk_avx512'] else 'portable'}")
    print(f"CMU 01_01: {frames} frames x {joints} joints")
    print(f"  C++ pose_scene (no meshes) + copy : {cpp_ns_best:6.2f} ns/joint (rounds: "
          f"{', '.join(f'{x:.2f}' for x in cpp_runs)})")
    print(f"  Python scene.sample(0, times)     : {py_ns:6.2f} ns/joint (rounds: "
          f"{', '.join(f'{x:.2f}' for x in py_runs)})   ratio {py_ns / cpp_ns_best:.2f}")
    print(f"  one call scene.sample(0, [0.5])   : {small * 1e6:6.2f} us")
    print(f"  one call SimpleSkin pose(0, 0.5)  : {pose_small * 1e6:6.2f} us")


if __name__ == "__main__":
    main()
