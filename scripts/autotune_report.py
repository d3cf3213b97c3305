"""The outputs of scripts/autotune, each written atomically: trials.json (every trial told),
pareto.json and pareto.md (the non-dominated trials and the one chosen), best.json (its
controller configuration) and recheck.json / recheck.md (best.json against the base
configuration on fresh seeds, paired per scenario and seed, with 95% intervals)."""
import json
import shutil

from optuna.trial import TrialState

from autotune_runs import summary, with_params, write_atomic
from autotune_space import LABELS, choose_best, pareto_set
from autotune_study import Evaluator, finished

METRIC_LABELS = {"path_length_m": "aux path (m)", "occluded_percent": "% occluded",
                 "control_step_ms": "control step (ms)", "compute": "K·H"}


def trial_rows(study):
    rows = []
    for t in finished(study):
        row = {"number": t.number, "batch": t.user_attrs["batch"], "base": t.user_attrs["base"],
               "state": t.state.name.lower(), "params": t.params}
        if t.state == TrialState.COMPLETE:
            row.update(t.user_attrs["objectives"])
            row.update({k: t.user_attrs[k] for k in ("scalar", "wall_s", "control_step_ms")})
        rows.append(row)
    return rows


def dump(doc):
    return json.dumps(doc, indent=2, sort_keys=True) + "\n"


def pareto_markdown(pareto, best, base, settings, compute_cap):
    keys = [k for k in LABELS if k in best["params"]]
    lines = [f"# Autotune: Pareto set ({settings['sampler']}, {len(settings['scenarios'])} scenario(s), "
             f"seeds 1..{settings['seeds']})", "",
             f"best.json is trial {best['number']}: " + (
                 f"the lowest % occluded, then the shortest aux path, among the trials with K·H <= {compute_cap}."
                 if best["compute"] <= compute_cap else
                 f"no trial has K·H <= {compute_cap}, so the one with the least compute."), "",
             "| trial | aux path (m) | % occluded | K·H | " + " | ".join(LABELS[k] for k in keys) + " |",
             "|---" * (4 + len(keys)) + "|"]
    rows = sorted(pareto, key=lambda r: (r["compute"], r["number"]))
    if base is not None and base not in pareto:
        rows.append(base)  # for comparison
    for r in rows:
        mark = " (best)" if r["number"] == best["number"] else ""
        mark += " (base configuration)" if r.get("base") else ""
        values = " | ".join(f"{r['params'][k]:.4g}" for k in keys)
        lines.append(f"| {r['number']}{mark} | {r['path_length_m']:.3f} | {r['occluded_percent']:.2f} | "
                     f"{r['compute']} | {values} |")
    return "\n".join(lines) + "\n"


def recheck(ctx, best):
    """Runs the base configuration and best.json on the fresh seeds; per metric, each one's mean
    and the paired difference best - base (negative: best.json is lower), with 95% intervals."""
    s = ctx.settings
    seeds = list(range(s["seeds"] + 1, s["seeds"] + 1 + ctx.recheck_seeds))
    evaluator = Evaluator(ctx)
    done = evaluator.run({"base": evaluator.runs("recheck-base", {}, seeds),
                          "best": evaluator.runs("recheck-best", best["params"], seeds)})
    for name in ("recheck-base", "recheck-best"):
        evaluator.clean(name)
    out = {"seeds": seeds, "scenarios": s["scenarios"], "trial": best["number"], "metrics": {}}
    for key in ("path_length_m", "occluded_percent", "control_step_ms"):
        base = [m[key] for m in done["base"]]
        chosen = [m[key] for m in done["best"]]
        out["metrics"][key] = {"base": summary(base), "best": summary(chosen),
                               "paired_difference": summary([b - a for a, b in zip(base, chosen)])}
    out["compute"] = {"base": ctx.compute_ref, "best": best["compute"]}
    return out


def interval(s):
    if s["ci95_low"] is None:
        return f"{s['mean']:.3f}"
    return f"{s['mean']:.3f} [{s['ci95_low']:.3f}, {s['ci95_high']:.3f}]"


def recheck_markdown(r):
    n = r["metrics"]["path_length_m"]["paired_difference"]["n"]
    lines = [f"# Autotune: best.json (trial {r['trial']}) against the base configuration", "",
             f"Fresh seeds {r['seeds'][0]}..{r['seeds'][-1]} on {', '.join(r['scenarios'])}: {n} pairs "
             "(scenario, seed). Mean [95% CI]; difference = best - base, negative is better.", "",
             "| metric | base | best.json | paired difference |", "|---|---|---|---|"]
    for key, m in r["metrics"].items():
        lines.append(f"| {METRIC_LABELS[key]} | {interval(m['base'])} | {interval(m['best'])} | "
                     f"{interval(m['paired_difference'])} |")
    lines.append(f"| {METRIC_LABELS['compute']} | {r['compute']['base']} | {r['compute']['best']} | "
                 f"{r['compute']['best'] - r['compute']['base']} |")
    return "\n".join(lines) + "\n"


def write_outputs(ctx, study):
    rows = trial_rows(study)
    complete = [r for r in rows if r["state"] == "complete"]
    pareto = pareto_set(complete)
    best = choose_best(pareto, ctx.compute_cap)
    best_doc = with_params(ctx.base_doc, best["params"])
    check = recheck(ctx, best)
    s = ctx.settings
    meta = {"schema": "sightline.autotune/1", "settings": s, "git_revision": ctx.revision}
    write_atomic(ctx.out / "trials.json", dump({**meta, "trials": rows}))
    write_atomic(ctx.out / "pareto.json", dump({**meta, "compute_cap": ctx.compute_cap, "best": best["number"],
                                                "pareto": [r["number"] for r in pareto],
                                                "trials": pareto}))
    base = next((r for r in complete if r["base"]), None)
    write_atomic(ctx.out / "pareto.md", pareto_markdown(pareto, best, base, s, ctx.compute_cap))
    write_atomic(ctx.out / "best.json", json.dumps(best_doc, indent=2, sort_keys=True) + "\n")
    write_atomic(ctx.out / "recheck.json", dump({**meta, **check}))
    write_atomic(ctx.out / "recheck.md", recheck_markdown(check))
    shutil.rmtree(ctx.out / "work", ignore_errors=True)
    return best, check
