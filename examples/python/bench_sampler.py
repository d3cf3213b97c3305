"""Sampler.iterate from Python against BM_PicIteration (C++), side by side in one run.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/bench_sampler.py [--threads 2]

Both do the same work: a fresh sampler on the benchmark problem (K = 4096, H = 50 by default),
then iterate + shift with noise key (seed 1, UAV 0, step 0, 1, 2, ...). The repetitions are
interleaved (Python, C++, C++, Python, ...) so that load drifting on a shared machine hits both
alike; the medians and their ratio are printed. --max-ratio R exits 1 when Python's median time
per iteration exceeds R times C++'s.
"""
import argparse
import json
import pathlib
import statistics
import subprocess
import time

import sightline

ROOT = pathlib.Path(__file__).resolve().parents[2]
START, GOAL, OBSTACLES = sightline.benchmark_problem()
WARMUP = 10


def python_seconds_per_iteration(samples, horizon, threads, min_time):
    sampler = sightline.Sampler(samples=samples, horizon=horizon, threads=threads)
    for _ in range(WARMUP):
        sampler.iterate(START, GOAL, OBSTACLES)
        sampler.shift()
    n, start = 0, time.perf_counter()
    while True:
        sampler.iterate(START, GOAL, OBSTACLES)
        sampler.shift()
        n += 1
        elapsed = time.perf_counter() - start
        if elapsed >= min_time:
            return elapsed / n


def cpp_seconds_per_iteration(bench, samples, horizon, threads, min_time):
    name = f"BM_PicIteration/K:{samples}/H:{horizon}/threads:{threads}"
    done = subprocess.run([str(bench), f"--benchmark_filter=^{name}(/real_time)?$", f"--benchmark_min_time={min_time}",
                           "--benchmark_format=json"], capture_output=True, text=True, check=True)
    runs = [b for b in json.loads(done.stdout)["benchmarks"] if b["name"].startswith(name)]
    if len(runs) != 1:
        raise SystemExit(f"bench_sampler: {name}: expected one result from {bench} (got {len(runs)})")
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[runs[0]["time_unit"]]
    return runs[0]["real_time"] * scale


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bench", default=str(ROOT / "build/bin/sightline_bench"))
    parser.add_argument("--samples", type=int, default=4096)
    parser.add_argument("--horizon", type=int, default=50)
    parser.add_argument("--threads", type=int, default=2, help="1 or 2 (the benchmark's arguments)")
    parser.add_argument("--repetitions", type=int, default=10)
    parser.add_argument("--min-time", type=float, default=0.5, help="seconds per measurement")
    parser.add_argument("--max-ratio", type=float, help="fail when python / C++ exceeds this")
    args = parser.parse_args()

    measure = {
        "python": lambda: python_seconds_per_iteration(args.samples, args.horizon, args.threads, args.min_time),
        "c++": lambda: cpp_seconds_per_iteration(args.bench, args.samples, args.horizon, args.threads, args.min_time),
    }
    times = {name: [] for name in measure}
    order = list(measure)
    for _ in range(args.repetitions):
        for name in order:
            times[name].append(measure[name]())
        order.reverse()
    medians = {name: statistics.median(t) for name, t in times.items()}
    ratio = medians["python"] / medians["c++"]
    sample_steps = args.samples * args.horizon
    for name, t in times.items():
        print(f"{name:>6}: median {medians[name] * 1e6:9.1f} us per iteration "
              f"({sample_steps / medians[name] / 1e6:6.1f} M sample-steps/s; "
              f"min {min(t) * 1e6:.1f}, max {max(t) * 1e6:.1f} us; {len(t)} repetitions)")
    print(f"Sampler.iterate / BM_PicIteration (K {args.samples}, H {args.horizon}, threads {args.threads}): "
          f"{ratio:.3f} of the C++ time per iteration")
    if args.max_ratio is not None and ratio > args.max_ratio:
        raise SystemExit(f"bench_sampler: ratio {ratio:.3f} exceeds {args.max_ratio}")


if __name__ == "__main__":
    main()
