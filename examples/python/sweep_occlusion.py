"""A small sweep from Python: how often each aux UAV's view of the main UAV is occluded, per
scenario and variant, and one run's FoV/obstacle intersection volume over time.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/sweep_occlusion.py --out out/py-sweep

Writes OUT/occlusion.csv (one row per run) and OUT/occlusion.png.
"""
import argparse
import csv
import pathlib

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import sightline  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", default="s1_trees,s4_task_switch")
    parser.add_argument("--variants", default="full,no_los")
    parser.add_argument("--seeds", type=int, default=3, help="seeds 1..N per cell")
    parser.add_argument("--samples", type=int, help="PIC samples K (default: the library's)")
    parser.add_argument("--threads", type=int, default=0, help="0: every core")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    scenarios, variants = args.scenarios.split(","), args.variants.split(",")
    config = {"sampler": {"samples": args.samples}} if args.samples else None
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    rows, volume = [], {}  # volume[variant]: the first scenario's seed-1 run, summed over aux UAVs
    for scenario in scenarios:
        for variant in variants:
            for seed in range(1, args.seeds + 1):
                run = sightline.simulate(scenario, variant=variant, seed=seed, threads=args.threads, config=config)
                # A state counts as occluded when any aux UAV's view is (as in metrics.json).
                occluded = 100.0 * np.count_nonzero(run.occluded.any(axis=1)) / len(run.t)
                rows.append({"scenario": scenario, "variant": variant, "seed": seed,
                             "occluded_percent": occluded, "collisions": run.metrics["collisions"]})
                if scenario == scenarios[0] and seed == 1:
                    volume[variant] = (run.t, run.intersection_volume.sum(axis=1))
                print(f"{scenario} {variant} seed {seed}: occluded {occluded:.2f}%")

    with open(out / "occlusion.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)

    fig, (bars, curves) = plt.subplots(1, 2, figsize=(11, 4))
    width = 0.8 / len(variants)
    for j, variant in enumerate(variants):
        x = np.arange(len(scenarios)) + (j - (len(variants) - 1) / 2) * width
        cells = [[r["occluded_percent"] for r in rows if r["scenario"] == s and r["variant"] == variant]
                 for s in scenarios]
        bars.bar(x, [np.mean(c) for c in cells], width, label=variant)
        for xi, c in zip(x, cells):
            bars.plot([xi] * len(c), c, "k.", markersize=4)
    bars.set_xticks(np.arange(len(scenarios)), scenarios)
    bars.set_ylabel("% of time occluded")
    bars.set_title(f"mean over seeds 1..{args.seeds} (dots: seeds)")
    bars.legend()
    for variant, (t, v) in volume.items():
        curves.plot(t, v, label=variant)
    curves.set_xlabel("t (s)")
    curves.set_ylabel("FoV / obstacle intersection volume (m³)")
    curves.set_title(f"{scenarios[0]}, seed 1, summed over aux UAVs")
    curves.legend()
    fig.tight_layout()
    fig.savefig(out / "occlusion.png", dpi=120)
    print(f"wrote {out / 'occlusion.csv'} and {out / 'occlusion.png'}")


if __name__ == "__main__":
    main()
