// Fast MPPI kernel: samples in SIMD lanes, sample -> roll out -> cost fused per pack of samples
// with the whole rollout state in registers, oneTBB over fixed blocks of samples.
//
// Reproducibility: the noise of (sample, step) is a pure function of the key (pic/normal.h); a
// sample's rollout and cost do not depend on which thread runs it; the sums over samples run in
// a fixed order (weights: one thread, pack lanes then tail; update: one task per time step, packs
// in sample order). So the results are bitwise identical for any thread count.
// Per sample the arithmetic is the reference's (pic/reference_sampler.cc), operation by operation.
//
// Choices, measured on the 2-core AVX-512 machine (K = 4096, H = 50, one thread, CPU time):
// - The clamped noise is stored (3 * H * K doubles) for the weighted update rather than drawn
//   again: generating it costs ~34 ns per pack of 8 sample-steps, the update pass over the
//   stored noise ~5 ns.
// - Normals are generated for all steps of a pack group first, then the rollout consumes them:
//   the generation loop has independent iterations. With the inlined generator, fused
//   multiply-adds and step pairs (three Box-Muller pairs per two steps, none wasted) this took
//   one thread from 79 to 140 M sample-steps/s over a step-by-step loop calling the generator.
// - Two packs per group beat one (~9% CPU time).
// - The math is our own (pic/normal.h) rather than SLEEF or Highway's: the reference must draw
//   bitwise the same noise, and one template for scalar and packs guarantees it.
#include <tbb/cache_aligned_allocator.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/error.h"
#include "pic/nominal.h"
#include "pic/normal.h"
#include "pic/sampler.h"
#include "pic/weights.h"

#pragma GCC diagnostic ignored "-Wpsabi"  // packs never cross this file's boundary

namespace sightline::pic {
namespace {

using simd::kLanes;
using simd::PackD;
using simd::PackI;
using simd::PackU;
using simd::splat;

template <class T>
using AlignedVector = std::vector<T, tbb::cache_aligned_allocator<T>>;

/// Samples per parallel task: 8 packs, a few tens of microseconds of work.
constexpr int kPacksPerBlock = 8;
/// Packs rolled out together: two independent dependency chains keep the FP units busy.
constexpr int kPacksPerGroup = 2;

inline PackD clamp(PackD x, double lo, double hi) {
  x = x < lo ? splat<PackD>(lo) : x;
  return x > hi ? splat<PackD>(hi) : x;
}

class FastSampler final : public NominalSampler {
 public:
  FastSampler(const PicConfig& config, int threads) : NominalSampler(config) {
    SIGHTLINE_CHECK(threads >= 1, "pic sampler: threads: must be >= 1 (got ", threads, ")");
    arena_.initialize(threads);
    const int h = config_.horizon;
    packs_ = (config_.samples + kLanes - 1) / kLanes;
    padded_ = packs_ * kLanes;
    blocks_ = (packs_ + kPacksPerBlock - 1) / kPacksPerBlock;
    eps_.assign(static_cast<std::size_t>(3) * h * padded_, 0.0);
    state_cost_.assign(padded_, 0.0);
    is_sum_.assign(padded_, 0.0);
    cost_.assign(padded_, 0.0);
    weights_.assign(padded_, 0.0);
    nominal_soa_.assign(3 * h, 0.0);
    is_coef_.assign(3 * h, 0.0);
    target_.assign(3 * h, 0.0);
    delta_.assign(3 * h, 0.0);
  }

  IterationStats iterate(const PicProblem& problem, const NoiseKey& key) override {
    validate_problem(problem);
    prepare(problem);
    const noise::Stream stream = noise::make_stream(key);
    const bool occlusion = problem.has_view_target && config_.weights.occlusion > 0.0;
    arena_.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<int>(0, blocks_, 1),
          [&](const tbb::blocked_range<int>& r) {
            for (int b = r.begin(); b != r.end(); ++b) {
              if (occlusion) {
                rollout_block<true>(problem, stream, b);
              } else {
                rollout_block<false>(problem, stream, b);
              }
            }
          },
          tbb::simple_partitioner());
    });
    const IterationStats stats = compute_weights();
    arena_.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<int>(0, config_.horizon, 1),
          [&](const tbb::blocked_range<int>& r) {
            for (int t = r.begin(); t != r.end(); ++t) weighted_noise(t);
          },
          tbb::simple_partitioner());
    });
    apply_update(config_, delta_.data(), nominal_);
    return stats;
  }

  std::span<const double> weights() const override {
    return {weights_.data(), static_cast<std::size_t>(config_.samples)};
  }
  std::span<const double> costs() const override {
    return {cost_.data(), static_cast<std::size_t>(config_.samples)};
  }

 private:
  // Per-iteration tables shared read-only by all tasks: the nominal and importance-sampling
  // coefficients axis-major, obstacle centers and inflated radii per step, the view target.
  void prepare(const PicProblem& problem) {
    const int h = config_.horizon;
    for (int t = 0; t < h; ++t) {
      for (int i = 0; i < 3; ++i) {
        nominal_soa_[i * h + t] = nominal_[t][i];
        is_coef_[i * h + t] = nominal_[t][i] / (config_.sigma[i] * config_.sigma[i]);
      }
    }
    obstacles_ = static_cast<int>(problem.obstacles.size());
    // Grows only when a problem has more obstacles than any before: no allocation in steady state.
    if (centers_.size() < static_cast<std::size_t>(3 * h * obstacles_)) centers_.resize(3 * h * obstacles_);
    if (radius_sq_.size() < static_cast<std::size_t>(obstacles_)) radius_sq_.resize(obstacles_);
    for (int j = 0; j < obstacles_; ++j) {
      const Obstacle& o = problem.obstacles[j];
      const double r = o.radius + config_.obstacle_margin_m;
      radius_sq_[j] = r * r;
      for (int t = 0; t < h; ++t) {
        const double time_s = static_cast<double>(t + 1) * config_.dt;
        for (int i = 0; i < 3; ++i) {
          centers_[(t * obstacles_ + j) * 3 + i] = o.center[i] + o.velocity[i] * time_s;
        }
      }
    }
    if (problem.has_view_target) {
      const UavState& tg = problem.view_target;
      for (int t = 0; t < h; ++t) {
        const double time_s = static_cast<double>(t + 1) * config_.dt;
        for (int i = 0; i < 3; ++i) target_[t * 3 + i] = tg.p[i] + tg.v[i] * time_s;
      }
    }
  }

  template <bool kOcclusion>
  void rollout_block(const PicProblem& problem, const noise::Stream& stream, int block) {
    const int first = block * kPacksPerBlock;
    const int last = std::min(first + kPacksPerBlock, packs_);
    int pack = first;
    for (; pack + kPacksPerGroup <= last; pack += kPacksPerGroup) {
      rollout_packs<kOcclusion, kPacksPerGroup>(problem, stream, pack);
    }
    for (; pack < last; ++pack) rollout_packs<kOcclusion, 1>(problem, stream, pack);
  }

  // Rolls out N packs of samples starting at pack `first_pack`, fused with their noise and cost.
  template <bool kOcclusion, int N>
  void rollout_packs(const PicProblem& problem, const noise::Stream& stream, int first_pack) {
    const int h = config_.horizon;
    const double dt = config_.dt;
    const double a = config_.max_accel;
    const CostWeights& w = config_.weights;
    const double sigma[3] = {config_.sigma[0], config_.sigma[1], config_.sigma[2]};
    const double goal[3] = {problem.goal[0], problem.goal[1], problem.goal[2]};
    const double gv[3] = {problem.goal_velocity[0], problem.goal_velocity[1], problem.goal_velocity[2]};
    PackD p[N][3], v[N][3], cost[N], is_sum[N];
    PackU index[N];
    for (int n = 0; n < N; ++n) {
      for (int i = 0; i < 3; ++i) {
        p[n][i] = splat<PackD>(problem.start.p[i]);
        v[n][i] = splat<PackD>(problem.start.v[i]);
      }
      cost[n] = splat<PackD>(0.0);
      is_sum[n] = splat<PackD>(0.0);
      for (int l = 0; l < kLanes; ++l) index[n][l] = static_cast<std::uint64_t>((first_pack + n) * kLanes + l);
    }
    // Noise first, for all steps, into the noise array (a few KB, stays in L1): the generation
    // loop has no dependency between iterations, so it runs at full throughput.
    for (int g = 0; 2 * g < h; ++g) {
      for (int n = 0; n < N; ++n) {
        PackD z[6];
        noise::normals_step_pair<PackD>(stream, index[n], static_cast<std::uint32_t>(g), z);
        const int steps = std::min(2, h - 2 * g);
        for (int s = 0; s < steps; ++s) {
          double* eps_t = eps_.data() + static_cast<std::size_t>(3 * (2 * g + s)) * padded_ +
                          (first_pack + n) * kLanes;
          for (int i = 0; i < 3; ++i) simd::store(eps_t + i * padded_, z[3 * s + i]);
        }
      }
    }
    // Then the rollout, replacing each normal by the clamped noise it produced.
    for (int t = 0; t < h; ++t) {
      double* eps_t = eps_.data() + static_cast<std::size_t>(3 * t) * padded_;
      const double time_s = static_cast<double>(t + 1) * dt;
      const double goal_t[3] = {goal[0] + gv[0] * time_s, goal[1] + gv[1] * time_s,
                                goal[2] + gv[2] * time_s};
      for (int n = 0; n < N; ++n) {
        PackD u[3], e[3];
        for (int i = 0; i < 3; ++i) {
          double* slot = eps_t + i * padded_ + (first_pack + n) * kLanes;
          const double nom = nominal_soa_[i * h + t];
          u[i] = clamp(nom + sigma[i] * simd::load(slot), -a, a);
          e[i] = u[i] - nom;
          simd::store(slot, e[i]);
          v[n][i] = v[n][i] + u[i] * dt;
          p[n][i] = p[n][i] + v[n][i] * dt;
        }
        const PackD gx = p[n][0] - goal_t[0], gy = p[n][1] - goal_t[1], gz = p[n][2] - goal_t[2];
        PackD c = cost[n];
        c = c + w.goal * (gx * gx + gy * gy + gz * gz);
        const PackD ex = v[n][0] - gv[0], ey = v[n][1] - gv[1], ez = v[n][2] - gv[2];
        c = c + w.velocity * (ex * ex + ey * ey + ez * ez);
        c = c + w.control * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        const double* centers_t = centers_.data() + 3 * t * obstacles_;
        PackI inside = splat<PackI>(0);
        for (int j = 0; j < obstacles_; ++j) {
          const PackD dx = p[n][0] - centers_t[3 * j], dy = p[n][1] - centers_t[3 * j + 1],
                      dz = p[n][2] - centers_t[3 * j + 2];
          inside |= (dx * dx + dy * dy + dz * dz < radius_sq_[j]);
        }
        c = c + (inside != 0 ? splat<PackD>(w.obstacle) : splat<PackD>(0.0));
        if constexpr (kOcclusion) {
          const double* q = target_.data() + 3 * t;
          const PackD sx = q[0] - p[n][0], sy = q[1] - p[n][1], sz = q[2] - p[n][2];
          const PackD ss = sx * sx + sy * sy + sz * sz;
          PackI blocked = splat<PackI>(0);
          for (int j = 0; j < obstacles_; ++j) {
            const PackD wx = centers_t[3 * j] - p[n][0], wy = centers_t[3 * j + 1] - p[n][1],
                        wz = centers_t[3 * j + 2] - p[n][2];
            PackD f = ss > 0.0 ? (wx * sx + wy * sy + wz * sz) / ss : splat<PackD>(0.0);
            f = clamp(f, 0.0, 1.0);
            const PackD dx = wx - f * sx, dy = wy - f * sy, dz = wz - f * sz;
            blocked |= (dx * dx + dy * dy + dz * dz < radius_sq_[j]);
          }
          c = c + (blocked != 0 ? splat<PackD>(w.occlusion) : splat<PackD>(0.0));
        }
        cost[n] = c;
        is_sum[n] = is_sum[n] + (is_coef_[t] * e[0] + is_coef_[h + t] * e[1] + is_coef_[2 * h + t] * e[2]);
      }
    }
    const double end_s = static_cast<double>(h) * dt;
    const double goal_end[3] = {goal[0] + gv[0] * end_s, goal[1] + gv[1] * end_s,
                                goal[2] + gv[2] * end_s};
    for (int n = 0; n < N; ++n) {
      const PackD gx = p[n][0] - goal_end[0], gy = p[n][1] - goal_end[1], gz = p[n][2] - goal_end[2];
      const PackD c = cost[n] + w.terminal * (gx * gx + gy * gy + gz * gz);
      simd::store(state_cost_.data() + (first_pack + n) * kLanes, c);
      simd::store(is_sum_.data() + (first_pack + n) * kLanes, is_sum[n]);
    }
  }

  // Sums over the first K samples at temperature T: full packs lane-wise, then the tail.
  WeightSums sums(double temperature, double min_cost) const {
    const int full = config_.samples / kLanes;
    PackD sum_cost = splat<PackD>(0.0), z = sum_cost, sum_sq = sum_cost, sum_e_delta = sum_cost;
    for (int pk = 0; pk < full; ++pk) {
      const PackD c = simd::load(cost_.data() + pk * kLanes);
      const PackD d = c - min_cost;
      const PackD e = noise::exp_nonpositive<PackD>(-(d / temperature));
      sum_cost += c;
      z += e;
      sum_sq += e * e;
      sum_e_delta += e * d;
    }
    WeightSums s;
    s.min_cost = min_cost;
    s.sum_cost = simd::reduce_add(sum_cost);
    s.z = simd::reduce_add(z);
    s.sum_sq = simd::reduce_add(sum_sq);
    s.sum_e_delta = simd::reduce_add(sum_e_delta);
    for (int k = full * kLanes; k < config_.samples; ++k) {
      const double d = cost_[k] - min_cost;
      const double e = noise::exp_nonpositive<double>(-(d / temperature));
      s.sum_cost += cost_[k];
      s.z += e;
      s.sum_sq += e * e;
      s.sum_e_delta += e * d;
    }
    return s;
  }

  // Total costs, temperature, weights (zero in padding lanes) and the iteration's statistics.
  IterationStats compute_weights() {
    const int k_count = config_.samples;
    for (int pk = 0; pk < packs_; ++pk) {
      const PackD c = simd::load(state_cost_.data() + pk * kLanes) +
                      config_.lambda * simd::load(is_sum_.data() + pk * kLanes);
      simd::store(cost_.data() + pk * kLanes, c);
    }
    double min_cost = cost_[0], max_cost = cost_[0];
    for (int k = 1; k < k_count; ++k) {
      min_cost = std::min(min_cost, cost_[k]);
      max_cost = std::max(max_cost, cost_[k]);
    }
    double temperature = config_.lambda;
    if (config_.adaptive_ess_fraction > 0.0) {
      temperature = adapt_lambda(max_cost - min_cost, ess_target(config_), config_.lambda,
                                 [&](double lam) {
                                   const WeightSums s = sums(lam, min_cost);
                                   return s.z * s.z / s.sum_sq;
                                 });
    }
    const WeightSums s = sums(temperature, min_cost);
    for (int pk = 0; pk < packs_; ++pk) {
      const PackD c = simd::load(cost_.data() + pk * kLanes);
      const PackD e = noise::exp_nonpositive<PackD>(-((c - min_cost) / temperature));
      simd::store(weights_.data() + pk * kLanes, e / s.z);
    }
    for (int k = k_count; k < padded_; ++k) weights_[k] = 0.0;
    return stats_from_sums(s, temperature, k_count);
  }

  // delta[i][t] = sum_k w_k eps_k,t,i over the padded samples (padding weights are 0), in
  // sample order with four interleaved pack accumulators.
  void weighted_noise(int t) {
    const int h = config_.horizon;
    for (int i = 0; i < 3; ++i) {
      const double* e = eps_.data() + static_cast<std::size_t>(3 * t + i) * padded_;
      PackD acc[4] = {splat<PackD>(0.0), splat<PackD>(0.0), splat<PackD>(0.0), splat<PackD>(0.0)};
      int pk = 0;
      for (; pk + 4 <= packs_; pk += 4) {
        for (int m = 0; m < 4; ++m) {
          acc[m] += simd::load(weights_.data() + (pk + m) * kLanes) * simd::load(e + (pk + m) * kLanes);
        }
      }
      for (; pk < packs_; ++pk) acc[0] += simd::load(weights_.data() + pk * kLanes) * simd::load(e + pk * kLanes);
      delta_[i * h + t] = simd::reduce_add((acc[0] + acc[1]) + (acc[2] + acc[3]));
    }
  }

  tbb::task_arena arena_;
  int packs_ = 0;   // ceil(K / kLanes)
  int padded_ = 0;  // packs_ * kLanes
  int blocks_ = 0;  // ceil(packs_ / kPacksPerBlock)
  int obstacles_ = 0;
  AlignedVector<double> eps_;         // [t][axis][padded sample], clamped noise
  AlignedVector<double> state_cost_;  // C_k
  AlignedVector<double> is_sum_;      // G_k
  AlignedVector<double> cost_;        // S_k = C_k + lambda * G_k
  AlignedVector<double> weights_;
  std::vector<double> nominal_soa_;   // [axis][t]
  std::vector<double> is_coef_;       // [axis][t]: u_nom / sigma^2
  std::vector<double> centers_;       // [t][obstacle][axis], predicted
  std::vector<double> radius_sq_;     // inflated
  std::vector<double> target_;        // [t][axis], predicted view target
  std::vector<double> delta_;         // [axis][t]
};

}  // namespace

std::unique_ptr<Sampler> make_fast_sampler(const PicConfig& config, int threads) {
  return std::make_unique<FastSampler>(config, threads);
}

}  // namespace sightline::pic
