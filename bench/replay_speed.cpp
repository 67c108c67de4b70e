// Google Benchmark: how fast TwinEstimator replays a recorded hour. One hour of the
// paper scenario (MODEL.md §10, 100 Hz, default errors) is simulated once into memory,
// outside every timed region; the benchmarks then time only TwinEstimator::process.
//
//  * BM_ReplayHour/M/rig/threads: a fresh estimator (default EstimatorOptions, a grid bank
//    of M, rig_errors on or off, its filters stepped by that many threads as
//    twinspin-replay --threads does, common/worker_pool.h)
//    processes all 360 000 samples; x_realtime = 3600 s / wall time per replay, us_per_sample = the mean cost
//    of one process() call over the whole hour (levelling period included).
//  * BM_ProcessSteadyState: one process() call per iteration, after a warm-up past the
//    600 s still period (filter and attitude running, tables and body moving).
#include <chrono>
#include <cstddef>
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>

#include "common/worker_pool.h"
#include "fusion/estimate.h"
#include "fusion/synced_sample.h"
#include "fusion/twin_estimator.h"
#include "sensors/sim/rig_simulator.h"
#include "sensors/sim/sim_options.h"
#include "sensors/truth_types.h"

namespace twinspin {
namespace {

constexpr double kHour = 3600.0;  // s

struct Recording {
  std::vector<SyncedSample> samples;
  double duration = 0.0;  // s
  double rate_hz = 0.0;   // Hz
};

/// The paper scenario's hour, simulated on first use and kept for all benchmarks.
const Recording& paper_hour() {
  static const Recording rec = [] {
    sim::SimOptions o;  // paper scenario, 3600 s, 100 Hz, seed 1, errors on
    o.duration = kHour;
    sim::RigSimulator simulator(o);
    Recording r;
    r.duration = o.duration;
    r.rate_hz = o.rate_hz;
    r.samples.reserve(simulator.sample_count());
    SyncedSample s;
    TruthRow truth;
    while (simulator.next(s, truth)) r.samples.push_back(s);
    return r;
  }();
  return rec;
}

// Arguments: the grid bank's size M (1 = the single EKF), rig (filter.rig_errors: 1 the
// default, 0 the thesis' 27 states) and the threads that step the bank's filters.
void BM_ReplayHour(benchmark::State& state) {
  const Recording& rec = paper_hour();
  EstimatorOptions options;  // defaults
  options.bank.size = static_cast<std::size_t>(state.range(0));
  options.filter.rig_errors = state.range(1) != 0;
  WorkerPool pool(static_cast<std::size_t>(state.range(2)));
  Estimate out;
  std::size_t produced = 0;
  double seconds = 0.0;  // wall time of the replays themselves
  for ([[maybe_unused]] auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    TwinEstimator estimator(options);
    estimator.set_bank_runner(&pool);
    for (const SyncedSample& s : rec.samples) {
      if (estimator.process(s, out)) ++produced;
    }
    benchmark::DoNotOptimize(out);
    benchmark::ClobberMemory();
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  const auto iterations = static_cast<double>(state.iterations());
  const auto n = static_cast<double>(rec.samples.size());
  const double per_replay = seconds / iterations;  // s
  // Plain counters (not kIsRate, which would print "k/s"): the hour's duration over the
  // wall time of one replay, and the mean cost of one process() call in microseconds.
  state.counters["x_realtime"] = rec.duration / per_replay;
  state.counters["us_per_sample"] = 1e6 * per_replay / n;
  state.counters["samples"] = n;
  state.counters["estimates"] = static_cast<double>(produced) / iterations;
}
BENCHMARK(BM_ReplayHour)
    ->Args({1, 1, 1})
    ->Args({16, 1, 1})
    ->Args({16, 1, 2})
    ->Args({1, 0, 1})
    ->Args({16, 0, 1})
    ->ArgNames({"M", "rig", "threads"})
    ->Iterations(3)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_ProcessSteadyState(benchmark::State& state) {
  const Recording& rec = paper_hour();
  const EstimatorOptions options;
  const auto warm_up = static_cast<std::size_t>(0.2 * static_cast<double>(rec.samples.size()));  // 720 s
  Estimate out;
  auto estimator = std::make_unique<TwinEstimator>(options);
  std::size_t k = 0;
  const auto restart = [&] {
    estimator = std::make_unique<TwinEstimator>(options);
    for (k = 0; k < warm_up; ++k) estimator->process(rec.samples[k], out);
  };
  restart();
  for ([[maybe_unused]] auto _ : state) {
    if (k == rec.samples.size()) {  // the hour is used up: start over (untimed)
      state.PauseTiming();
      restart();
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(estimator->process(rec.samples[k++], out));
    benchmark::ClobberMemory();
  }
  // Each sample stands for 1 / rate_hz of real time; kIsRate divides by the CPU time, so
  // this prints as "<x>/s": the real-time factor of one call.
  state.counters["x_realtime"] =
      benchmark::Counter(static_cast<double>(state.iterations()) / rec.rate_hz, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ProcessSteadyState)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace twinspin

BENCHMARK_MAIN();
