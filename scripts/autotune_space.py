"""What scripts/autotune searches and how it ranks trials: the search space over
sightline.controller/1 keys, the objectives, the scalarization of the single-objective
samplers, the Pareto set and the rule that picks best.json from it."""
import math

from autotune_runs import InputError, config_error

# key, integer, low, high, log scale: the defaults (K 1024, H 30, sigma 1, ESS target 0.3 and
# the default aux weights) lie inside every range, so the base configuration can be trial 0.
SPACE = [
    ("sampler/samples", True, 64, 4096, True),
    ("sampler/horizon", True, 10, 60, False),
    ("sampler/sigma_mps2", False, 0.25, 4.0, True),
    ("sampler/ess_target", False, 0.02, 0.9, True),
    ("aux_weights/goal", False, 0.1, 10.0, True),
    ("aux_weights/velocity", False, 0.5, 50.0, True),
    ("aux_weights/control", False, 0.01, 1.0, True),
    ("aux_weights/terminal", False, 0.0, 10.0, False),
    ("aux_weights/obstacle", False, 100.0, 10000.0, True),
    ("aux_weights/occlusion", False, 0.0, 50.0, False),
]
OBJECTIVES = ("path_length_m", "occluded_percent", "compute")
# Short names of the searched keys for tables and figures.
LABELS = {"sampler/samples": "K", "sampler/horizon": "H", "sampler/sigma_mps2": "σ",
          "sampler/ess_target": "ESS target", "aux_weights/goal": "w goal", "aux_weights/velocity": "w vel",
          "aux_weights/control": "w ctrl", "aux_weights/terminal": "w term", "aux_weights/obstacle": "w obst",
          "aux_weights/occlusion": "w occl"}


def parse_number(flag, text, integer):
    try:
        value = int(text) if integer else float(text)
    except ValueError:
        value = None
    if value is None or not math.isfinite(value):
        raise InputError(f"{flag}: not {'an integer' if integer else 'a finite number'} (got '{text}')")
    return value


def parse_ranges(binary, texts):
    """The search space as {key: (integer, low, high, log)}, with each `--range KEY=LO:HI`
    applied. A range
    must name a key of SPACE, hold numbers with LO <= HI that the configuration reader accepts
    (checked by the CLI itself), and LO > 0 on a log scale."""
    space = {key: (integer, lo, hi, log) for key, integer, lo, hi, log in SPACE}
    for text in texts:
        flag = f"--range {text}"
        key, eq, bounds = text.partition("=")
        if key not in space:
            raise InputError(f"--range: unknown key '{key}' (searchable: {', '.join(space)})")
        lo_text, colon, hi_text = bounds.partition(":")
        if not eq or not colon:
            raise InputError(f"--range: expected KEY=LO:HI (got '{text}')")
        integer, _, _, log = space[key]
        lo, hi = parse_number(flag, lo_text, integer), parse_number(flag, hi_text, integer)
        if not lo <= hi:
            raise InputError(f"{flag}: LO must be <= HI (got {lo} > {hi})")
        if log and lo <= 0:
            raise InputError(f"{flag}: LO must be > 0 on a log scale (got {lo})")
        for value in (lo, hi):
            section, name = key.split("/")
            err = config_error(binary, {"schema": "sightline.controller/1", section: {name: value}})
            if err:
                raise InputError(f"{flag}: {err}")
        space[key] = (integer, lo, hi, log)
    # Keys the reader checks together (K * H has a ceiling): every upper bound at once, which is
    # the worst case, so no trial of the space is refused mid-search.
    doc = {"schema": "sightline.controller/1"}
    for key, (_, _, hi, _) in space.items():
        section, name = key.split("/")
        doc.setdefault(section, {})[name] = hi
    err = config_error(binary, doc)
    if err:
        raise InputError(f"--range: the upper bounds together: {err}")
    return space


def distributions(space):
    """The space as Optuna distributions (imported here: bad input is refused without it)."""
    import optuna
    return {key: (optuna.distributions.IntDistribution(lo, hi, log=log) if integer
                  else optuna.distributions.FloatDistribution(lo, hi, log=log))
            for key, (integer, lo, hi, log) in space.items()}


def base_params(base_doc, space):
    """The base configuration's values of the searched keys, or None when one lies outside its
    range (a fixed temperature, a per-axis sigma, a narrowed --range)."""
    params = {}
    for key, (integer, lo, hi, _) in space.items():
        section, name = key.split("/")
        value = base_doc[section][name]
        if isinstance(value, list):
            if len(set(value)) != 1:
                return None
            value = value[0]
        if not lo <= value <= hi:
            return None
        params[key] = int(value) if integer else float(value)
    return params


def compute_of(params):
    """Sample-steps per UAV and control step, K * H: a deterministic stand-in for the time."""
    return params["sampler/samples"] * params["sampler/horizon"]


def scalarize(objectives, weights, compute_ref):
    """The single-objective samplers' target: w_occ * % occluded + w_path * aux path (m) +
    w_compute * K * H / (the base configuration's K * H)."""
    w_occ, w_path, w_compute = weights
    return (w_occ * objectives["occluded_percent"] + w_path * objectives["path_length_m"]
            + w_compute * objectives["compute"] / compute_ref)


def dominates(a, b):
    return all(a[k] <= b[k] for k in OBJECTIVES) and any(a[k] < b[k] for k in OBJECTIVES)


def pareto_set(rows):
    """The rows (dicts with OBJECTIVES) no other row dominates, in the order given."""
    return [r for r in rows if not any(dominates(o, r) for o in rows)]


def choose_best(rows, compute_cap):
    """best.json's trial: among the rows with compute <= the cap, the lowest % occluded, then the
    shortest aux path, then the least compute, then the lowest trial number (such a row is in the
    Pareto set); if none is within the cap, the least compute (then the same order)."""
    within = [r for r in rows if r["compute"] <= compute_cap]
    if within:
        return min(within, key=lambda r: (r["occluded_percent"], r["path_length_m"], r["compute"], r["number"]))
    return min(rows, key=lambda r: (r["compute"], r["occluded_percent"], r["path_length_m"], r["number"]))
