// The rig simulator: body motion + two tables + two IMUs with the errors of MODEL.md §4,
// producing the rows of *.samples.csv and *.truth.csv (DATA-FORMATS.md).
//
// Row k (k = 1 .. N) is at t_k = k / rate_hz. Sampling convention of DATA-FORMATS.md:
//  * gyro and accelerometer values are MEANS over (t_{k-1}, t_k]: the noise-free eq. (1)
//    readings are integrated over the interval with Gauss-Legendre quadrature (3 nodes per
//    sub-interval, SimOptions::quadrature_subintervals of them, split at the profile's
//    breakpoints), then white noise is added once per sample;
//  * the gyro bias is a Wiener process stepped once per sample; its contribution to the
//    row is the exact interval mean of that process given the two end values: the average
//    of the end values plus the Brownian-bridge term N(0, theta^2 dt / 12) per axis;
//  * with a time offset tau of IMU B (MODEL.md §11), IMU B's gyro and accelerometer
//    values are the same kind of means over its own interval (t_{k-1} + tau, t_k + tau],
//    integrated the same way (split at the breakpoints inside it); its bias walk, thermal
//    bias and noise stay per row (slow or white: shifting them changes nothing in law).
//    The body position (only in Earth rate, transport rate and gravity) is the cubic of
//    the row's interval, continued. A table-law change or stop between rows reaches
//    IMU B's shifted interval from the next row on;
//  * the gyro g-sensitivity G f (MODEL.md §11) is part of the integrand, with f the
//    accelerometer's noise-free specific force at the node;
//  * table ripple is part of the true table angle at every node (the quadrature takes
//    enough sub-intervals for it, sim_options.h); its rate term is integrated exactly
//    (the ripple's change over the interval);
//  * encoder values are POINT samples of the true table angle at t_k, plus systematic
//    error, white noise and quantisation;
//  * the truth row holds point values at t_k (attitude, table angles, biases, velocity).
#pragma once

#include <cstddef>
#include <memory>
#include <numbers>
#include <vector>

#include "fusion/synced_sample.h"
#include "sensors/sim/kinematics.h"
#include "sensors/sim/position_track.h"
#include "sensors/sim/sim_options.h"
#include "sensors/truth_types.h"

namespace twinspin::sim {

/// Debug side channel of one row: the exact quantities behind the readings, so tests can
/// check the readings against independently integrated truth.
struct TruthRates {
  double t_begin = 0.0;  // s, t_{k-1}
  double t_end = 0.0;    // s, t_k
  // Interval means over (t_{k-1}, t_k]:
  Vec3 omega_ib_b_mean = Vec3::Zero();  // rad/s, inertial body rate
  Vec3 f_ib_b_mean = Vec3::Zero();      // m/s^2, specific force, body axes
  Vec3 gyro_a_clean = Vec3::Zero();  // rad/s, noise-free reading of IMU A (eq. (1) incl. constant errors and bias mean)
  Vec3 gyro_b_clean = Vec3::Zero();
  Vec3 acc_a_clean = Vec3::Zero();  // m/s^2, noise-free accelerometer readings (incl. bias)
  Vec3 acc_b_clean = Vec3::Zero();
  Vec3 bias_a_mean = Vec3::Zero();  // rad/s, interval mean of eps_A
  Vec3 bias_b_mean = Vec3::Zero();
  double t_begin_b = 0.0;  // s, IMU B's interval (t_{k-1} + tau(t_{k-1}), t_k + tau(t_k)]
  double t_end_b = 0.0;
  // Point values at t_k:
  Vec3 omega_nb_b = Vec3::Zero();  // rad/s
  Vec3 omega_ib_b = Vec3::Zero();  // rad/s
  Vec3 f_ib_b = Vec3::Zero();      // m/s^2
  double phi_a_dot = 0.0;          // rad/s, table rates
  double phi_b_dot = 0.0;
  Position position;  // rad, rad, m
};

class RigSimulator {
 public:
  /// Validates the options (std::invalid_argument naming the field) and draws the errors.
  explicit RigSimulator(const SimOptions& options);
  ~RigSimulator();
  RigSimulator(const RigSimulator&) = delete;
  RigSimulator& operator=(const RigSimulator&) = delete;

  /// The next row; false (outputs untouched) after the last one.
  bool next(SyncedSample& s, TruthRow& truth);
  bool next(SyncedSample& s, TruthRow& truth, TruthRates& rates);

  /// The constant true errors (C_A, C_B in the filter's meaning, delta, accel biases, theta).
  [[nodiscard]] const TruthConstants& constants() const { return constants_; }
  [[nodiscard]] double rate_hz() const { return options_.rate_hz; }
  /// N, the number of rows of the run.
  [[nodiscard]] std::size_t sample_count() const { return n_; }
  /// Rows produced so far.
  [[nodiscard]] std::size_t samples_done() const { return k_; }
  [[nodiscard]] const SimOptions& options() const { return options_; }
  [[nodiscard]] const MotionProfile& profile() const { return *profile_; }
  /// The errors in effect (drawn, explicit, or zero with errors disabled).
  [[nodiscard]] const ImuErrors& imu_a_errors() const { return errors_a_; }
  [[nodiscard]] const ImuErrors& imu_b_errors() const { return errors_b_; }
  [[nodiscard]] double delta() const { return delta_; }
  /// The gyro g-sensitivity matrices in effect (zero when not simulated), rad/s per m/s^2.
  [[nodiscard]] const Mat3& g_sensitivity_a() const { return g_a_; }
  [[nodiscard]] const Mat3& g_sensitivity_b() const { return g_b_; }
  /// IMU B's time offset tau(t) at rig time t, s.
  [[nodiscard]] double time_offset_b(double t) const {
    return options_.time_offset_b + options_.time_offset_b_drift * t;
  }

  /// Stops both tables from the start of the next row on (they hold their angles), or
  /// starts them again (the laws continue from the angles where they stopped, so the
  /// angle is continuous and the rate steps). Rows already produced are unchanged.
  void set_tables_running(bool running);
  [[nodiscard]] bool tables_running() const { return tables_running_; }
  /// New table laws from the start of the next row on (a calibration run's constant rate,
  /// and back to the modulation): each table continues from its angle there (the new law
  /// is offset so the angle is continuous; its time starts at 0; the rate steps). While
  /// the tables are stopped the new laws start when they start again.
  void set_table_laws(const motor::ModulationLaw& a, const motor::ModulationLaw& b);

 private:
  struct Means;
  /// Which readings a quadrature accumulates: IMU A's (with the body means) and IMU B's.
  enum Parts : unsigned { kPartA = 1u, kPartB = 2u };
  void integrate_piece(double a, double b, unsigned parts, Means& acc) const;
  /// Over (a, b], split at the profile's breakpoints inside it.
  void integrate_interval(double a, double b, unsigned parts, Means& acc) const;
  /// The time at which the table laws are evaluated for rig time t (stopped time removed).
  [[nodiscard]] double law_time(double t) const;
  /// The table's true rate at rig time t (law and ripple), and the law's alone.
  [[nodiscard]] double table_rate(const motor::ModulationLaw& law, double t, double ripple_phase) const;
  [[nodiscard]] double law_rate(const motor::ModulationLaw& law, double t) const;
  /// The micro-step ripple of a table on `law` at law time tl, rad.
  [[nodiscard]] double ripple(const motor::ModulationLaw& law, double tl, double phase) const;
  /// The true table angles at rig time t.
  [[nodiscard]] double angle_a(double t) const {
    const double tl = law_time(t);
    return offset_a_ + law_a_.angle(tl) + ripple(law_a_, tl, kRipplePhaseA);
  }
  [[nodiscard]] double angle_b(double t) const {
    const double tl = law_time(t);
    return offset_b_ + law_b_.angle(tl) + ripple(law_b_, tl, kRipplePhaseB);
  }
  static constexpr double kRipplePhaseA = 0.0;
  static constexpr double kRipplePhaseB = 0.5 * std::numbers::pi;  // the motors are not in step

  SimOptions options_;
  std::unique_ptr<MotionProfile> profile_;
  ImuErrors errors_a_, errors_b_;
  double delta_ = 0.0;
  Mat3 m_a_ = Mat3::Identity(), m_b_ = Mat3::Identity();
  Mat3 g_a_ = Mat3::Zero(), g_b_ = Mat3::Zero();  // gyro g-sensitivity, rad/s per m/s^2
  bool g_on_ = false;                             // G in the integrand (off: the thesis' model exactly)
  bool shifted_b_ = false;                        // IMU B integrated over its own interval
  int pieces_ = 2;                                // quadrature sub-intervals per row
  TruthConstants constants_;

  NormalStream gyro_noise_a_, gyro_noise_b_, accel_noise_a_, accel_noise_b_;
  NormalStream bias_walk_a_, bias_walk_b_, encoder_a_, encoder_b_;
  Vec3 sigma_gyro_a_, sigma_gyro_b_, sigma_acc_a_, sigma_acc_b_;  // per sample at rate_hz
  double theta_ = 0.0, sigma_enc_ = 0.0, resolution_ = 0.0;
  std::vector<EncoderHarmonic> harmonics_a_, harmonics_b_;

  std::size_t n_ = 0, k_ = 0;
  std::vector<double> breakpoints_;
  PositionTrack position_;
  Vec3 v_prev_ = Vec3::Zero();                          // v_n at t_{k-1}
  Vec3 bias_a_ = Vec3::Zero(), bias_b_ = Vec3::Zero();  // eps at t_{k-1}
  bool tables_running_ = true;
  motor::ModulationLaw law_a_, law_b_;      // the laws in effect (options_.table_a/b until set_table_laws)
  double offset_a_ = 0.0, offset_b_ = 0.0;  // rad, added to the laws' angles (continuity at a change)
  double law_start_ = 0.0;                  // rig time at which the laws in effect started
  double stopped_total_ = 0.0;  // s of rig time the tables were stopped since law_start_, before the last restart
  double stopped_at_ = 0.0;     // rig time of the last stop
};

}  // namespace twinspin::sim
