"""sightline's MPPI sampler against pytorch_mppi's MPPI, KMPPI and SMPPI on the same problem, side by side.

Rounds alternate the torch controllers (MPPI, and KMPPI and SMPPI where a named benchmark is of
the kernel or smooth strategy), each in float64 and float32, and one sightline_bench run of the
named benchmarks (the order rotates each round); each figure is sample-steps per second (K*H per
iteration over its time). The report is the median per configuration and sightline/torch with the
same controller, precision and threads. Run through scripts/bench_pytorch, which sets the build
folder.
"""
import argparse
import datetime
import hashlib
import importlib.util
import json
import math
import os
import pathlib
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time
import types

ROOT = pathlib.Path(__file__).resolve().parents[1]
BUILD = pathlib.Path(os.environ.get("SIGHTLINE_BUILD_DIR", ROOT / "build")).resolve()
PROG = "scripts/bench_pytorch"

# The upstream sources this comparison was made with (not part of the repository: --upstream
# names a folder holding checkouts of both), pinned by commit and by the hash of the files used.
# arm_pytorch_utilities is imported by pytorch_mppi for one decorator only (handle_batch_input,
# which MPPI.command's rollout does not call); its package __init__ needs other packages, so only
# the module that defines the decorator is loaded. mppi.py holds MPPI, KMPPI and SMPPI.
UPSTREAM = {
    "pytorch_mppi": {"repository": "UM-ARM-Lab/pytorch_mppi",
                     "commit": "e04a569cd4215e705f9013145c496fc59cb25ed6",
                     "file": "src/pytorch_mppi/mppi.py",
                     "sha256": "c9160a7e3b5bed9818c72c64581a8beb898c4627aa0651a8ec534826044df89a"},
    "arm_pytorch_utilities": {"repository": "UM-ARM-Lab/arm_pytorch_utilities",
                              "commit": "6312d5094f71a646041fa2994663a19f052ee857",
                              "file": "src/arm_pytorch_utilities/tensor_utils.py",
                              "sha256": "9bafd16a7e3ac55bd1206460e9caa34c4cc2153f92ba0212217bb78ad2a51418"},
}
TORCH_DTYPES = ("float64", "float32")
# The pytorch_mppi controller a sightline_bench name is timed against, by the strategy its name
# carries (BM_PicIterationKernel..., BM_PicIterationSmooth...); any other name is white noise.
NAME_STRATEGIES = (("Kernel", "kernel"), ("Smooth", "smooth"))
SIGHTLINE = "sightline"
DEFAULT_BENCHMARKS = ("BM_PicIteration", "BM_PicIterationFloat", "BM_PicIterationKernel",
                      "BM_PicIterationKernelFloat", "BM_PicIterationSmooth")
WARMUP_COMMANDS = 3
# A round counts as quiet when other programs kept less than this many cores busy over it; the
# quiet rounds are summarized on their own too (torch's OpenMP threads suffer most from load).
QUIET_CORES = 0.1


class BadInput(Exception):
    pass


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2 (argparse's own prints the usage too)
        raise BadInput(message)


def positive(kind):
    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a number (got {text!r})")
        if not value > 0:
            raise argparse.ArgumentTypeError(f"must be positive (got {text!r})")
        return value
    return parse


def thread_list(text):
    counts = [positive(int)(t) for t in text.split(",")]
    return list(dict.fromkeys(counts))


def torch_config(dtype_name, threads, strategy="white"):
    """A torch configuration's name: "torch float64/threads:2" for MPPI (the names of earlier
    records), "torch KMPPI float64/threads:2" and so on for the others."""
    from torch_problem import VARIANTS
    variant = "" if strategy == "white" else f"{VARIANTS[strategy]} "
    return f"torch {variant}{dtype_name}/threads:{threads}"


def name_strategy(name):
    return next((strategy for part, strategy in NAME_STRATEGIES if part in name), "white")


def torch_peer(name, default_threads):
    """The torch configuration a sightline_bench name is compared with: the same strategy's
    controller, same precision, same threads."""
    found = re.search(r"threads:(\d+)", name)
    return torch_config("float32" if "Float" in name else "float64", int(found.group(1)) if found else default_threads,
                        name_strategy(name))


def parse_args(argv):
    p = Parser(prog=PROG, description=__doc__.splitlines()[0])
    p.add_argument("--rounds", type=positive(int), default=7, help="interleaved rounds (7)")
    p.add_argument("--samples", type=positive(int), default=4096, help="K (4096)")
    p.add_argument("--horizon", type=positive(int), default=50, help="H (50)")
    p.add_argument("--threads", type=thread_list, default=[2],
                   help="comma-separated thread counts: torch.set_num_threads and sightline's threads:N (2)")
    p.add_argument("--min-time", type=positive(float), default=0.5,
                   help="seconds each configuration is timed per round (0.5)")
    p.add_argument("--benchmarks",
                   default=",".join(f"{b}/K:{{K}}/H:{{H}}/threads:{{threads}}" for b in DEFAULT_BENCHMARKS),
                   help="comma-separated sightline_bench names ({K}, {H} filled in, {threads} by each "
                   "--threads); a name containing 'Kernel' is compared with torch KMPPI, 'Smooth' with "
                   "SMPPI, any other with MPPI; containing 'Float' with torch float32, any other with "
                   "float64; at the name's threads:N")
    p.add_argument("--upstream", type=pathlib.Path,
                   default=pathlib.Path(os.environ.get("SIGHTLINE_UPSTREAM", BUILD / "upstream")),
                   help="folder with checkouts pytorch_mppi/ and arm_pytorch_utilities/ "
                   "($SIGHTLINE_UPSTREAM, else <build>/upstream)")
    p.add_argument("--out", type=pathlib.Path, default=ROOT / "results" / "bench_pytorch.json")
    args = p.parse_args(argv)
    try:
        names = [n.strip().format(K=args.samples, H=args.horizon, threads=t)
                 for n in args.benchmarks.split(",") if n.strip() for t in args.threads]
        args.benchmarks = list(dict.fromkeys(names))
    except (KeyError, IndexError, ValueError) as e:
        raise BadInput(f"--benchmarks: bad placeholder {e} (got {args.benchmarks!r})")
    if not args.benchmarks:
        raise BadInput("--benchmarks: no name given")
    out_dir = args.out.resolve().parent
    if not (out_dir.is_dir() and os.access(out_dir, os.W_OK)):
        raise BadInput(f"--out: {args.out}: its folder is missing or not writable")
    return args


def sha256(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def load_upstream(folder, prog=PROG):
    """pytorch_mppi's classes from the checkouts in `folder` (MPPI, KMPPI, SMPPI and KMPPI's
    RBFKernel, as attributes), and what was loaded. Raises BadInput naming --upstream when a file
    is missing; `prog` names the script in the note on a file that is not the pinned version."""
    for name, pin in UPSTREAM.items():  # every file before any note on one
        if not (folder / name / pin["file"]).is_file():
            raise BadInput(f"--upstream: {folder}: no {name}/{pin['file']} "
                           f"(a checkout of {pin['repository']} at {pin['commit'][:12]})")
    loaded = {}
    for name, pin in UPSTREAM.items():
        path = folder / name / pin["file"]
        digest = sha256(path)
        loaded[name] = dict(pin, path=str(path), sha256=digest, matches_pin=digest == pin["sha256"])
        if digest != pin["sha256"]:
            print(f"{prog}: note: {path} is not the pinned version ({pin['commit'][:12]})", file=sys.stderr)
    spec = importlib.util.spec_from_file_location("arm_pytorch_utilities.tensor_utils",
                                                  loaded["arm_pytorch_utilities"]["path"])
    tensor_utils = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tensor_utils)
    package = types.ModuleType("arm_pytorch_utilities")
    package.tensor_utils = tensor_utils
    package.handle_batch_input = tensor_utils.handle_batch_input
    sys.modules["arm_pytorch_utilities"] = package
    sys.modules["arm_pytorch_utilities.tensor_utils"] = tensor_utils
    sys.path.insert(0, str(folder / "pytorch_mppi" / "src"))
    from pytorch_mppi import mppi
    classes = types.SimpleNamespace(MPPI=mppi.MPPI, KMPPI=mppi.KMPPI, SMPPI=mppi.SMPPI, RBFKernel=mppi.RBFKernel)
    return classes, loaded


def available_benchmarks(bench, names):
    """The reported name of each requested benchmark the binary has (None where it has none)."""
    listed = subprocess.run([str(bench), "--benchmark_list_tests"], capture_output=True, text=True,
                            check=True).stdout.split()
    found = {}
    for name in names:
        match = [n for n in listed if n == name or n == name + "/real_time"]
        found[name] = match[0] if match else None
    return found


def run_sightline(bench, reported, min_time):
    """items_per_second of each reported name from one sightline_bench run, and its context."""
    pattern = "^(" + "|".join(re.escape(n) for n in reported) + ")$"
    done = subprocess.run([str(bench), f"--benchmark_filter={pattern}", f"--benchmark_min_time={min_time}",
                           "--benchmark_format=json"], capture_output=True, text=True, check=True)
    report = json.loads(done.stdout)
    rates = {b["name"]: b["items_per_second"] for b in report["benchmarks"]}
    missing = [n for n in reported if n not in rates]
    if missing:
        raise RuntimeError(f"sightline_bench reported no figure for {missing}")
    return rates, report["context"]


def cpu_seconds():
    """(CPU seconds the whole host has been busy, CPU seconds this process and its finished
    children have used): their difference over a round is the load other programs put on it."""
    with open("/proc/stat") as f:
        fields = [int(x) for x in f.readline().split()[1:]]
    idle = fields[3] + fields[4]  # idle, iowait
    own = os.times()
    return (sum(fields[:8]) - idle) / os.sysconf("SC_CLK_TCK"), own.user + own.system + own.children_user + own.children_system


def time_commands(mppi, state, min_time, sample_steps):
    """Sample-steps per second of back-to-back mppi.command(state) calls for at least min_time."""
    n = 0
    start = time.perf_counter()
    while True:
        mppi.command(state)
        n += 1
        elapsed = time.perf_counter() - start
        if elapsed >= min_time:
            return n * sample_steps / elapsed


def finite_json(value):
    """`value` with infinities as strings, which JSON can hold."""
    if isinstance(value, dict):
        return {k: finite_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_json(v) for v in value]
    return str(value) if isinstance(value, float) and math.isinf(value) else value


def check_same_problem(sightline, torch, problem):
    """Largest relative difference between the torch problem's state costs and sightline's
    rollout of the same random controls (what tests/python/test_torch_problem.py checks in full)."""
    import numpy as np
    controls = 2.0 * np.random.default_rng(1).standard_normal((64, 50, 3))
    expected = sightline.benchmark_rollout_costs(controls)
    got = problem.state_costs(torch.from_numpy(controls)).double().numpy()
    return float(np.max(np.abs(got - expected) / np.abs(expected)))


def machine(torch, default_threads):
    cpu = ""
    try:
        cpu = next(line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "platform": platform.platform(),
            "python": platform.python_version(), "torch": torch.__version__,
            "torch_default_threads": default_threads,
            "torch_parallel_info": torch.__config__.parallel_info()}


def write_record(record, out):
    """`record` as indented JSON to `out`, whole or not at all (through a file beside it)."""
    with tempfile.NamedTemporaryFile("w", dir=out.resolve().parent, delete=False, suffix=".tmp") as f:
        json.dump(record, f, indent=1)
        f.write("\n")
    os.replace(f.name, out)


def git_revision():
    done = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True)
    return done.stdout.strip() if done.returncode == 0 else "unknown"


def summarize(rounds, names, reported, default_threads):
    """Medians over `rounds` of every configuration, and sightline over torch in the same precision."""
    medians = {n: statistics.median(rd["items_per_second"][n] for rd in rounds) for n in names}
    ratios = []
    for name in reported:
        peer = torch_peer(name, default_threads)
        if peer in medians:
            ratios.append({"sightline": name, "torch": peer, "ratio": medians[name] / medians[peer]})
    return {"rounds": len(rounds), "median_items_per_second": medians, "ratios": ratios,
            "median_other_programs_cores": statistics.median(rd["other_programs_cores"] for rd in rounds)}


def markdown(summary, of_what):
    lines = ["| configuration | median sample-steps/s | sightline / torch (same precision, threads) |",
             "|---|---:|---|"]
    for name, value in summary["median_items_per_second"].items():
        ratio = next((f"{r['ratio']:.1f}x {r['torch']}" for r in summary["ratios"] if r["sightline"] == name), "")
        lines.append(f"| {name} | {value / 1e6:.3g} M | {ratio} |")
    lines.append(f"\n(medians of {summary['rounds']} interleaved {of_what}; other programs kept a median "
                 f"{summary['median_other_programs_cores']:.2f} of {os.cpu_count()} cores busy)\n")
    return "\n".join(lines)


def import_sightline():
    """The sightline module of the build folder, and scripts/ on the path (for torch_problem)."""
    sys.path.insert(0, str(BUILD / "python"))
    sys.path.insert(0, str(ROOT / "scripts"))
    try:
        import sightline
    except ImportError as e:
        raise BadInput(f"{BUILD / 'python'}: the sightline module is not built ({e})")
    return sightline


def checked_problem(sightline, torch, dtype_name):
    """The torch problem in `dtype_name` after check_same_problem, and the difference it measured;
    RuntimeError when the costs differ beyond that precision's rounding."""
    from torch_problem import TorchBenchmarkProblem
    problem = TorchBenchmarkProblem(sightline, getattr(torch, dtype_name))
    difference = check_same_problem(sightline, torch, problem)
    if difference > (1e-9 if dtype_name == "float64" else 1e-5):
        raise RuntimeError(f"torch {dtype_name}: the torch problem's costs differ from sightline's by "
                           f"{difference:.3g} (relative)")
    return problem, difference


def run(args):
    bench = BUILD / "bin" / "sightline_bench"
    if not os.access(bench, os.X_OK):
        raise BadInput(f"{bench}: not built (run scripts/setup, or set SIGHTLINE_BUILD_DIR)")
    sightline = import_sightline()
    import torch
    from torch_problem import KERNEL_WIDTH_STEPS, RATE_DT_S, SMOOTHNESS_WEIGHT, SUPPORT_POINTS, VARIANTS

    classes, upstream = load_upstream(args.upstream)
    found = available_benchmarks(bench, args.benchmarks)
    for name, reported in found.items():
        if reported is None:
            print(f"{PROG}: note: sightline_bench has no {name}: skipped")
    reported = {n: r for n, r in found.items() if r is not None}
    # MPPI always (as before the other strategies), KMPPI and SMPPI where a name needs them.
    strategies = ["white"] + [s for s in ("kernel", "smooth") if any(name_strategy(n) == s for n in reported)]
    default_threads = torch.get_num_threads()
    torch.manual_seed(1)
    sample_steps = args.samples * args.horizon

    problems, agreement = {}, {}
    for dtype_name in TORCH_DTYPES:
        problems[dtype_name], agreement[dtype_name] = checked_problem(sightline, torch, dtype_name)
    controllers = {}
    for strategy in strategies:
        for dtype_name in TORCH_DTYPES:
            problem = problems[dtype_name]
            for threads in args.threads:
                torch.set_num_threads(threads)
                mppi = problem.controller(classes, strategy, args.samples, args.horizon)
                for _ in range(WARMUP_COMMANDS):
                    mppi.command(problem.start)
                controllers[torch_config(dtype_name, threads, strategy)] = (mppi, problem.start, threads)

    order = list(controllers) + ([SIGHTLINE] if reported else [])
    rounds, context = [], None
    for r in range(args.rounds):
        turn = order[r % len(order):] + order[:r % len(order)]
        rates = {}
        busy_before, own_before, wall_before = *cpu_seconds(), time.perf_counter()
        for config in turn:
            if config == SIGHTLINE:
                by_reported, context = run_sightline(bench, list(reported.values()), args.min_time)
                rates.update({name: by_reported[rep] for name, rep in reported.items()})
            else:
                mppi, state, threads = controllers[config]
                torch.set_num_threads(threads)
                rates[config] = time_commands(mppi, state, args.min_time, sample_steps)
        busy, own = cpu_seconds()
        others = max(0.0, (busy - busy_before) - (own - own_before)) / (time.perf_counter() - wall_before)
        rounds.append({"round": r, "order": turn, "items_per_second": rates, "load_avg": list(os.getloadavg()),
                       "other_programs_cores": others})
        print(f"{PROG}: round {r + 1}/{args.rounds} (other programs used {others:.2f} cores): " +
              ", ".join(f"{k} {v / 1e6:.2f} M/s" for k, v in rates.items()), file=sys.stderr)

    names = list(controllers) + list(reported)
    summaries = {"all": summarize(rounds, names, reported, args.threads[0])}
    quiet = [rd for rd in rounds if rd["other_programs_cores"] < QUIET_CORES]
    if quiet:
        summaries["quiet"] = summarize(quiet, names, reported, args.threads[0])

    record = {
        "schema": "sightline.bench_pytorch/1",
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "command": [PROG, *sys.argv[1:]],
        "unit": "items_per_second = sample-steps per second (K*H per MPPI iteration over its time)",
        "samples": args.samples, "horizon": args.horizon, "threads": args.threads, "rounds": args.rounds,
        "min_time_s": args.min_time,
        "problem": finite_json(sightline.benchmark_config(samples=args.samples, horizon=args.horizon)),
        "problem_check_max_relative_difference": agreement,
        "torch_controllers": {torch_config(d, t, s): VARIANTS[s] for s in strategies for d in TORCH_DTYPES
                              for t in args.threads},
        "strategy_settings": {"support_points": SUPPORT_POINTS, "kernel_width_steps": KERNEL_WIDTH_STEPS,
                              "rate_dt_s": RATE_DT_S, "smoothness_weight": SMOOTHNESS_WEIGHT},
        "machine": machine(torch, default_threads), "sightline_bench_context": context,
        "sightline_revision": git_revision(), "upstream": upstream,
        "skipped": [n for n, rep in found.items() if rep is None],
        "per_round": rounds, "quiet_rounds": f"other programs below {QUIET_CORES} cores",
        "summary": summaries,
    }
    write_record(record, args.out)
    for kind, summary in summaries.items():
        print(markdown(summary, "rounds" if kind == "all" else f"quiet rounds (other programs < {QUIET_CORES} cores)"))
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
