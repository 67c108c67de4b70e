// Google Benchmark: one error-filter step, structured (fusion/) against the dense
// reference (tests/support/dense_step.h), and its two halves (model building, applying).
// The grid bank (MODEL.md §7) of M = 8, 16, 32 filters against M single steps, both
// over the same simulated minute of inputs. The whole estimator per sample:
// bench/replay_speed.cpp.
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "fusion/error_filter.h"
#include "fusion/grid_bank.h"
#include "tests/support/dense_step.h"
#include "tests/support/simulated_inputs.h"

namespace twinspin {
namespace {

using namespace state;

struct StepCase {
  FilterVec x;
  FilterMat P;
  FilterInput in;
  ErrorFilterOptions options;
};

// rig_errors: with the MODEL.md §11 states (the default) or the thesis' 27.
StepCase make_case(bool rig_errors) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  StepCase c;
  c.options.rig_errors = rig_errors;
  ErrorFilter f(c.options);
  f.reset(0.3, -0.2);
  c.x = f.x();
  c.P = f.P();
  c.in.dt = 0.01;
  for (Vec3* v : {&c.in.gyro.gyro_a, &c.in.gyro.gyro_b, &c.in.gyro.gyro_a_f, &c.in.gyro.gyro_b_f})
    *v = Vec3(u(rng), u(rng), u(rng));
  c.in.gyro.accel_a_f = Vec3(1.0, 2.0, 9.5);
  c.in.gyro.accel_b_f = Vec3(-1.0, 0.5, 9.7);
  c.in.gyro.gyro_b_dot_f = Vec3(0.1, -0.05, 0.02);
  c.in.enc_a = 0.3;
  c.in.enc_b = -0.2;
  c.in.attitude_active = true;
  c.in.C_b_n = C_b_n_from_euler({0.3, 0.1, -0.2});
  c.in.omega_used = Vec3(0.01, -0.02, 0.03);
  f.start_attitude(Mat3::Identity() * 1e-4);
  c.P = f.P();
  return c;
}

void BM_StructuredStep(benchmark::State& state) {
  const StepCase c = make_case(state.range(0) != 0);
  ErrorFilter f(c.options);
  for ([[maybe_unused]] auto _ : state) {
    f.reset(c.x, c.P);
    benchmark::DoNotOptimize(f.step(c.in));
  }
}
BENCHMARK(BM_StructuredStep)->Arg(0)->Arg(1)->ArgName("rig");

void BM_DenseStep(benchmark::State& state) {
  const StepCase c = make_case(state.range(0) != 0);
  FilterVec x;
  FilterMat P;
  for ([[maybe_unused]] auto _ : state) {
    testing::dense_step(c.x, c.P, c.in, c.options, x, P);
    benchmark::DoNotOptimize(P.data());
  }
}
BENCHMARK(BM_DenseStep)->Arg(0)->Arg(1)->ArgName("rig");

void BM_BuildModelOnly(benchmark::State& state) {
  // The covariance-free, theta-free part of a step (shareable across a bank).
  const StepCase c = make_case(state.range(0) != 0);
  for ([[maybe_unused]] auto _ : state) benchmark::DoNotOptimize(build_step_model(c.x, c.in, c.options));
}
BENCHMARK(BM_BuildModelOnly)->Arg(0)->Arg(1)->ArgName("rig");

void BM_ApplyOnly(benchmark::State& state) {
  // The per-filter part of a step with a prebuilt model (what each bank member costs).
  const StepCase c = make_case(state.range(0) != 0);
  const StepModel m = build_step_model(c.x, c.in, c.options);
  ErrorFilter f(c.options);
  for ([[maybe_unused]] auto _ : state) {
    f.reset(c.x, c.P);
    benchmark::DoNotOptimize(f.apply(&m, c.in));
  }
}
BENCHMARK(BM_ApplyOnly)->Arg(0)->Arg(1)->ArgName("rig");

void BM_ResetOnly(benchmark::State& state) {
  // The cost of copying x and P that BM_StructuredStep includes.
  const StepCase c = make_case(state.range(0) != 0);
  ErrorFilter f(c.options);
  for ([[maybe_unused]] auto _ : state) {
    f.reset(c.x, c.P);
    benchmark::DoNotOptimize(f.P().data());
  }
}
BENCHMARK(BM_ResetOnly)->Arg(0)->Arg(1)->ArgName("rig");

}  // namespace
}  // namespace twinspin

namespace twinspin {
namespace {

// A minute of the paper's motion as filter inputs.
const std::vector<FilterInput>& minute_of_inputs() {
  static const std::vector<FilterInput> inputs = testing::simulated_inputs(60.0, 1, 10.0 / 60.0);
  return inputs;
}

// The same minute in the GNSS-aided mode (MODEL.md §8): velocity rows active.
const std::vector<FilterInput>& aided_minute_of_inputs() {
  static const std::vector<FilterInput> inputs = [] {
    std::vector<FilterInput> in = minute_of_inputs();
    for (FilterInput& i : in) {
      i.velocity_active = true;
      i.f_n = Vec3(0.1, 0.2, 9.82);
      i.transport = Vec3(1.57e-7, 1.57e-7, 2.7e-7);
      i.coriolis_u = 1.26e-4;
    }
    return in;
  }();
  return inputs;
}

// Steps `filter` (ErrorFilter or GridBank) through the minute, starting over (untimed) at
// its end. Aided: the velocity states active and a GNSS velocity update every 10th step
// (10 Hz fixes at 100 Hz samples).
template <typename Filter>
void step_through_minute(benchmark::State& state, Filter& filter, bool aided = false) {
  const std::vector<FilterInput>& inputs = aided ? aided_minute_of_inputs() : minute_of_inputs();
  std::size_t k = 1;
  auto restart = [&] {
    filter.reset(inputs[0].enc_a, inputs[0].enc_b);
    if (aided) filter.start_velocity(Eigen::Matrix2d::Identity() * 0.01);
  };
  restart();
  for ([[maybe_unused]] auto _ : state) {
    if (k == inputs.size()) {
      state.PauseTiming();
      restart();
      k = 1;
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(filter.step(inputs[k++]));
    if (aided && k % 10 == 0) benchmark::DoNotOptimize(filter.update_velocity(Eigen::Vector2d(0.01, -0.02), 0.01));
  }
}

ErrorFilterOptions with_rig_errors(bool on) {
  ErrorFilterOptions o;
  o.rig_errors = on;
  return o;
}

void BM_SingleOnInputs(benchmark::State& state) {
  ErrorFilter f{with_rig_errors(state.range(0) != 0)};
  step_through_minute(state, f);
}
BENCHMARK(BM_SingleOnInputs)->Arg(0)->Arg(1)->ArgName("rig")->Unit(benchmark::kMicrosecond);

// Arguments: M, linearisation (0 combined, 1 own), rig_errors (0, 1). The counter
// us_per_filter is the time per filter; compare it with BM_SingleOnInputs.
void BM_BankOnInputs(benchmark::State& state) {
  BankOptions bo;
  bo.size = static_cast<std::size_t>(state.range(0));
  bo.linearisation = state.range(1) == 0 ? BankLinearisation::kCombined : BankLinearisation::kOwn;
  GridBank bank(with_rig_errors(state.range(2) != 0), bo);
  step_through_minute(state, bank);
  // kIsRate | kInvert prints CPU time / value: with value = steps M 1e-6 that is us per filter.
  state.counters["us_per_filter"] = benchmark::Counter(1e-6 * static_cast<double>(state.iterations() * state.range(0)),
                                                       benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_BankOnInputs)
    ->ArgsProduct({{8, 16, 32}, {0, 1}, {0, 1}})
    ->ArgNames({"M", "own", "rig"})
    ->Unit(benchmark::kMicrosecond);

void BM_SingleOnInputsAided(benchmark::State& state) {
  ErrorFilter f{ErrorFilterOptions{}};
  step_through_minute(state, f, true);
}
BENCHMARK(BM_SingleOnInputsAided)->Unit(benchmark::kMicrosecond);

void BM_BankOnInputsAided(benchmark::State& state) {
  BankOptions bo;
  bo.size = static_cast<std::size_t>(state.range(0));
  GridBank bank(ErrorFilterOptions{}, bo);
  step_through_minute(state, bank, true);
}
BENCHMARK(BM_BankOnInputsAided)->Arg(16)->ArgName("M")->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace twinspin

BENCHMARK_MAIN();
