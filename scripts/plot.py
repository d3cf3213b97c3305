#!/usr/bin/python3
"""Plots of sightline runs (matplotlib, Agg).

  plot.py figures RESULTS_DIR   fig_volume.png, fig_distance.png, fig_trajectories.png from
                                RESULTS_DIR/trajectories/<scenario>/<variant>/trajectory.json, seed
                                1 of each paper scenario and of full, no_los and no_distance,
                                recorded by `sightline run` (scripts/reproduce does it); refused,
                                writing nothing, while one is missing
  plot.py study SWEEP_DIR       SWEEP_DIR/fig_<block>.png of each pooled block with a figure
                                (from its pooled_<block>.json), or, for a study whose blocks draw
                                none, SWEEP_DIR/fig_study.png: each comparison with its 95%
                                intervals, from its study.json and tables
  plot.py tune TUNE_DIR         per metric a heatmap (or bar chart) with CIs and significance,
                                and tune_pareto.png, from TUNE_DIR/tune.json
  plot.py diagnostics RUN_DIR   RUN_DIR/diagnostics.png: ESS, temperature and task activations
                                over time from RUN_DIR/diagnostics.jsonl
  plot.py density SWEEP_DIR     SWEEP_DIR/fig_density.png: % occluded against the forest's
                                density per variant, with 95% CI bands, from SWEEP_DIR/runs*.jsonl
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

SCENARIOS = ["s1_trees", "s2_flying_obstacles", "s3_tall_trees", "s4_task_switch", "s5_figure_eight"]
TITLES = {"s1_trees": "S1 trees", "s2_flying_obstacles": "S2 flying obstacles",
          "s3_tall_trees": "S3 tall trees", "s4_task_switch": "S4 task switch",
          "s5_figure_eight": "S5 figure eight"}
AUX_COLORS = ["tab:red", "tab:orange", "tab:purple", "tab:brown"]


FIGURE_VARIANTS = ["full", "no_los", "no_distance"]


def missing_trajectory(results):
    """The first recorded run the figures need that is missing, or None."""
    for sc in SCENARIOS:
        for variant in FIGURE_VARIANTS:
            path = os.path.join(results, "trajectories", sc, variant, "trajectory.json")
            if not os.path.isfile(path):
                return path
    return None


def load(results, scenario, variant):
    path = os.path.join(results, "trajectories", scenario, variant, "trajectory.json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def aux_uavs(traj):
    return [u for u in traj["uavs"] if u["role"] == "aux"]


def finish(fig, title, path, dpi):
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)


def fig_volume(results, out):
    fig, axes = plt.subplots(1, len(SCENARIOS), figsize=(20, 3.6), sharey=False)
    for ax, sc in zip(axes, SCENARIOS):
        for variant, color, label in (("no_los", "tab:red", "Task 3 inactive (no_los)"),
                                      ("full", "tab:blue", "Task 3 active (full)")):
            tr = load(results, sc, variant)
            if tr is None:
                continue
            vol = np.sum([u["intersection_volume_m3"] for u in aux_uavs(tr)], axis=0)
            occl = 100.0 * np.mean(np.any([u["occluded"] for u in aux_uavs(tr)], axis=0))
            ax.plot(tr["t"], vol, color=color, lw=1.2, label=f"{label}: {occl:.1f}% occluded")
        ax.set_title(TITLES[sc])
        ax.set_xlabel("time (s)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    axes[0].set_ylabel("FoV ∩ obstacles volume (m³)")
    finish(fig, "Volume of the aux UAVs' FoV cones inside obstacles (seed 1; paper Fig. 4)",
           os.path.join(out, "fig_volume.png"), 110)


def fig_distance(results, out):
    fig, axes = plt.subplots(1, len(SCENARIOS), figsize=(20, 3.6))
    for ax, sc in zip(axes, SCENARIOS):
        alpha = None
        for variant, style, label in (("no_distance", ":", "Task 2 inactive"), ("full", "-", "Task 2 active")):
            tr = load(results, sc, variant)
            if tr is None:
                continue
            alpha = tr["viewpoint_distance_m"]
            main = np.array(tr["uavs"][0]["p"])
            for i, u in enumerate(aux_uavs(tr)):
                d = np.linalg.norm(np.array(u["p"]) - main, axis=1)
                ax.plot(tr["t"], d, style, color=AUX_COLORS[i % 4], lw=1.2, label=f"{u['name']}, {label}")
        if alpha is not None:
            ax.axhline(alpha, color="black", ls="--", lw=1, label=f"desired α = {alpha:g} m")
        ax.set_title(TITLES[sc])
        ax.set_xlabel("time (s)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[0].set_ylabel("aux–main distance (m)")
    finish(fig, "Distance between each aux UAV and the main UAV (seed 1; paper Fig. 5)",
           os.path.join(out, "fig_distance.png"), 110)


def fig_trajectories(results, out):
    fig, axes = plt.subplots(2, len(SCENARIOS), figsize=(20, 8))
    for col, sc in enumerate(SCENARIOS):
        tr = load(results, sc, "full")
        if tr is None:
            continue
        for row, (a, b, name) in enumerate(((0, 1, "top view (x, y)"), (0, 2, "side view (x, z)"))):
            ax = axes[row][col]
            for o in tr["obstacles"]:
                c = np.array(o["c"])
                moving = np.linalg.norm(c[-1] - c[0]) > 1e-9
                for k, alpha in ((0, 0.35),) + (((len(c) - 1, 0.15),) if moving else ()):
                    ax.add_patch(plt.Circle((c[k][a], c[k][b]), o["radius"], color="tab:green", alpha=alpha))
                if moving:
                    ax.plot(c[:, a], c[:, b], color="tab:green", lw=0.8, ls="--")
            main = np.array(tr["uavs"][0]["p"])
            ax.plot(main[:, a], main[:, b], color="tab:cyan", lw=2, label="main")
            for i, u in enumerate(aux_uavs(tr)):
                p = np.array(u["p"])
                ax.plot(p[:, a], p[:, b], color=AUX_COLORS[i % 4], lw=1.2, label=u["name"])
                ax.plot(p[0, a], p[0, b], "o", color=AUX_COLORS[i % 4], ms=4)
            ax.plot(main[0, a], main[0, b], "o", color="tab:cyan", ms=5)
            ax.set_xlim(0, 22)
            ax.set_ylim(0, 22)
            ax.set_aspect("equal")
            ax.grid(alpha=0.3)
            ax.set_title(f"{TITLES[sc]}: {name}", fontsize=9)
            if col == 0 and row == 0:
                ax.legend(fontsize=7, loc="upper left")
    fig.suptitle("Trajectories, full variant, seed 1 (obstacles green; dots mark the starts; "
                 "moving obstacles: start solid, end faint, dashed path)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig_trajectories.png"), dpi=100)
    plt.close(fig)


def main(argv):
    if len(argv) != 3 or argv[1] not in ("figures", "tune", "diagnostics", "density", "study"):
        sys.stderr.write(__doc__)
        return 2
    if argv[1] == "figures":
        missing = missing_trajectory(argv[2])
        if missing:
            sys.stderr.write(f"plot.py figures: {missing}: missing (record it with `sightline run --scenario S "
                             f"--variant V --seed 1 --out {argv[2]}/trajectories/S/V`, as scripts/reproduce does)\n")
            return 2
        fig_volume(argv[2], argv[2])
        fig_distance(argv[2], argv[2])
        fig_trajectories(argv[2], argv[2])
    elif argv[1] == "density":
        from plot_density import density_figure
        density_figure(argv[2], os.path.join(argv[2], "fig_density.png"))
    elif argv[1] == "study":
        from plot_study import study_figure
        study_figure(argv[2])
    elif argv[1] == "diagnostics":
        from plot_diagnostics import diagnostics_figure
        diagnostics_figure(argv[2])
    else:
        from plot_tune import tune_figures
        tune_figures(argv[2])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
