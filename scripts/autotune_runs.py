"""Runs controller configurations through the `sightline` CLI for scripts/autotune: one
`sightline run` per scenario and seed, up to `jobs` processes at once, each run's metrics read
from the metrics.json it writes. Results come back in the order asked, whatever finished first,
so a search is the same for any number of jobs."""
import concurrent.futures
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile


UMASK = os.umask(0o022)
os.umask(UMASK)


class InputError(Exception):
    """Bad input: one line naming the flag and the value; the CLI exits 2."""


class RunError(Exception):
    """A run that failed mid-search (exit 1); the study resumes from its last batch."""


def fail(prog, message):
    """Bad input: one line naming the program, exit 2 (every script's refusal)."""
    print(f"{prog}: {message}", file=sys.stderr)
    sys.exit(2)


def build_dir():
    root = pathlib.Path(__file__).resolve().parents[1]
    return pathlib.Path(os.environ.get("SIGHTLINE_BUILD_DIR") or root / "build")


def sightline_binary():
    return build_dir() / "bin" / "sightline"


def engine():
    """The built Python module: its summarize and reduce_uavs are the harness's statistics
    (experiments/analysis/pooled.h), which no script computes a second way."""
    path = str(build_dir() / "python")
    if path not in sys.path:
        sys.path.insert(0, path)
    import sightline  # noqa: E402  (the build's module)
    return sightline


def cli(binary, *args):
    """Runs the CLI; returns (exit code, stdout, the last line of stderr)."""
    done = subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True)
    lines = done.stderr.strip().splitlines()
    return done.returncode, done.stdout, lines[-1] if lines else ""


def config_error(binary, doc):
    """The CLI's one-line complaint about controller document `doc`, without the file name
    (None when it is a valid sightline.controller/1 file)."""
    with tempfile.TemporaryDirectory(prefix="autotune-") as tmp:
        path = pathlib.Path(tmp) / "config.json"
        path.write_text(json.dumps(doc))
        code, _, err = cli(binary, "config", "--config", path)
    if code == 0:
        return None
    return err[len(str(path)) + 2:] if err.startswith(f"{path}: ") else err


def complete_config(binary, base_path):
    """The complete effective configuration (`sightline config`), on top of `base_path` if given."""
    args = ["config"] + (["--config", base_path] if base_path else [])
    code, out, err = cli(binary, *args)
    if code != 0:
        raise InputError(f"--config: {err}" if base_path else err)
    return json.loads(out)


def with_params(doc, params):
    """`doc` with each {"section/key": value} set; a number for sigma sets every axis."""
    out = json.loads(json.dumps(doc))
    for key, value in params.items():
        *sections, name = key.split("/")
        at = out
        for s in sections:
            at = at.setdefault(s, {})
        at[name] = value
    return out


def write_atomic(path, text):
    """Writes `text` to `path` through a temporary file in the same folder, fsynced and renamed,
    so a reader sees the old file or the new one, never half of one."""
    path = pathlib.Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        os.fchmod(fd, 0o666 & ~UMASK)  # as open() would create it, not mkstemp's 0600
        with os.fdopen(fd, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        pathlib.Path(tmp).unlink(missing_ok=True)
        raise


def run_metrics(metrics):
    """What a search reads from one run's metrics.json."""
    return {"path_length_m": engine().reduce_uavs(metrics["uavs"], "path_length_m", "aux", "mean"),
            "occluded_percent": metrics["occluded_percent"],
            "control_step_ms": metrics["control_step_ms"]["mean"], "wall_s": metrics["wall_s"],
            "git_revision": metrics["git_revision"]}


def run_one(binary, config_path, scenario, seed, out_dir):
    out_dir = pathlib.Path(out_dir)
    code, _, err = cli(binary, "run", "--scenario", scenario, "--seed", seed, "--threads", 1,
                       "--config", config_path, "--out", out_dir)
    if code != 0:
        raise RunError(f"sightline run --scenario {scenario} --seed {seed} --config {config_path}: "
                       f"exit {code}: {err}")
    metrics = json.loads((out_dir / "metrics.json").read_text())
    shutil.rmtree(out_dir, ignore_errors=True)  # the trajectory is not needed
    return run_metrics(metrics)


def run_all(binary, jobs, runs):
    """Runs every (config_path, scenario, seed, out_dir) of `runs`, up to `jobs` at once; returns
    their metrics in the order of `runs`."""
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(run_one, binary, *r) for r in runs]
        return [f.result() for f in futures]


def summary(xs):
    """Mean and 95% Student-t interval over `xs`, as the project's tables report them (no
    interval below two values): the engine's."""
    return engine().summarize(list(xs))
