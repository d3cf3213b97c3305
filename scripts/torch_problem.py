"""sightline_bench's benchmark problem (BM_PicIteration, pic/benchmark_problem.h) as pytorch_mppi's
dynamics and running cost, batched over the K samples (no Python loop over samples), and the
pytorch_mppi controllers that match sightline's sampling strategies on it: MPPI (white), KMPPI
(kernel) and SMPPI (smooth).

Start, goal, obstacles and every setting are read from the sightline module, so this is the same
problem by construction where it can be; tests/python/test_torch_problem.py checks the formulas
against sightline's own rollout cost.

State (K, 6) = position, velocity. Controls reach `dynamics` already clamped to the box, as
pytorch_mppi's MPPI clamps every sampled control (u_min, u_max; SMPPI action_min, action_max)
and sightline's samplers do:
  v <- v + u dt,  p <- p + v dt,
  cost after the step = goal |p - goal|^2 + velocity |v|^2 + control |u|^2
                        + obstacle where p is strictly inside a sphere inflated by the margin.
"""
import math

import torch

# sightline's defaults of the strategies' keys (pic/config.h), which BM_PicIterationKernel and
# BM_PicIterationSmooth use: sampler/support_points, kernel_width_steps, rate_dt_s, smoothness_weight.
SUPPORT_POINTS = 10
KERNEL_WIDTH_STEPS = 5.0
RATE_DT_S = 1.0
SMOOTHNESS_WEIGHT = 1.0
# The pytorch_mppi controller of each sightline sampling strategy.
VARIANTS = {"white": "MPPI", "kernel": "KMPPI", "smooth": "SMPPI"}


def squared_norm(a):
    """|a|^2 over the last axis (of size 3), spelled out by column: torch's reduction over a
    size-3 axis (a.square().sum(-1)) took 2.8 times as long for the whole running cost."""
    return a[..., 0] * a[..., 0] + a[..., 1] * a[..., 1] + a[..., 2] * a[..., 2]


class TorchBenchmarkProblem:
    """The benchmark problem in one torch dtype (float64 or float32); max_accel, when given,
    replaces the benchmark's acceleration box (to see what clamping does)."""

    def __init__(self, sightline, dtype, max_accel=None):
        start, goal, obstacles = sightline.benchmark_problem()
        c = sightline.benchmark_config()
        w = c["weights"]
        # What this problem leaves out must be off in sightline's, or they would differ: every
        # cost term it does not model (by the names of sightline's term table), among others.
        modeled = {"goal", "velocity", "control", "obstacle"}
        unsupported = {"max_speed (speed clamp)": not math.isinf(c["max_speed"]),
                       **{f"weights.{k}": v != 0.0 for k, v in w.items() if k not in modeled},
                       "adaptive_ess_fraction": c["adaptive_ess_fraction"] != 0.0,
                       "smoothing": c["smoothing"] != 0.0,
                       # pytorch_mppi weighs the importance term by lambda, sightline by gamma
                       "importance_sampling_scale != lambda": c["importance_sampling_scale"] != c["lambda"]}
        bad = [name for name, on in unsupported.items() if on]
        if bad:
            raise ValueError("torch_problem: sightline's benchmark uses what this copy lacks: " + ", ".join(bad))
        self.dtype = dtype
        self.dt = c["dt"]
        self.lambda_ = c["lambda"]
        self.max_accel = c["max_accel"] if max_accel is None else max_accel
        self.sigma = torch.tensor(c["sigma"], dtype=dtype)
        self.w_goal, self.w_velocity = w["goal"], w["velocity"]
        self.w_control, self.w_obstacle = w["control"], w["obstacle"]
        self.start = torch.tensor(start, dtype=dtype)
        self.goal = torch.tensor(goal, dtype=dtype)
        self.centers = torch.tensor(obstacles[:, :3], dtype=dtype)
        self.radius_sq = torch.tensor((obstacles[:, 3] + c["obstacle_margin_m"]) ** 2, dtype=dtype)

    def dynamics(self, state, u):
        v = state[:, 3:] + u * self.dt
        p = state[:, :3] + v * self.dt
        return torch.cat((p, v), dim=1)

    def running_cost(self, state, u):
        p, v = state[:, :3], state[:, 3:]
        cost = self.w_goal * squared_norm(p - self.goal) + self.w_velocity * squared_norm(v)
        cost = cost + self.w_control * squared_norm(u)
        inside = (squared_norm(p.unsqueeze(1) - self.centers) < self.radius_sq).any(dim=1)  # (K, obstacles)
        return cost + self.w_obstacle * inside.to(self.dtype)

    def clamp(self, u):
        return torch.clamp(u, -self.max_accel, self.max_accel)

    def state_costs(self, controls):
        """C_k (K,) of control sequences (K, H, 3): clamped, then rolled out step by step as
        pytorch_mppi rolls out its samples (dynamics, then the running cost of the new state)."""
        u = self.clamp(controls.to(self.dtype))
        state = self.start.expand(u.shape[0], -1)
        cost = torch.zeros(u.shape[0], dtype=self.dtype)
        for t in range(u.shape[1]):
            state = self.dynamics(state, u[:, t])
            cost = cost + self.running_cost(state, u[:, t])
        return cost

    def common(self, samples, horizon, lambda_):
        """The arguments every pytorch_mppi controller here gets: K, H, lambda (the benchmark's
        unless given), noise covariance diag(sigma^2), a zero initial plan (sightline's), no
        terminal cost."""
        return dict(nx=6, noise_sigma=torch.diag(self.sigma ** 2), num_samples=samples, horizon=horizon,
                    device="cpu", lambda_=self.lambda_ if lambda_ is None else lambda_,
                    U_init=torch.zeros(horizon, 3, dtype=self.dtype))

    def bound(self):
        return torch.full((3,), self.max_accel, dtype=self.dtype)

    def mppi(self, mppi_class, samples, horizon, lambda_=None):
        """pytorch_mppi's MPPI on this problem, the samples clamped to the acceleration box."""
        return mppi_class(self.dynamics, self.running_cost, u_min=-self.bound(), u_max=self.bound(),
                          **self.common(samples, horizon, lambda_))

    def kmppi(self, kmppi_class, kernel_class, samples, horizon, lambda_=None,
              support_points=SUPPORT_POINTS, kernel_width_steps=KERNEL_WIDTH_STEPS):
        """pytorch_mppi's KMPPI as sightline's kernel strategy: M support points over steps
        0 .. H-1, the RBF kernel of width s steps (KMPPI's time axis is in steps), the box on the
        support points and on the interpolated controls."""
        # KMPPI's constructor vectorizes its interpolation with torch.vmap, which torch 1.13 has
        # as functorch.vmap only.
        if not hasattr(torch, "vmap"):
            import functorch
            torch.vmap = functorch.vmap
        return kmppi_class(self.dynamics, self.running_cost, u_min=-self.bound(), u_max=self.bound(),
                           num_support_pts=support_points, kernel=kernel_class(sigma=kernel_width_steps),
                           **self.common(samples, horizon, lambda_))

    def smppi(self, smppi_class, samples, horizon, lambda_=None, rate_dt_s=RATE_DT_S,
              smoothness_weight=SMOOTHNESS_WEIGHT):
        """pytorch_mppi's SMPPI as sightline's smooth strategy: the noise on the rate, which is
        unbounded (u_min, u_max unset), the actions clamped to the box (action_min, action_max),
        delta_t = rate_dt_s and w_action_seq_cost = smoothness_weight (SMPPI adds that cost
        itself, as sightline's smooth sampler does)."""
        return smppi_class(self.dynamics, self.running_cost, action_min=-self.bound(), action_max=self.bound(),
                           delta_t=rate_dt_s, w_action_seq_cost=smoothness_weight,
                           **self.common(samples, horizon, lambda_))

    def controller(self, classes, strategy, samples, horizon, lambda_=None):
        """The pytorch_mppi controller of sightline's `strategy` (VARIANTS) at the strategies'
        defaults; `classes` has the upstream MPPI, KMPPI, SMPPI and RBFKernel."""
        if strategy == "white":
            return self.mppi(classes.MPPI, samples, horizon, lambda_)
        if strategy == "kernel":
            return self.kmppi(classes.KMPPI, classes.RBFKernel, samples, horizon, lambda_)
        if strategy == "smooth":
            return self.smppi(classes.SMPPI, samples, horizon, lambda_)
        raise ValueError(f"torch_problem: no pytorch_mppi controller for strategy {strategy!r}")
