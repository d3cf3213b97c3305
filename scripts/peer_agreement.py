"""One iteration of sightline's sampler against pytorch_mppi's from a zero plan: the same expected update.

For each pair of a sightline sampling strategy and its pytorch_mppi controller (white / MPPI,
kernel / KMPPI, smooth / SMPPI) on the benchmark problem, both sides run one iteration from a zero
plan, R times each with independent noise (sightline seed r, torch.manual_seed(r)), at the same K,
H, sigma, lambda, box and strategy settings, without a terminal cost, in float64. Per component of
the updated plan (H x 3), z = (mean_sightline - mean_torch) / sqrt(var_sightline / R + var_torch / R);
the report is each pair's largest |z| beside that statistic's distribution when the expected
updates are equal (simulated), the largest |mean difference| and the typical standard error. The
mean sample cost is compared the same way: it holds the smoothness cost, which SMPPI adds itself
and sightline's smooth sampler adds as smoothness_weight.

    /usr/bin/python3 scripts/peer_agreement.py [--samples K (65536)] [--horizon H (50)]
        [--replications R (8)] [--threads N (2)] [--pairs white,kernel,smooth] [--lambda L]
        [--max-accel A] [--upstream DIR] [--out FILE (results/peer_agreement.json)]

SIGHTLINE_BUILD_DIR names the build folder (default build/); --upstream is scripts/bench_pytorch's,
with its pins.
"""
import argparse
import datetime
import os
import pathlib
import sys
import time

from bench_pytorch import (BUILD, ROOT, BadInput, Parser, checked_problem, finite_json, git_revision,
                           import_sightline, load_upstream, machine, positive, write_record)

PROG = "scripts/peer_agreement.py"
STRATEGIES = ("white", "kernel", "smooth")
AXES = "xyz"
# Draws of the simulated distribution of the largest |z| when the expected updates are equal.
NULL_DRAWS = 4000


def at_least_two(text):
    value = positive(int)(text)
    if value < 2:
        raise argparse.ArgumentTypeError(f"must be at least 2, for a variance (got {text!r})")
    return value


def pair_list(text):
    names = [t.strip() for t in text.split(",") if t.strip()]
    if not names or any(n not in STRATEGIES for n in names):
        raise argparse.ArgumentTypeError(f"expected a comma-separated subset of {','.join(STRATEGIES)} (got {text!r})")
    return list(dict.fromkeys(names))


def parse_args(argv):
    p = Parser(prog=PROG, description=__doc__.splitlines()[0])
    p.add_argument("--samples", type=positive(int), default=65536, help="K (65536)")
    p.add_argument("--horizon", type=positive(int), default=50, help="H (50)")
    p.add_argument("--replications", type=at_least_two, default=8, help="R per side (8)")
    p.add_argument("--threads", type=positive(int), default=2,
                   help="sightline's threads and torch.set_num_threads (2)")
    p.add_argument("--pairs", type=pair_list, default=list(STRATEGIES),
                   help="sightline strategies to compare, each with its pytorch_mppi controller (white,kernel,smooth)")
    p.add_argument("--lambda", dest="lambda_", metavar="LAMBDA", type=positive(float), default=None,
                   help="the fixed temperature of both sides (the benchmark's)")
    p.add_argument("--max-accel", type=positive(float), default=None,
                   help="the acceleration box of both sides (the benchmark's); a wide one clamps nothing")
    p.add_argument("--upstream", type=pathlib.Path,
                   default=pathlib.Path(os.environ.get("SIGHTLINE_UPSTREAM", BUILD / "upstream")),
                   help="folder with checkouts pytorch_mppi/ and arm_pytorch_utilities/ "
                   "($SIGHTLINE_UPSTREAM, else <build>/upstream)")
    p.add_argument("--out", type=pathlib.Path, default=ROOT / "results" / "peer_agreement.json",
                   help="the JSON record (results/peer_agreement.json)")
    args = p.parse_args(argv)
    out_dir = args.out.resolve().parent
    if not (out_dir.is_dir() and os.access(out_dir, os.W_OK)):
        raise BadInput(f"--out: {args.out}: its folder is missing or not writable")
    return args


def z_scores(a, b):
    """Per component of replications a (R_a, ...) and b (R_b, ...): the means, the standard error
    of their difference sqrt(var_a / R_a + var_b / R_b) (sample variances) and
    z = (mean_a - mean_b) / that error; where the error is 0, z is 0 for equal means, else +-inf."""
    import numpy as np
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape[0] < 2 or b.shape[0] < 2 or a.shape[1:] != b.shape[1:]:
        raise ValueError(f"z_scores: expected at least 2 replications a side of one shape (got {a.shape}, {b.shape})")
    mean_a, mean_b = a.mean(axis=0), b.mean(axis=0)
    se = np.sqrt(a.var(axis=0, ddof=1) / a.shape[0] + b.var(axis=0, ddof=1) / b.shape[0])
    difference = mean_a - mean_b
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(se > 0, difference / se, np.where(difference == 0, 0.0, np.copysign(np.inf, difference)))
    return {"mean_a": mean_a, "mean_b": mean_b, "difference": difference, "standard_error": se, "z": z}


def largest(scores):
    """The largest |z| and where (index into the components), the largest |mean difference|, the
    median and largest standard error of z_scores' result."""
    import numpy as np
    z = np.abs(scores["z"])
    at = np.unravel_index(int(np.argmax(z)), z.shape)
    return {"max_abs_z": float(z[at]), "at": [int(i) for i in at],
            "max_abs_mean_difference": float(np.max(np.abs(scores["difference"]))),
            "median_standard_error": float(np.median(scores["standard_error"])),
            "max_standard_error": float(np.max(scores["standard_error"]))}


def null_largest_z(replications_a, replications_b, components, draws=NULL_DRAWS, seed=1):
    """Quantiles of the largest |z| over `components` independent normal components when both
    sides have the same mean (Student-like tails at a few replications; correlated components,
    as neighbouring steps are, give smaller maxima)."""
    import numpy as np
    rng = np.random.default_rng(seed)
    largest_z = np.empty(draws)
    for i in range(draws):
        z = z_scores(rng.standard_normal((replications_a, components)),
                     rng.standard_normal((replications_b, components)))["z"]
        largest_z[i] = np.max(np.abs(z))
    return {f"q{q:02d}": float(np.percentile(largest_z, q)) for q in (5, 25, 50, 75, 95, 99)}


def sightline_side(sightline, strategy, args, lambda_, max_accel, seed):
    """The plan (H, 3) after one iteration from zero, its ESS and mean sample cost."""
    import numpy as np
    from torch_problem import KERNEL_WIDTH_STEPS, RATE_DT_S, SMOOTHNESS_WEIGHT, SUPPORT_POINTS
    keys = {"white": {}, "kernel": {"support_points": SUPPORT_POINTS, "kernel_width_steps": KERNEL_WIDTH_STEPS},
            "smooth": {"rate_dt_s": RATE_DT_S, "smoothness_weight": SMOOTHNESS_WEIGHT}}[strategy]
    config = sightline.benchmark_config()
    sampler = sightline.Sampler(samples=args.samples, horizon=args.horizon, sigma=config["sigma"][0],
                                lambda_=lambda_, ess_target=0.0, max_accel=max_accel, seed=seed,
                                threads=args.threads, precision="double", sampler={"strategy": strategy, **keys})
    plan = sampler.iterate(*sightline.benchmark_problem())
    return plan, sampler.stats["effective_sample_size"], float(np.mean(sampler.costs))


def torch_side(torch, problem, classes, strategy, args, lambda_, seed):
    """The plan (H, 3) after one command from zero (not shifted), its ESS, mean sample cost, and
    the fractions of sampled controls (and, KMPPI, of sampled support points) on the box."""
    controller = problem.controller(classes, strategy, args.samples, args.horizon, lambda_)
    torch.manual_seed(seed)
    controller.command(problem.start, shift_nominal_trajectory=False)
    plan = controller.get_action_sequence().numpy().copy()
    omega = controller.omega
    on_box = {"controls": float((controller.perturbed_action.abs() >= problem.max_accel).double().mean())}
    if strategy == "kernel":  # from theta = 0 its noise is the clamped support values themselves
        on_box["support_points"] = float((controller.noise_theta.abs() >= problem.max_accel).double().mean())
    return plan, float(1.0 / torch.sum(omega * omega)), float(controller.cost_total.mean()), on_box


def summary_line(values):
    return {"mean": sum(values) / len(values), "min": min(values), "max": max(values)}


def compare(sightline, torch, problem, classes, strategy, args, lambda_, max_accel):
    import numpy as np
    from torch_problem import VARIANTS
    sides = {"sightline": [], "torch": []}
    seconds = {"sightline": 0.0, "torch": 0.0}
    for r in range(args.replications):
        start = time.perf_counter()
        sides["sightline"].append(sightline_side(sightline, strategy, args, lambda_, max_accel, r))
        seconds["sightline"] += time.perf_counter() - start
        start = time.perf_counter()
        sides["torch"].append(torch_side(torch, problem, classes, strategy, args, lambda_, r))
        seconds["torch"] += time.perf_counter() - start
        print(f"{PROG}: {strategy} / {VARIANTS[strategy]}: replication {r + 1}/{args.replications}", file=sys.stderr)
    plans = {side: np.stack([s[0] for s in runs]) for side, runs in sides.items()}
    scores = z_scores(plans["sightline"], plans["torch"])
    found = largest(scores)
    step, axis = found.pop("at")
    costs = z_scores([[s[2]] for s in sides["sightline"]], [[s[2]] for s in sides["torch"]])
    on_box = {k: summary_line([s[3][k] for s in sides["torch"]]) for k in sides["torch"][0][3]}
    return {
        "sightline": strategy, "torch": VARIANTS[strategy], **found, "at_step": int(step), "at_axis": AXES[axis],
        "max_abs_mean_update": float(np.max(np.abs(scores["mean_b"]))),  # pytorch_mppi's: the scale of z's numerator
        "mean_cost": {"sightline": float(costs["mean_a"][0]), "torch": float(costs["mean_b"][0]),
                      "standard_error": float(costs["standard_error"][0]), "z": float(costs["z"][0])},
        "effective_sample_size": {side: summary_line([s[1] for s in runs]) for side, runs in sides.items()},
        "torch_on_box_fraction": on_box,
        "seconds": seconds,
        "mean_update": {"sightline": scores["mean_a"].tolist(), "torch": scores["mean_b"].tolist()},
        "standard_error": scores["standard_error"].tolist(),
    }


def markdown(pairs, null, replications, components):
    lines = ["| sightline / pytorch_mppi | max \\|z\\| (step, axis) | max \\|mean difference\\| "
             "| median standard error | max \\|mean update\\| | mean sample cost: sightline, torch (z) "
             "| ESS: sightline, torch (mean) | torch samples on the box |",
             "|---|---:|---:|---:|---:|---|---:|---|"]
    for p in pairs.values():
        box = ", ".join(f"{k} {v['mean']:.2%}" for k, v in p["torch_on_box_fraction"].items())
        ess = p["effective_sample_size"]
        lines.append(f"| {p['sightline']} / {p['torch']} | {p['max_abs_z']:.2f} ({p['at_step']}, {p['at_axis']}) "
                     f"| {p['max_abs_mean_difference']:.3g} | {p['median_standard_error']:.3g} "
                     f"| {p['max_abs_mean_update']:.3g} "
                     f"| {p['mean_cost']['sightline']:.6g}, {p['mean_cost']['torch']:.6g} ({p['mean_cost']['z']:.2f}) "
                     f"| {ess['sightline']['mean']:.3g}, {ess['torch']['mean']:.3g} | {box} |")
    lines.append(f"\nWhen the expected updates are equal, the largest |z| of {components} components with "
                 f"R = {replications} a side is typically {null['q25']:.1f} to {null['q75']:.1f} (median "
                 f"{null['q50']:.1f}, 95th percentile {null['q95']:.1f}, 99th {null['q99']:.1f}; simulated for "
                 "independent components, and Student-like at few replications: with many, it is typically "
                 "2.5 to 3.5). Neighbouring steps are correlated, the kernel's most (its plan has 3 M "
                 "independent components), which makes the maxima smaller.\n")
    return "\n".join(lines)


def run(args):
    sightline = import_sightline()
    import torch
    from torch_problem import (KERNEL_WIDTH_STEPS, RATE_DT_S, SMOOTHNESS_WEIGHT, SUPPORT_POINTS,
                               TorchBenchmarkProblem)
    if "kernel" in args.pairs and args.horizon < SUPPORT_POINTS:
        raise BadInput(f"--horizon: the kernel pair needs at least its {SUPPORT_POINTS} support points "
                       f"(got {args.horizon})")
    classes, upstream = load_upstream(args.upstream, PROG)
    config = sightline.benchmark_config(samples=args.samples, horizon=args.horizon)
    lambda_ = config["lambda"] if args.lambda_ is None else args.lambda_
    max_accel = config["max_accel"] if args.max_accel is None else args.max_accel
    default_threads = torch.get_num_threads()
    torch.set_num_threads(args.threads)
    # The formulas are checked at the benchmark's box; another box changes the clamp only.
    _, difference = checked_problem(sightline, torch, "float64")
    problem = TorchBenchmarkProblem(sightline, torch.float64, max_accel=max_accel)

    pairs = {s: compare(sightline, torch, problem, classes, s, args, lambda_, max_accel) for s in args.pairs}
    components = args.horizon * len(AXES)
    null = null_largest_z(args.replications, args.replications, components)
    record = {
        "schema": "sightline.peer_agreement/1",
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "command": [PROG, *sys.argv[1:]],
        "what": "one iteration from a zero plan, sightline's plan against pytorch_mppi's, per component "
                "z = (mean_sightline - mean_torch) / sqrt(var_sightline / R + var_torch / R) over R replications",
        "settings": {"samples": args.samples, "horizon": args.horizon, "replications": args.replications,
                     "threads": args.threads, "precision": "float64", "sigma": config["sigma"], "lambda": lambda_,
                     "max_accel": max_accel, "benchmark_max_accel": config["max_accel"], "terminal_cost": None,
                     "support_points": SUPPORT_POINTS, "kernel_width_steps": KERNEL_WIDTH_STEPS,
                     "rate_dt_s": RATE_DT_S, "smoothness_weight": SMOOTHNESS_WEIGHT,
                     "seeds": {"sightline": "seed=r", "torch": "torch.manual_seed(r)",
                               "r": list(range(args.replications))}},
        "problem": finite_json(config),
        "problem_check_max_relative_difference": {"float64": difference},
        "null_max_abs_z": dict(null, components=components, draws=NULL_DRAWS,
                               what="quantiles of the largest |z| when the expected updates are equal (simulated, "
                                    "independent normal components)"),
        "machine": machine(torch, default_threads), "sightline_revision": git_revision(), "upstream": upstream,
        "pairs": pairs,
    }
    write_record(record, args.out)
    print(markdown(pairs, null, args.replications, components))
    print(f"{PROG}: wrote {args.out}", file=sys.stderr)


def main(argv):
    try:
        run(parse_args(argv))
    except BadInput as e:
        print(f"{PROG}: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
