// Fast MPPI kernel of any rollout model (pic/model.h): samples in SIMD lanes, sample -> roll out
// -> cost fused per pack of samples with the whole rollout state in registers, oneTBB over fixed
// blocks of samples.
//
// Reproducibility: the noise of (sample, step) is a pure function of the key (pic/normal.h); a
// sample's rollout and cost do not depend on which thread runs it; the sums over samples run in
// a fixed order: each block of samples (8 packs) reduces its weights and weighted noise relative to its
// own minimum cost (pack lanes, then pack order), and the block records are rescaled to the
// global minimum and added in block order on one thread (the weights too: each block keeps its
// own exponentials, weights() scales them). So the results are bitwise identical
// for any thread count.
// Per sample the arithmetic is the reference's (pic/model_rollout.h), operation by operation: the
// model's step and costs are the same templates instantiated for packs. The rollouts run in the
// model's precision (8 double or 16 float lanes per pack); the costs are widened to double, and
// the weights, the sums over samples and the update are in double for either precision.
//
// The design choices behind the block size, the kept noise and the generation order, with the
// measurements that made them, are in bench/README.md.
#pragma once

#include <tbb/cache_aligned_allocator.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/dynamics.h"
#include "core/error.h"
#include "pic/model.h"
#include "pic/nominal.h"
#include "pic/normal.h"
#include "pic/sampler.h"
#include "pic/sampling_strategy.h"
#include "pic/weights.h"

// Packs are passed by value between inline functions only, so the AVX-512 argument ABI note does
// not apply.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

namespace sightline::pic {

template <RolloutModel Model>
class FastSampler final : public NominalSampler<typename Model::Problem, Model::kControlDim> {
  using Problem = typename Model::Problem;
  static constexpr int D = Model::kControlDim;  // controls per step
  using Base = NominalSampler<Problem, D>;
  using Base::config_;
  using Base::nominal_;
  using Base::rate_;
  using Base::strategy_;
  using E = typename Model::Scalar;
  using Pack = simd::PackOf<E>;  // rollout lanes
  using PackD = simd::PackD;     // lanes of the double sums
  template <class T>
  using AlignedVector = std::vector<T, tbb::cache_aligned_allocator<T>>;

  static constexpr int kLanes = simd::lanes_of<Pack>;
  static constexpr int kDoubleLanes = simd::kLanes;
  /// Samples per parallel task: 8 packs, a few tens of microseconds of work.
  static constexpr int kPacksPerBlock = 8;
  static constexpr int kBlockSamples = kPacksPerBlock * kLanes;
  static constexpr int kChunksPerBlock = kBlockSamples / kDoubleLanes;
  /// Doubles before the per-row sums in a block record (see reduce_block).
  static constexpr int kRecordHeader = 5;
  static constexpr PackD kLaneOffsets = {0, 1, 2, 3, 4, 5, 6, 7};
  /// Packs rolled out together: the samples of one float pack of noise (two double packs, whose
  /// two independent dependency chains keep the FP units busy, or one float pack).
  static constexpr int kPacksPerGroup = simd::kFloatLanes / kLanes;
  static constexpr int kGroupSamples = simd::kFloatLanes;
  static constexpr int kGroupsPerBlock = kPacksPerBlock / kPacksPerGroup;
  static constexpr int kChunksPerGroup = kGroupSamples / kDoubleLanes;
  static_assert(kPacksPerBlock % kPacksPerGroup == 0);
  struct FreeDeleter {
    void operator()(E* p) const { std::free(p); }
  };
  /// One arena slot's block scratch (see scratch_), a line apart from the next slot's pointers;
  /// `drawn` holds a group's normals before they are shaped (kernel, colored).
  struct alignas(128) SlotScratch {
    std::unique_ptr<E[], FreeDeleter> eps;
    AlignedVector<float> drawn;
  };

 public:
  FastSampler(const PicConfig& config, Model model, int threads)
      : Base(config, kPrecisionOf<typename Model::Scalar>), model_(std::move(model)) {
    SIGHTLINE_CHECK(threads >= 1, "pic sampler: threads: must be >= 1 (got ", threads, ")");
    arena_.initialize(threads);
    slots_ = threads;
    const int h = config_.horizon;
    // Whole noise groups: the padding samples are rolled out and weighted zero.
    packs_ = (config_.samples + kGroupSamples - 1) / kGroupSamples * kPacksPerGroup;
    padded_ = packs_ * kLanes;
    blocks_ = (packs_ + kPacksPerBlock - 1) / kPacksPerBlock;
    adaptive_ = config_.adaptive_ess_fraction > 0.0;
    group_size_ = static_cast<std::size_t>(D) * h * kGroupSamples;
    if (adaptive_) {
      // The temperature needs every cost first, so the noise of all samples is kept.
      eps_.assign(static_cast<std::size_t>(D) * h * padded_, 0);
    } else {
      scratch_size_ = static_cast<std::size_t>(D) * h * kBlockSamples;
    }
    scratch_.resize(threads);  // each allocated by its thread on first use (run_task)
    // Float rollouts shape colored noise in place; the others draw into a group's own rows.
    const bool in_place = strategy_.kind == SamplingStrategy::kColored && std::is_same_v<E, float>;
    if (strategy_.shapes() && !in_place) drawn_size_ = static_cast<std::size_t>(D) * strategy_.draws * kGroupSamples;
    record_ = (kRecordHeader + D * h + 7) / 8 * 8;  // whole cache lines: no false sharing
    partials_.assign(static_cast<std::size_t>(blocks_) * record_, 0.0);
    block_scale_.assign(blocks_, 0.0);
    cost_.assign(padded_, 0.0);
    weights_.assign(padded_, 0.0);
    block_weights_.assign(padded_, 0.0);
    nominal_soa_.assign(D * h, 0.0);
    is_coef_.assign(D * h, 0.0);
    delta_.assign(D * h, 0.0);
  }

  IterationStats iterate(const Problem& problem, const NoiseKey& key) override {
    int tasks = begin_iteration(problem, key);
    for (int pass = 0; tasks > 0; ++pass) {
      arena_.execute([&] {
        tbb::parallel_for(
            tbb::blocked_range<int>(0, tasks, 1),
            [&](const tbb::blocked_range<int>& r) {
              for (int b = r.begin(); b != r.end(); ++b) run_task(pass, b);
            },
            affinity_);
      });
      tasks = end_pass(pass);
    }
    return end_iteration();
  }

  // The passes: with a fixed temperature one pass, in which a block rolls out into its thread's
  // scratch (L2-resident) and reduces it at once, so the noise never goes to memory and the
  // threads meet once per iteration. With the adaptive temperature the noise of every sample is
  // kept: pass 0 rolls out, the temperature is chosen from all costs, pass 1 reduces.
  int begin_iteration(const Problem& problem, const NoiseKey& key) override {
    model_.validate(problem);
    model_.prepare(config_, problem);
    prepare_nominal();
    stream_ = noise::make_stream(key);
    temperature_ = config_.lambda;
    return blocks_;
  }

  int max_threads() const override { return slots_; }

  void run_task(int pass, int b) override {
    const int slot = tbb::this_task_arena::current_thread_index();
    SIGHTLINE_ASSERT(slot >= 0 && slot < slots_, "arena slot ", slot, " of a sampler made for ", slots_, " threads");
    SlotScratch& scratch = scratch_[slot];
    if (scratch.drawn.size() < drawn_size_) scratch.drawn.assign(drawn_size_, 0.0f);
    if (!adaptive_) {
      E* eps = scratch.eps.get();
      if (eps == nullptr) eps = allocate_scratch(scratch);
      rollout_block(stream_, b, eps, scratch.drawn.data());
      reduce_block(b, eps, temperature_);
    } else if (pass == 0) {
      rollout_block(stream_, b, eps_.data() + b * kGroupsPerBlock * group_size_, scratch.drawn.data());
    } else {
      reduce_block(b, eps_.data() + b * kGroupsPerBlock * group_size_, temperature_);
    }
  }

  int end_pass(int pass) override {
    if (!adaptive_ || pass == 1) return 0;
    double min_cost = cost_[0], max_cost = cost_[0];
    for (int k = 1; k < config_.samples; ++k) {
      min_cost = std::min(min_cost, cost_[k]);
      max_cost = std::max(max_cost, cost_[k]);
    }
    temperature_ = adapt_lambda(max_cost - min_cost, ess_target(config_), config_.lambda,
                                [&](double lam) { return sums(lam, min_cost); });
    return blocks_;
  }

  IterationStats end_iteration() override { return finish(temperature_); }

  // The weights are scaled here, on demand, not in finish: finish writing every sample's weight
  // would pull each block's lines into the calling thread's cache, and the next iteration's
  // worker thread would have to fetch them back (a cross-core transfer per cache line).
  std::span<const double> weights() const override {
    if (weights_stale_) {
      for (int b = 0; b < blocks_; ++b) {
        const int end = std::min(padded_, (b + 1) * kBlockSamples);
        for (int k = b * kBlockSamples; k < end; ++k) weights_[k] = block_weights_[k] * block_scale_[b];
      }
      weights_stale_ = false;
    }
    return {weights_.data(), static_cast<std::size_t>(config_.samples)};
  }
  std::span<const double> costs() const override {
    return {cost_.data(), static_cast<std::size_t>(config_.samples)};
  }

 private:
  // The calling thread's scratch, from the C allocator and first written here: glibc serves a
  // thread from an arena of its own while threads are few, and from fresh pages above its mmap
  // threshold. (The first iteration pays for it.)
  E* allocate_scratch(SlotScratch& slot) {
    constexpr std::size_t kAlign = 4096;
    const std::size_t bytes = (scratch_size_ * sizeof(E) + kAlign - 1) / kAlign * kAlign;
    E* p = static_cast<E*>(std::aligned_alloc(kAlign, bytes));
    if (p == nullptr) throw std::bad_alloc();
    std::fill(p, p + scratch_size_, E(0));
    slot.eps.reset(p);
    return p;
  }

  // Per-iteration tables shared read-only by all tasks (the model keeps its own): the nominal,
  // the smooth strategy's rate and the importance-sampling coefficients, axis-major.
  void prepare_nominal() {
    const int h = config_.horizon;
    const bool smooth = strategy_.smooth();
    if (smooth) rate_soa_.resize(nominal_soa_.size());
    for (int t = 0; t < h; ++t) {
      for (int i = 0; i < D; ++i) {
        nominal_soa_[i * h + t] = simd::narrow<E>(nominal_[t][i]);
        if (smooth) rate_soa_[i * h + t] = simd::narrow<E>(rate_[t][i]);
        is_coef_[i * h + t] =
            simd::narrow<E>((smooth ? rate_[t][i] : nominal_[t][i]) / (config_.sigma[i] * config_.sigma[i]));
      }
    }
  }

  // Rolls out one block; the noise of its g-th group goes to eps[g * group_size_ ..] (see
  // rollout_group), and its total costs S_k to cost_. `drawn`: the slot's drawn_size_ floats.
  void rollout_block(const noise::Stream& stream, int block, E* eps, float* drawn) {
    const int first = block * kPacksPerBlock;
    const int last = std::min(first + kPacksPerBlock, packs_);
    for (int pack = first; pack < last; pack += kPacksPerGroup) {
      E* group = eps + (pack - first) / kPacksPerGroup * group_size_;
      if (strategy_.smooth()) {
        rollout_group<true>(stream, pack, group, drawn);
      } else {
        rollout_group<false>(stream, pack, group, drawn);
      }
    }
  }

  // The group's normals of every step in its rows (see rollout_group), as the strategy shapes them.
  void draw_group(const noise::Stream& stream, simd::PackU32 index, E* eps, float* drawn) const {
    const int h = config_.horizon;
    if (!strategy_.shapes()) {
      noise::normals_group_rows<E, D>(stream, index, h, eps);
      return;
    }
    if constexpr (std::is_same_v<E, float>) {
      if (drawn_size_ == 0) drawn = eps;  // colored, in place
    }
    noise::normals_group_rows<float, D>(stream, index, strategy_.draws, drawn);
    shape_normals<simd::PackF, D>(strategy_, h, drawn, [&](int r, simd::PackF z) {
      E* row = eps + static_cast<std::size_t>(r) * kGroupSamples;
      if constexpr (std::is_same_v<E, float>) {
        simd::store(row, z);
      } else {
        simd::store_as_double(row, z);
      }
    });
  }

  // Rolls out the kPacksPerGroup packs of samples starting at pack `first_pack`, fused with their
  // noise and cost. The group's noise e (sample_axis) goes to eps[(D t + axis) * kGroupSamples + j], j
  // the sample's place in the group: contiguous rows, so the group's noise stays in L1 between the
  // two loops (rows a block apart would fall into a few cache sets). kSmooth: the smooth strategy.
  template <bool kSmooth>
  void rollout_group(const noise::Stream& stream, int first_pack, E* eps, float* drawn) {
    constexpr int N = kPacksPerGroup;
    const int h = config_.horizon;
    const E a = simd::narrow<E>(config_.max_accel);
    const E rate_dt = simd::narrow<E>(strategy_.rate_dt), inv_rate_dt = simd::narrow<E>(1.0 / strategy_.rate_dt);
    E sigma[D];
    for (int i = 0; i < D; ++i) sigma[i] = simd::narrow<E>(config_.sigma[i]);
    const Model& model = model_;
    typename Model::template State<Pack> state[N];
    Pack cost[N], is_sum[N];
    [[maybe_unused]] Pack roughness[N], previous[N][D];
    for (int n = 0; n < N; ++n) {
      state[n] = model.template start<Pack>();
      cost[n] = simd::splat<Pack>(0);
      is_sum[n] = simd::splat<Pack>(0);
      if constexpr (kSmooth) roughness[n] = simd::splat<Pack>(0);
    }
    simd::PackU32 index;
    for (int l = 0; l < kGroupSamples; ++l) index[l] = static_cast<std::uint32_t>(first_pack * kLanes + l);
    // Noise first, for all steps, into the noise array (a few KB, stays in L1): the generation
    // loop has no dependency between iterations, so it runs at full throughput.
    draw_group(stream, index, eps, drawn);
    // Then the rollout, replacing each normal by the noise it produced.
    for (int t = 0; t < h; ++t) {
      E* eps_t = eps + static_cast<std::size_t>(D * t) * kGroupSamples;
      // Unrolled, the packs' states stay in registers; as a loop they went to memory each step.
#pragma GCC unroll 2
      for (int n = 0; n < N; ++n) {
        Pack u[D], e[D];
        for (int i = 0; i < D; ++i) {
          E* slot = eps_t + i * kGroupSamples + n * kLanes;
          const E nom = nominal_soa_[i * h + t];
          const E r = kSmooth ? rate_soa_[i * h + t] : E(0);
          const AxisSample<Pack, E> s = sample_axis<kSmooth>(simd::load(slot), nom, r, sigma[i], rate_dt, inv_rate_dt, a);
          u[i] = s.u;
          e[i] = s.e;
          simd::store(slot, e[i]);
        }
        model.step(state[n], u);
        Pack c = cost[n];
        model.running_cost(state[n], u, t, [&c](int, Pack term) { c = c + term; });
        cost[n] = c;
        E coef[D];
        for (int i = 0; i < D; ++i) coef[i] = is_coef_[i * h + t];
        is_sum[n] = is_sum[n] + weighted_axis_sum<D>(coef, e);
        if constexpr (kSmooth) {
          if (t > 0) roughness[n] = roughness[n] + squared_change<D>(u, previous[n]);
          for (int i = 0; i < D; ++i) previous[n][i] = u[i];
        }
      }
    }
    const E gamma = simd::narrow<E>(config_.importance_sampling_scale);
    [[maybe_unused]] const E weight = simd::narrow<E>(strategy_.smoothness_weight);
    for (int n = 0; n < N; ++n) {
      Pack c = cost[n];
      model.terminal_cost(state[n], [&c](int, Pack term) { c = c + term; });
      Pack total = c + gamma * is_sum[n];
      if constexpr (kSmooth) total = total + weight * roughness[n];
      simd::store_as_double(cost_.data() + (first_pack + n) * kLanes, total);
    }
  }

  // Sums over the first K samples at temperature T: full packs lane-wise, then the tail.
  WeightSums sums(double temperature, double min_cost) const {
    const int full = config_.samples / kDoubleLanes;
    const double rate = 1.0 / temperature;
    PackD sum_cost = simd::splat<PackD>(0.0), z = sum_cost, sum_sq = sum_cost, sum_e_delta = sum_cost,
          sum_sq_delta = sum_cost;
    for (int pk = 0; pk < full; ++pk) {
      const PackD c = simd::load(cost_.data() + pk * kDoubleLanes);
      const PackD d = c - min_cost;
      const PackD e = noise::exp_nonpositive<PackD>(-(d * rate));
      sum_cost += c;
      z += e;
      sum_sq += e * e;
      sum_e_delta += e * d;
      sum_sq_delta += e * e * d;
    }
    WeightSums s;
    s.min_cost = min_cost;
    s.sum_cost = simd::reduce_add(sum_cost);
    s.z = simd::reduce_add(z);
    s.sum_sq = simd::reduce_add(sum_sq);
    s.sum_e_delta = simd::reduce_add(sum_e_delta);
    s.sum_sq_delta = simd::reduce_add(sum_sq_delta);
    for (int k = full * kDoubleLanes; k < config_.samples; ++k) {
      const double d = cost_[k] - min_cost;
      const double e = noise::exp_nonpositive<double>(-(d * rate));
      s.sum_cost += cost_[k];
      s.z += e;
      s.sum_sq += e * e;
      s.sum_e_delta += e * d;
      s.sum_sq_delta += e * e * d;
    }
    return s;
  }

  // The block's partial sums relative to its own minimum cost m_b: with e'_k = exp(-(S_k - m_b) / T)
  // over its real samples (padding lanes count zero), the record is m_b, sum S_k, sum e'_k,
  // sum e'_k^2, sum e'_k (S_k - m_b), then sum e'_k eps_k for each row (D t + axis) of eps,
  // stored axis-major (axis h + t, as delta_). The sums run over chunks of kDoubleLanes samples
  // (a pack is one or two chunks).
  void reduce_block(int block, const E* eps, double temperature) {
    const int h = config_.horizon;
    const int first = block * kPacksPerBlock;
    const int chunks = std::min(kPacksPerBlock, packs_ - first) * (kLanes / kDoubleLanes);
    const int k_begin = first * kLanes;
    const int k_end = std::min(config_.samples, k_begin + chunks * kDoubleLanes);
    double m = cost_[k_begin];
    for (int k = k_begin + 1; k < k_end; ++k) m = std::min(m, cost_[k]);
    const PackD zero = simd::splat<PackD>(0.0);
    const double rate = 1.0 / temperature;
    PackD e[kChunksPerBlock];
    PackD sum_cost = zero, z = zero, sum_sq = zero, sum_e_delta = zero;
    for (int j = 0; j < chunks; ++j) {
      const int k0 = k_begin + j * kDoubleLanes;
      const PackD c = simd::load(cost_.data() + k0);
      const auto real = kLaneOffsets + static_cast<double>(k0) < static_cast<double>(config_.samples);
      const PackD d = real ? c - m : zero;
      const PackD ej = real ? noise::exp_nonpositive<PackD>(-(d * rate)) : zero;
      sum_cost += real ? c : zero;
      z += ej;
      sum_sq += ej * ej;
      sum_e_delta += ej * d;
      e[j] = ej;
      simd::store(block_weights_.data() + k0, ej);  // rescaled to w_k in weights()
    }
    double* record = partials_.data() + static_cast<std::size_t>(block) * record_;
    record[0] = m;
    record[1] = simd::reduce_add(sum_cost);
    record[2] = simd::reduce_add(z);
    record[3] = simd::reduce_add(sum_sq);
    record[4] = simd::reduce_add(sum_e_delta);
    for (int r = 0; r < D * h; ++r) {
      const E* row = eps + static_cast<std::size_t>(r) * kGroupSamples;
      PackD acc = e[0] * simd::load_as_double(row);
      for (int j = 1; j < chunks; ++j) {
        acc += e[j] * simd::load_as_double(row + j / kChunksPerGroup * group_size_ + j % kChunksPerGroup * kDoubleLanes);
      }
      record[kRecordHeader + r % D * h + r / D] = simd::reduce_add(acc);  // [axis][t], as delta_
    }
  }

  // Combines the block records in block order relative to the global minimum m (a block's sums
  // scale by f_b = exp(-(m_b - m) / T)), then the weights (zero in padding lanes), the update and
  // the iteration's statistics.
  IterationStats finish(double temperature) {
    const int h = config_.horizon;
    double min_cost = partials_[0];
    for (int b = 1; b < blocks_; ++b) min_cost = std::min(min_cost, partials_[b * record_]);
    WeightSums s;
    s.min_cost = min_cost;
    std::fill(delta_.begin(), delta_.end(), 0.0);
    for (int b = 0; b < blocks_; ++b) {
      const double* record = partials_.data() + static_cast<std::size_t>(b) * record_;
      s.sum_cost += record[1];
      const double gap = record[0] - min_cost;
      const double f = noise::exp_nonpositive<double>(-(gap * (1.0 / temperature)));
      block_scale_[b] = f;  // divided by Z below
      if (f == 0.0) continue;  // every weight of the block underflows; keeps 0 * inf out
      s.z += f * record[2];
      s.sum_sq += (f * f) * record[3];
      s.sum_e_delta += f * (record[4] + gap * record[2]);
      const double* sums = record + kRecordHeader;
      for (int r = 0; r < D * h; ++r) delta_[r] += f * sums[r];  // contiguous: vectorized
    }
    for (double& d : delta_) d /= s.z;
    // w_k = e'_k f_b / Z, formed in weights().
    for (double& f : block_scale_) f /= s.z;
    weights_stale_ = true;
    this->update_nominal(delta_.data());
    return stats_from_sums(s, temperature, config_.samples);
  }

  Model model_;
  tbb::task_arena arena_;
  int slots_ = 1;                 // threads of arena_: scratch_ has one entry per slot
  noise::Stream stream_;          // of the iteration in progress
  double temperature_ = 1.0;      // of the iteration in progress
  bool adaptive_ = false;
  int packs_ = 0;   // ceil(K / kGroupSamples) * kPacksPerGroup
  int padded_ = 0;  // packs_ * kLanes
  int blocks_ = 0;  // ceil(packs_ / kPacksPerBlock)
  int record_ = 0;  // doubles per block record in partials_
  std::size_t group_size_ = 0;        // elements of a group's clamped noise: D * H * kGroupSamples
  std::size_t scratch_size_ = 0;      // elements of a slot's scratch
  std::size_t drawn_size_ = 0;        // floats of a slot's drawn normals (kernel, colored; 0 in place)
  AlignedVector<E> eps_;              // adaptive only: per group [t][axis][group sample], clamped noise
  // Fixed temperature: per arena slot, the block's groups as in eps_. The thread that first runs
  // a block in a slot allocates that slot's scratch (a later thread in the slot reuses it): with
  // the calling thread's zeroed memory, the worker's blocks ran 10-70% slower on a VM host
  // (bench/README.md, "The 2-thread pass, block by block").
  std::vector<SlotScratch> scratch_;
  AlignedVector<double> partials_;    // per block: see reduce_block
  std::vector<double> block_scale_;   // per block: f_b / Z of finish
  AlignedVector<double> cost_;        // S_k = C_k + gamma * G_k
  AlignedVector<double> block_weights_;  // e'_k, relative to the block's minimum
  mutable AlignedVector<double> weights_;  // w_k, formed by weights() when stale
  mutable bool weights_stale_ = false;
  tbb::affinity_partitioner affinity_;  // a block goes back to the thread whose cache holds its costs
  std::vector<E> nominal_soa_;        // [axis][t]
  std::vector<E> rate_soa_;           // [axis][t], smooth only
  std::vector<E> is_coef_;            // [axis][t]: u_nom / sigma^2
  std::vector<double> delta_;         // [axis][t]
};

/// The fast sampler of `model` on `threads` threads; bitwise identical results for any count.
template <RolloutModel Model>
std::unique_ptr<SamplerOf<Model>> make_fast_sampler(const PicConfig& config, Model model, int threads) {
  return std::make_unique<FastSampler<Model>>(config, std::move(model), threads);
}

}  // namespace sightline::pic

#pragma GCC diagnostic pop
