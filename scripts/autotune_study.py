"""The search loop of scripts/autotune: trials are asked and told in fixed batches, the
sampler reseeded per batch (seed + batch index), results told in trial-number order, so the
same settings give the same trials for any --jobs, and a killed search resumed from its SQLite
study asks the same trials as one never interrupted.

A trial carries user attributes `base` (it is the base configuration), `batch` and `batch_size`
(set once the whole batch is asked), `pruned` (the pruning decision, kept so a resumed batch
decides as the first attempt did), and when told `objectives`, `scalar`, `wall_s`,
`control_step_ms` and `git_revision`. On resume:
- if the last batch was fully asked, its trials still running are evaluated again with their
  stored parameters under their own numbers and told;
- if the kill came while it was being asked, its trials are failed (`abandoned`) and the batch
  is asked again: the samplers ignore failed trials, so it is asked as it was the first time."""
import json
import os
import shutil
import sqlite3
import sys

import optuna
import sqlalchemy
from optuna.trial import TrialState

from autotune_runs import InputError, RunError, run_all, with_params, write_atomic
from autotune_space import OBJECTIVES, compute_of, scalarize


def single_objective(settings):
    """Whether the study minimizes the scalarization (TPE, CMA-ES) rather than the three
    objectives (NSGA-II)."""
    return settings["sampler"] != "nsga2"


def make_sampler(settings, batch_index):
    seed = settings["seed"] + batch_index
    kind = settings["sampler"]
    if kind == "nsga2":  # one generation per batch
        return optuna.samplers.NSGAIISampler(population_size=settings["batch"], seed=seed)
    if kind == "tpe":
        return optuna.samplers.TPESampler(seed=seed)
    return optuna.samplers.CmaEsSampler(seed=seed, warn_independent_sampling=False)


def sqlite_connection(path):
    """A connection in write-ahead-log mode, synced at checkpoints: a killed process loses
    nothing committed (only a power cut may lose the last commits), and a commit costs no fsync,
    where the default spends one on each of the dozens of commits a trial makes."""
    connection = sqlite3.connect(path, check_same_thread=False)
    connection.execute("PRAGMA journal_mode=WAL")
    connection.execute("PRAGMA synchronous=NORMAL")
    return connection


def open_study(path, settings, flags):
    """Loads the study stored at `path`, checking it was started with the same settings (each
    difference names its flag), or creates it."""
    # One pooled connection: opening and closing one per commit would checkpoint each time.
    storage = optuna.storages.RDBStorage(f"sqlite:///{path}", engine_kwargs={
        "creator": lambda: sqlite_connection(path), "poolclass": sqlalchemy.pool.StaticPool})
    study = optuna.create_study(study_name="autotune", storage=storage, load_if_exists=True,
                                directions=["minimize"] * (1 if single_objective(settings) else 3))
    stored = study.user_attrs.get("settings")
    if stored is None:  # a new study (or one killed before anything was asked)
        study.set_user_attr("settings", settings)
        return study
    for key, value in settings.items():
        if stored.get(key) != value:
            raise InputError(f"{flags[key]}: differs from the study in {path} "
                             f"(was {json.dumps(stored.get(key))}, got {json.dumps(value)})")
    return study


def pruner_of(settings):
    # Optuna 3.1 prunes single-objective studies only: pruning needs a scalar to compare.
    if not single_objective(settings) or settings["prune_seeds"] == 0:
        return None
    return optuna.pruners.MedianPruner(n_startup_trials=settings["batch"], n_warmup_steps=0)


def finished(study):
    """The trials that count: told, not abandoned, in trial-number order."""
    return [t for t in study.get_trials(deepcopy=False)
            if t.state in (TrialState.COMPLETE, TrialState.PRUNED) and not t.user_attrs.get("abandoned")]


def recover(study, space):
    """The running trials of an interrupted, fully asked batch (to evaluate again); abandons the
    running trials of a batch interrupted while being asked."""
    trials = study.get_trials(deepcopy=False)
    running = [t for t in trials if t.state == TrialState.RUNNING]
    if not running:
        return []
    # ask_batch writes `batch_size` last: a batch whose every trial has it was asked whole.
    batch, size = running[0].user_attrs.get("batch"), running[0].user_attrs.get("batch_size")
    members = [t for t in trials if t.user_attrs.get("batch") == batch and not t.user_attrs.get("abandoned")]
    fully_asked = (size is not None and len(members) == size
                   and all(t.user_attrs.get("batch") == batch and t.user_attrs.get("batch_size") == size
                           and len(t.params) == len(space) and not t.user_attrs.get("abandoned") for t in running))
    if fully_asked:
        return running
    for t in running:
        study._storage.set_trial_user_attr(t._trial_id, "abandoned", True)
        study.tell(t.number, state=TrialState.FAIL)
    return []


def ask_batch(study, settings, space, batch_index, size, base):
    """Asks `size` trials with the batch's sampler; the very first trial of a study is the base
    configuration when it lies in the space."""
    sampler = make_sampler(settings, batch_index)
    numbers = []
    for i in range(size):
        first = batch_index == 0 and i == 0 and base is not None
        study.sampler = optuna.samplers.PartialFixedSampler(base, sampler) if first else sampler
        numbers.append(study.ask(space).number)
    study.sampler = sampler
    for i, n in enumerate(numbers):
        trial_id = study._storage.get_trial_id_from_study_id_trial_number(study._study_id, n)
        study._storage.set_trial_user_attr(trial_id, "base", batch_index == 0 and i == 0 and base is not None)
        study._storage.set_trial_user_attr(trial_id, "batch", batch_index)
        study._storage.set_trial_user_attr(trial_id, "batch_size", size)
    return [study._storage.get_trial(study._storage.get_trial_id_from_study_id_trial_number(study._study_id, n))
            for n in numbers]


class Evaluator:
    """Runs trials' configurations on every scenario and search seed through the CLI."""

    def __init__(self, ctx):
        self.ctx = ctx
        # Per process: the runs of a killed search may still be finishing when it resumes.
        self.work = ctx.out / "work" / str(os.getpid())

    def config_path(self, name, params):
        path = self.work / name / "config.json"
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(path, json.dumps(with_params(self.ctx.base_doc, params), indent=2) + "\n")
        return path

    def runs(self, name, params, seeds):
        """Every (scenario, seed) run of one configuration, in that order."""
        cfg = self.config_path(name, params)
        return [(cfg, s, seed, self.work / name / f"{i}-{seed}")
                for i, s in enumerate(self.ctx.settings["scenarios"]) for seed in seeds]

    def run(self, jobs_by_key):
        """Runs {key: [run, ...]} in one pool; returns {key: [metrics, ...]}."""
        flat = [(k, r) for k, rs in jobs_by_key.items() for r in rs]
        results = run_all(self.ctx.binary, self.ctx.jobs, [r for _, r in flat])
        out = {k: [] for k in jobs_by_key}
        for (k, _), m in zip(flat, results):
            out[k].append(m)
        return out

    def clean(self, name):
        shutil.rmtree(self.work / name, ignore_errors=True)


def objectives_of(params, metrics):
    mean = lambda key: sum(m[key] for m in metrics) / len(metrics)  # noqa: E731
    return {"path_length_m": mean("path_length_m"), "occluded_percent": mean("occluded_percent"),
            "compute": compute_of(params)}


def evaluate_batch(study, ctx, evaluator, trials):
    """Evaluates `trials` (FrozenTrials, in number order), prunes on the first seeds in
    single-objective mode, and tells every trial in number order."""
    s = ctx.settings
    storage = study._storage
    pruner = pruner_of(s)
    seeds = list(range(1, s["seeds"] + 1))
    stages = [seeds[:s["prune_seeds"]], seeds[s["prune_seeds"]:]] if pruner else [seeds]
    metrics = {t.number: [] for t in trials}
    alive = [t for t in trials if not t.user_attrs.get("pruned")]
    for stage, stage_seeds in enumerate(stages):
        done = evaluator.run({t.number: evaluator.runs(f"trial-{t.number}", t.params, stage_seeds) for t in alive})
        for n, ms in done.items():
            metrics[n] += ms
        if pruner and stage == 0:
            for t in alive:
                if "pruned" in t.user_attrs:
                    continue
                step = len(stage_seeds)
                if step not in t.intermediate_values:
                    value = scalarize(objectives_of(t.params, metrics[t.number]), s["scalarize"], ctx.compute_ref)
                    storage.set_trial_intermediate_value(t._trial_id, step, value)
                pruned = bool(pruner.prune(study, storage.get_trial(t._trial_id)))
                storage.set_trial_user_attr(t._trial_id, "pruned", pruned)
            alive = [t for t in alive if not storage.get_trial(t._trial_id).user_attrs["pruned"]]
    alive_numbers = {t.number for t in alive}
    for t in trials:
        ms = metrics[t.number]
        if t.number not in alive_numbers:
            study.tell(t.number, state=TrialState.PRUNED)
        else:
            objectives = objectives_of(t.params, ms)
            scalar = scalarize(objectives, s["scalarize"], ctx.compute_ref) if single_objective(s) else None
            revisions = {m["git_revision"] for m in ms}
            if ctx.revision is None:
                ctx.revision = next(iter(revisions))
            if revisions != {ctx.revision}:
                raise RunError(f"trial {t.number} ran with revision {sorted(revisions)}, the study with "
                               f"{ctx.revision}: rebuild the revision the study started with, or use a new --out")
            for key, value in (("objectives", objectives), ("scalar", scalar),
                               ("wall_s", sum(m["wall_s"] for m in ms)),
                               ("control_step_ms", sum(m["control_step_ms"] for m in ms) / len(ms)),
                               ("git_revision", ctx.revision)):
                storage.set_trial_user_attr(t._trial_id, key, value)
            study.tell(t.number, [objectives[k] for k in OBJECTIVES] if scalar is None else scalar)
        evaluator.clean(f"trial-{t.number}")


def search(ctx):
    """Runs (or resumes) the study until --trials trials are told; returns the study."""
    s = ctx.settings

    def load():
        # Reloaded for every batch, so each batch's sampler reads the earlier trials from the
        # database, as a resumed search does: trials cached in memory list their parameters in
        # the order they were suggested, trials read back in the database's order, and NSGA-II
        # draws its random numbers parameter by parameter in that order.
        study = open_study(ctx.out / "study.db", s, ctx.flags)
        study.pruner = pruner_of(s) or optuna.pruners.NopPruner()
        return study

    study = load()
    revisions = {t.user_attrs["git_revision"] for t in finished(study) if "git_revision" in t.user_attrs}
    ctx.revision = next(iter(revisions)) if revisions else None
    evaluator = Evaluator(ctx)
    pending = recover(study, ctx.space)
    if pending:
        evaluate_batch(study, ctx, evaluator, pending)
    while True:
        study = load()
        done = finished(study)
        if len(done) >= ctx.trials:
            break
        batch_index = 1 + max((t.user_attrs["batch"] for t in done), default=-1)
        size = min(s["batch"], ctx.trials - len(done))
        base = ctx.base_params if not done else None
        evaluate_batch(study, ctx, evaluator, ask_batch(study, s, ctx.space, batch_index, size, base))
        if not ctx.quiet:
            print(f"autotune: {len(finished(study))}/{ctx.trials} trials (batch {batch_index})", file=sys.stderr)
    return study
