"""The diagnostics figure of one run (plot.py diagnostics RUN_DIR): from RUN_DIR/diagnostics.jsonl
(`sightline run --diagnostics`), the sampler's ESS and temperature and THC's task activations
over time, one line per UAV, written to RUN_DIR/diagnostics.png."""
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_lines(run_dir):
    """Per UAV name, its records in step order."""
    per_uav = {}
    with open(os.path.join(run_dir, "diagnostics.jsonl")) as f:
        for line in f:
            record = json.loads(line)
            per_uav.setdefault(record["uav"], []).append(record)
    return per_uav


def run_title(run_dir):
    """scenario, variant and seed from the run's trajectory.json, else the folder's name."""
    try:
        with open(os.path.join(run_dir, "trajectory.json")) as f:
            t = json.load(f)
        return f"{t['scenario']} {t['variant']} seed {t['seed']}"
    except (OSError, ValueError, KeyError):
        return os.path.basename(os.path.normpath(run_dir))


def diagnostics_figure(run_dir):
    per_uav = read_lines(run_dir)
    fig, axes = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
    for index, (name, records) in enumerate(per_uav.items()):
        color = f"C{index}"  # one colour per UAV in every panel
        t = [r["t"] for r in records]
        if records[0]["sampler"] is not None:
            axes[0].plot(t, [r["sampler"]["ess"] for r in records], label=name, lw=1, color=color)
            axes[1].plot(t, [r["sampler"]["lambda"] for r in records], label=name, lw=1, color=color)
        # The tasks by the names in the file, in the UAV's stack order: those with rows (lists of
        # activations) that had a row at some step; the reach task's residual.
        activation = [r["thc"]["activation"] for r in records]
        tasks = records[0]["thc"]["tasks"]
        row_tasks = [k for k in tasks if isinstance(activation[0][k], list) and any(a[k] for a in activation)]
        for task, style in zip(row_tasks, ["-", "--", ":", "-."]):
            axes[2].plot(t, [max(a[task], default=0.0) for a in activation], label=f"{name} {task}", lw=1, ls=style,
                         color=color)
        if name != "main" and "reach" in tasks:
            axes[3].plot(t, [r["thc"]["residual"]["reach"] for r in records], label=name, lw=1, color=color)
    axes[0].set_ylim(0, 1.15 * max(axes[0].get_ylim()[1], 1.0))  # the adaptive ESS sits on its target
    axes[0].ticklabel_format(axis="y", useOffset=False, style="plain")
    axes[0].set_ylabel("ESS (samples)")
    axes[1].set_ylabel("temperature λ")
    axes[1].set_yscale("log")
    axes[2].set_ylabel("activation h\n(largest row;\ndistance is 1)")
    axes[3].set_ylabel("reach residual\n|u4 - a| (m/s²)")
    axes[3].set_xlabel("t (s)")
    for ax in axes:
        if ax.lines:
            ax.legend(fontsize=7, ncol=3, loc="upper right")
        ax.grid(alpha=0.3)
    fig.suptitle(f"{run_title(run_dir)}: sampler and task hierarchy per step")
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "diagnostics.png"), dpi=100)
    plt.close(fig)
