// The dual-IMU estimator: the error filter of MODEL.md §5 plus the attitude of §6, fed
// one synchronised sample at a time. Pure math: the caller does the I/O.
//
// Timing. The filter needs smoothed readings that look half_window ahead (see
// reading_smoother.h), so it processes sample k - L when sample k arrives
// (L = half_window * rate). The attitude integrates the newest sample with the newest
// error estimates; the table angles at the newest sample are the filter's angles at
// k - L carried forward by the table rates of the samples since (MODEL.md §5 notes).
//
// Attitude variants (MODEL.md §6): ErrorFilterOptions::rate_source (rate_model.h).
// Initial attitude: pitch and roll from the mean specific force of both IMUs over the
// first level_duration seconds (the vehicle is still), heading given, corrected by what
// the Earth-rate updates of the alignment found (docs/filter.md). The filter's
// attitude-error states then track what the error estimates imply for the attitude
// integrated so far; after every filter step their estimate is removed from the attitude.
//
// Publish first. process() = integrate() + update(): integrate() places the sample and
// gives the attitude at it integrated with the corrections known so far (before this
// sample's filter step, lag samples behind), which is all a subscriber of the attitude
// needs; update() then runs the filter step and integrates the sample again with the
// corrections that step gives (the estimator's own state and process()'s output are the
// same whether integrate() ran or not).
#pragma once

#include <cstdint>
#include <optional>

#include "fusion/alignment.h"
#include "fusion/alignment_options.h"
#include "fusion/attitude.h"
#include "fusion/earth_rate_update.h"
#include "fusion/earth_rate_updater.h"
#include "fusion/encoder_harmonics.h"
#include "fusion/error_filter.h"
#include "fusion/error_prior.h"
#include "fusion/estimate.h"
#include "fusion/gnss_aiding.h"
#include "fusion/gnss_fix.h"
#include "fusion/gravity_update.h"
#include "fusion/gravity_updater.h"
#include "fusion/grid_bank.h"
#include "fusion/reading_smoother.h"
#include "fusion/stillness_detector.h"

namespace twinspin {

/// A gap in sample time: more than this many nominal sample intervals (the first
/// interval's) since the previous sample (samples lost before the estimator; jitter stays
/// well below it). Nothing is differenced across a gap (docs/filter.md).
inline constexpr double kGapIntervals = 2.5;
/// The largest 1-sigma per axis (rad) a gap adds to the attitude error: beyond it the
/// attitude is lost and a small-angle error means nothing more.
inline constexpr double kMaxGapAttitudeSigma = 1.0;

struct EstimatorOptions {
  ErrorFilterOptions filter;
  /// The grid bank over theta (MODEL.md §7); size 1 = the single EKF at filter.theta.
  BankOptions bank;
  AttitudeOptions attitude;
  /// Half width of the fit window for the readings inside F, s; 0 = raw readings in F.
  double smoothing_half_window = 0.25;
  /// Still period at the start averaged for levelling, s.
  double level_duration = 10.0;
  double latitude = 59.94 * kDeg;  // rad
  double height = 0.0;             // m
  double initial_heading = 0.0;    // rad
  /// 1-sigma of the initial attitude: tilt from levelling (accelerometer bias / g,
  /// Table 1: 0.05 m/s^2) and the given heading, rad.
  double level_tilt_sigma = 0.05 / 9.81;
  /// Alignment of the accelerometers while levelling (accel_bias_alignment.h, MODEL.md
  /// §8): with both tables turning, both IMUs' accelerometer biases and the tilt are
  /// fitted together; the biases are removed from the specific force afterwards. Falls
  /// back to the mean specific force when the fit is not possible (a table stopped).
  /// delta is not observable from still accelerometers: the fit takes the filters' delta
  /// and its sigma as a prior (1 deg at the first start: pitch sigma ~ 1 deg x |roll|).
  bool align_accelerometers = true;
  /// White noise of one accelerometer sample per axis at 100 Hz (Table 1), m/s^2.
  double accel_noise_100hz = 0.056;
  double initial_heading_sigma = 1.0 * kDeg;
  /// Encoder calibration tables (MODEL.md §9, encoder_calibration.h), applied to every raw
  /// reading before anything else sees it; empty = uncalibrated.
  EncoderCorrection encoder_a;
  EncoderCorrection encoder_b;
  /// Gyro bias temperature model (a calibration table, temperature_calibration.h): the
  /// readings lose k (T - temp_ref) before anything else sees them, rad/s/degC per axis
  /// (sensor axes); a sample without a temperature is used as it is.
  Vec3 gyro_temp_coeff_a = Vec3::Zero();
  Vec3 gyro_temp_coeff_b = Vec3::Zero();
  double temp_ref = 25.0;  // degC
  /// When the alignment ends (alignment_options.h).
  AlignmentOptions alignment;
  /// What an earlier run learnt (error_prior.h): the filters start from it instead of
  /// Table 1, and its accelerometer biases are used until an alignment fits new ones.
  std::optional<ErrorPrior> prior;
  /// The GNSS-aided mode (MODEL.md §8): gates and timeout (used when fixes are given).
  GnssOptions gnss;
  /// The tilt update from the accelerometers once the attitude runs (gravity_update.h).
  GravityUpdateOptions gravity;
  /// The Earth-rate update while the vehicle is still, in the alignment too (then against
  /// the levelled attitude and the given heading; earth_rate_update.h, docs/filter.md).
  EarthRateUpdateOptions earth_rate;
};

/// Counters for health and for the tools' reports.
struct EstimatorStats {
  std::uint64_t samples = 0;
  std::uint64_t invalid_samples = 0;  // a sample with an IMU flagged or non-finite
  // Gaps in sample time (samples lost before the estimator: more than kGapIntervals
  // nominal intervals since the previous sample) and the time they took out, s (each
  // gap's interval less the one nominal interval it would have had).
  std::uint64_t gaps = 0;
  double gap_time = 0.0;
  std::uint64_t filter_steps = 0;
  std::uint64_t pseudo_updates = 0;
  double nis_sum = 0.0;             // sum of the pseudo-measurement NIS
  std::uint64_t bank_outliers = 0;  // steps that were outliers in every filter of the bank
  std::uint64_t bank_resets = 0;    // bank resets after every filter's likelihood collapsed
  // GNSS fixes (add_gnss): given, used, rejected by the NIS gate, rejected by their
  // reported accuracy, and dropped (older than the filter's time when given, not finite,
  // or arrived before the attitude started).
  std::uint64_t gnss_fixes = 0;
  std::uint64_t gnss_used = 0;
  std::uint64_t gnss_rejected_gate = 0;
  std::uint64_t gnss_rejected_accuracy = 0;
  std::uint64_t gnss_dropped = 0;
  // The tilt updates (gravity_update.h): intervals used, ignored (not level enough or
  // turning too fast), rejected (acceleration), and used in a recovery.
  std::uint64_t gravity_used = 0;
  std::uint64_t gravity_skipped = 0;
  std::uint64_t gravity_rejected = 0;
  std::uint64_t gravity_recovered = 0;
  // The Earth-rate updates (earth_rate_update.h): scalar updates used and gated out.
  std::uint64_t earth_rate_used = 0;
  std::uint64_t earth_rate_rejected = 0;
};

/// The GNSS-aided mode's state for tools and health.
struct GnssStatus {
  bool aided = false;
  double last_fix_t = 0.0;                                        // s, the last accepted fix
  Eigen::Vector2d last_innovation = Eigen::Vector2d::Zero();      // m/s (E, N) of the last fix tested
  double last_nis = 0.0;                                          // of the last fix tested
  Eigen::Vector2d velocity_correction = Eigen::Vector2d::Zero();  // m/s, last removed from the velocity
  Eigen::Vector2d sigma_velocity = Eigen::Vector2d::Zero();       // m/s, 1-sigma of dV (0 when not aided)
  Eigen::Vector2d accel_bias = Eigen::Vector2d::Zero();           // m/s^2, specific-force bias along x_b, y_b
  Eigen::Vector2d sigma_accel_bias = Eigen::Vector2d::Zero();     // m/s^2 (0 when not aided)
};

class TwinEstimator {
 public:
  explicit TwinEstimator(const EstimatorOptions& options = {});

  /// Feeds one sample (strictly increasing t) and puts the estimate at sample.t into
  /// `out`. During the levelling period `out` has mode alignment and the attitude
  /// levelled from the accelerometers so far. Returns false only for a sample that
  /// cannot be placed (time not increasing; counted as invalid, nothing else changes).
  bool process(const SyncedSample& sample, Estimate& out);
  /// process() in two halves (the header's "Publish first"). integrate(): places the
  /// sample as process() does and puts into `early` its attitude integrated with the
  /// current corrections (while levelling: levelled from the samples before it); false
  /// when it cannot be placed (as process()). update(): the rest of process() for the
  /// sample integrate() placed, `out` as process() gives it; false (nothing done) when
  /// integrate() placed no sample since the last update(). (A sample placed without its
  /// update() gets it when the next is placed: no filter step is skipped.)
  bool integrate(const SyncedSample& sample, AttitudeEstimate& early);
  bool update(Estimate& out);
  /// Gives a GNSS fix (MODEL.md §8, eq. (7)); fixes come in time order, each before the
  /// first sample after it. It is buffered and used when the error filter's time (lag
  /// samples behind the newest) reaches fix.t. Returns false when it is dropped at once
  /// (not finite, or older than the filter's time).
  bool add_gnss(const GnssFix& fix);
  [[nodiscard]] GnssStatus gnss_status() const;
  /// Ends the GNSS-aided mode now (the caller stops giving fixes): the buffered fixes are
  /// discarded and the velocity states marginalised as on a timeout (no jump).
  void end_gnss();

  /// Ends the alignment now (MODEL.md §8, "or on command"), refused with the reason while
  /// the vehicle moves, before the stillness is known, or when not aligning.
  AlignmentVerdict finish_alignment();
  /// Starts a new alignment keeping everything the filters have learnt (only the attitude
  /// is levelled again): with the given heading (rad) and its sigma, or, without one, the
  /// current heading and its sigma. Refused (false) while the vehicle moves.
  bool realign(std::optional<double> heading, double heading_sigma);
  /// A heading for the alignment from another source (rad; a magnetometer, a command),
  /// used when the alignment ends; false (ignored) when not aligning.
  bool set_heading(double heading, double heading_sigma);
  /// A magnetometer reading for the alignment's heading (magnetometer_heading.h): body
  /// field m_b (any unit), declination (rad, east positive), the heading's 1-sigma (rad);
  /// levelled with the pitch and roll so far. false (ignored) when not aligning or the
  /// field has no horizontal part.
  bool magnetometer(const Vec3& m_b, double declination, double heading_sigma);
  /// New encoder correction tables from now on (a calibration run, MODEL.md §9); the
  /// filters' table angles move with the readings' change so nothing jumps.
  void set_encoder_corrections(const EncoderCorrection& a, const EncoderCorrection& b);
  /// Is the vehicle still (every mode; over AlignmentOptions::still's window)?
  [[nodiscard]] const Stillness& stillness() const { return stillness_; }
  /// The body rate against the navigation frame at the last sample, rad/s in body axes:
  /// the corrected gyro body rate less the Earth rate (the transport rate is left out:
  /// below 1e-5 rad/s at vehicle speeds). Unlike a difference of attitudes it holds no
  /// steps from the filters' corrections.
  [[nodiscard]] Vec3 omega_nb_b() const;
  /// The last sample's corrected absolute body rate omega_ib_b (rad/s, body axes: the two
  /// IMUs' rates with the estimated errors removed, MODEL.md §5) and specific force
  /// (m/s^2, body axes: the mean of the valid IMUs' accelerometers, MODEL.md §4).
  [[nodiscard]] const Vec3& omega_ib_b() const { return omega_ib_b_; }
  [[nodiscard]] const Vec3& f_ib_b() const { return f_ib_b_; }
  /// Where the alignment stands.
  [[nodiscard]] AlignmentProgress alignment() const;
  /// What the filters have learnt so far, as a prior for a later run.
  [[nodiscard]] ErrorPrior learned() const;

  /// The error filters: the grid bank (a single filter when options().bank.size == 1).
  [[nodiscard]] const GridBank& bank() const { return bank_; }
  /// Runs the bank's filters through runner (GridBank::set_runner; nullptr: this thread).
  void set_bank_runner(RangeRunner* runner) { bank_.set_runner(runner); }
  [[nodiscard]] EstimatorStats stats() const;
  [[nodiscard]] const EstimatorOptions& options() const { return options_; }
  /// The last step's report of the error filter (the bank's filter of largest weight).
  [[nodiscard]] const StepReport& last_report() const { return last_report_; }
  /// The accelerometer alignment at the end of levelling (ok = its biases are applied).
  [[nodiscard]] const AccelAlignment& accel_alignment() const { return align_.fit(); }
  /// Lag of the error filter behind the newest sample, samples.
  [[nodiscard]] std::size_t lag() const { return lag_; }

 private:
  /// The first half of process(): checks, gaps, the window and the head angles.
  bool place(const SyncedSample& sample);
  /// The newest sample's attitude with the corrections as they stand (integrate()).
  [[nodiscard]] AttitudeEstimate preview() const;
  /// The interval's table angles and rates, body rate and specific force of the newest
  /// sample s with the head angles and corrections as they stand.
  struct SampleRates {
    Eigen::Vector2d phi_mid = Eigen::Vector2d::Zero();   // rad, at the interval's middle
    Eigen::Vector2d phi_rate = Eigen::Vector2d::Zero();  // rad/s
    double dt_own = 0.0;                                 // s, the interval the readings cover
    bool rated = false;                                  // the body rate is the sample's own
    Vec3 omega_ib_b = Vec3::Zero();
    Vec3 f_ib_b = Vec3::Zero();
  };
  [[nodiscard]] SampleRates sample_rates(const SyncedSample& s) const;
  /// Fills a's attitude, Euler angles and sigmas for a.mode from the integrated q_b_n.
  void attitude_output(const Quat& q_b_n, AttitudeEstimate& a) const;
  [[nodiscard]] Vec3 omega_nb_b(const Vec3& omega_ib_b, const Quat& q_b_n) const;
  /// The error filter's step at the window's centre (lag samples behind the newest): the
  /// bank's predict with the gyro-difference update (one step: their noise is shared,
  /// error_filter.h), then the updates of the filter's time — GNSS, Earth rate, gravity —
  /// and the attitude correction.
  void run_filter();
  /// The step's input for the window's sample `center` (readings, encoders, attitude).
  [[nodiscard]] FilterInput filter_input(std::size_t center) const;
  /// What the filters now know of the attitude error goes into the attitude.
  void correct_attitude();
  /// The Earth-rate update while aligning (docs/filter.md, "Earth rate while still"): the
  /// psi states then are the error of the alignment's attitude at the step's sample.
  void align_earth_rate(const FilterInput& in, std::size_t center);
  /// A gap before sample s of dt s: the attitude coasts over it, the windows restart.
  void begin_gap(const SyncedSample& s, double dt);
  void coast_attitude(double dt);
  /// The rate sigma (rad/s) a gap assumes for the stillness verdict st (docs/filter.md).
  [[nodiscard]] double gap_rate_sigma(const Stillness& verdict) const;
  void advance_head(const SyncedSample& s, double dt);
  /// f_ib_b: the sample's specific force in the body frame (body_specific_force).
  Vec3 body_rate(const SyncedSample& s, const Eigen::Vector2d& phi_mid, const Eigen::Vector2d& phi_rate,
                 const Vec3& f_ib_b) const;
  /// The alignment ends: the attitude and the filters' psi states start from it.
  void start_attitude();
  /// The filters' delta and its sigma, the accelerometer alignment's prior.
  [[nodiscard]] DeltaPrior delta_prior() const;
  void update_stillness(const SyncedSample& s, const Vec3& omega_ib_b, const Vec3& f_ib_b,
                        const Eigen::Vector2d& phi_rate, double dt);
  // The GNSS section (MODEL.md §8): the buffered fixes the filter's time t_c (the window's
  // sample `center`) has reached, one fix, the start and end of the aided mode, and a
  // shift of the integrated velocity (head and the trace from `center` on).
  void use_gnss(double t_c, std::size_t center);
  void use_fix(const GnssFix& fix, std::size_t center);
  void start_aiding(const Eigen::Vector2d& z, double R, std::size_t center);
  void stop_aiding();
  void shift_velocity(const Eigen::Vector2d& dv, std::size_t center);
  void velocity_input(FilterInput& in, std::size_t center) const;
  /// 1-sigma of the Euler angles from the psi covariance, at heading h (rad).
  Euler attitude_sigma(double h) const;

  // What the attitude integrated at each sample of the window (for the psi states).
  struct AttitudeTrace {
    bool active = false;   // integrated from both IMUs
    bool one_imu = false;  // integrated from one (the other's rows missing)
    Mat3 C_b_n = Mat3::Identity();
    Vec3 omega = Vec3::Zero();
    Vec3 f_n = Vec3::Zero();  // specific force in n, m/s^2, and the velocity after the sample
    Vec3 v_n = Vec3::Zero();
    // While aligning (C_b_n then the levelled attitude): its tilt variance, rad^2 (0: not
    // levelled, no Earth-rate update at this sample).
    double levelled_tilt_variance = 0.0;
  };
  Vec3 body_specific_force(const SyncedSample& s, const Eigen::Vector2d& phi) const;
  /// The attitude's step over the newest sample s (MODEL.md §6) once the alignment has
  /// ended, its specific force summed for the tilt update; what it integrated.
  AttitudeTrace integrate_attitude(const SyncedSample& s, const SampleRates& r);

  // The sample place() took, for update().
  struct Placed {
    bool pending = false;  // placed, update() not yet run
    bool have_prev = false;
    bool gap = false;       // a gap before it (begin_gap)
    bool interval = false;  // an interval to integrate and difference
    double dt = 0.0;        // s, since the previous sample
  };

  EstimatorOptions options_;
  Placed placed_;
  GridBank bank_;
  SampleWindow window_;
  RingBuffer<Eigen::Vector2d, kMaxSmoothingWindow> increments_;  // head table-angle increments
  RingBuffer<AttitudeTrace, kMaxSmoothingWindow> trace_;         // aligned with window_
  std::size_t lag_ = 0;
  bool filter_started_ = false;
  bool nominal_dt_known_ = false;
  double nominal_dt_ = 0.0;      // s, the first interval
  bool filter_restart_ = false;  // after a gap: the next filter step restarts the angles
  double filter_t_ = 0.0;        // s, the time of the last filter step
  // The gaps' attitude assumption (coast_attitude): the rate sigma used, whether the
  // vehicle was taken for still, and the sum of the squared gap lengths (s^2) the next
  // full stillness window has yet to confirm.
  double gap_sigma_rate_ = 0.0;
  bool gap_still_ = false;
  double gap_t2_ = 0.0;
  bool head_from_encoders_ = false;  // the newest sample lacks a gyro row
  Eigen::Vector2d head_phi_ = Eigen::Vector2d::Zero();
  Vec3 last_omega_ = Vec3::Zero();
  Vec3 omega_ib_b_ = Vec3::Zero();  // the last sample's body rate, every mode
  Vec3 f_ib_b_ = Vec3::Zero();      // the last sample's specific force, body axes
  AttitudeIntegrator attitude_;
  Alignment align_;
  // The psi states are the error of the alignment's attitude: started by its first
  // Earth-rate update (until it ends or restarts), when the used-update count was this.
  bool align_psi_ = false;
  std::uint64_t align_psi_used_ = 0;
  StillnessDetector still_;
  Stillness stillness_;
  double gravity_;  // m/s^2, normal gravity at the site
  GravityUpdater gravity_update_;
  EarthRateUpdater earth_rate_update_;
  StepReport last_report_;
  EstimatorStats stats_;
  RingBuffer<GnssFix, 32> gnss_pending_;  // fixes the filter's time has not reached
  GnssStatus gnss_;
  // Autonomous: the last fix's measurement z, which the next one must confirm to start
  // the aiding (one outlier must not set the velocity).
  bool gnss_candidate_ = false;
  Eigen::Vector2d gnss_candidate_z_ = Eigen::Vector2d::Zero();
  double gnss_candidate_R_ = 0.0;
};

}  // namespace twinspin
