#include "daemon/learned_state.h"

#include <chrono>
#include <filesystem>

#include <fmt/format.h>

#include "twinspin.h"  // PRIOR_* codes

namespace twinspin::daemon {

namespace {

std::string table_text(const std::vector<EncoderHarmonic>& hs) {
  std::string out;
  for (const EncoderHarmonic& h : hs) out += fmt::format("[{} {:.17g} {:.17g}]", h.k, h.a, h.b);
  return out;
}

std::uint8_t prior_code(LoadFailure f) {
  switch (f) {
    case LoadFailure::kNone: return twinspin_bus_PRIOR_LOADED;
    case LoadFailure::kNoFile: return twinspin_bus_PRIOR_NO_FILE;
    case LoadFailure::kCorrupt: return twinspin_bus_PRIOR_CORRUPT;
    case LoadFailure::kOtherFormat: return twinspin_bus_PRIOR_OTHER_FORMAT;
    case LoadFailure::kForeignRig: return twinspin_bus_PRIOR_FOREIGN_RIG;
    case LoadFailure::kTooOld: return twinspin_bus_PRIOR_TOO_OLD;
  }
  return twinspin_bus_PRIOR_CORRUPT;
}

/// The theta a prior ages with at least: the configured nominal (Table 1), so a prior
/// that knows nothing of theta still ages.
double theta_floor(const EstimatorOptions& o) { return o.filter.theta; }

/// How far in the future a saved state may be stamped before the clock counts as having
/// gone back, s (an NTP correction of less than this is not a clock that went back).
constexpr double kClockSlack_s = 60.0;

}  // namespace

double unix_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string rig_id(const DaemonConfig& c) {
  if (!c.state.rig_id.empty()) return c.state.rig_id;
  std::string what;
  const char* kind = "rig";
  if (c.sensors == SensorBackendKind::kSim) {
    const sim::SimOptions& s = c.sim.options;
    kind = "sim";
    what = fmt::format("seed {} errors {} encoders a {} b {}", s.seed, s.errors_enabled,
                       table_text(s.encoder_harmonics_a), table_text(s.encoder_harmonics_b));
    // The real-rig errors make another rig (only when set: the ids of runs without them stay).
    if (s.gyro_g_sensitivity_sigma != 0.0 || s.time_offset_b != 0.0 || s.time_offset_b_drift != 0.0 ||
        s.table_ripple_amplitude != 0.0) {
      what += fmt::format(" rig g {} tau {} drift {} ripple {} {}", s.gyro_g_sensitivity_sigma, s.time_offset_b,
                          s.time_offset_b_drift, s.table_ripple_amplitude, s.table_ripple_frequency);
    }
  } else if (c.sensors == SensorBackendKind::kReplay) {
    kind = "replay";
    what = std::filesystem::absolute(c.replay.file).lexically_normal().string();
  }
  return fmt::format("{}-{:016x}", kind, fnv1a64(what));
}

std::string state_path(const StateConfig& s, const char* state_directory_env, std::string& why) {
  why.clear();
  if (!s.enabled) {
    why = "state.enabled is false";
    return "";
  }
  if (!s.file.empty()) return s.file;
  if (state_directory_env != nullptr && *state_directory_env != '\0') {
    // systemd may list several directories separated by ':'; the first is ours.
    const std::string dirs(state_directory_env);
    return (std::filesystem::path(dirs.substr(0, dirs.find(':'))) / "learned.yaml").string();
  }
  std::error_code ec;
  if (std::filesystem::is_directory("/var/lib/twinspin", ec)) return "/var/lib/twinspin/learned.yaml";
  why = "no state directory (STATE_DIRECTORY unset, /var/lib/twinspin missing; set state.file)";
  return "";
}

EstimatorOptions startup_options(const DaemonConfig& c, const std::string& path, double now_unix_s,
                                 PriorStatus& status) {
  EstimatorOptions o = c.estimator;
  status = PriorStatus{};
  status.path = path;
  if (path.empty()) {
    status.code = twinspin_bus_PRIOR_OFF;
    status.text = "persistence off";
    return o;
  }
  const LoadResult r = load_state(path, rig_id(c), now_unix_s, c.state.max_age_s);
  if (!r.state) {
    status.code = prior_code(r.failure);
    status.text = r.failure == LoadFailure::kNoFile ? fmt::format("no state file {} (first start)", path) : r.reason;
    return o;
  }
  const LearnedState& s = *r.state;
  if (now_unix_s - s.saved_unix_s < -kClockSlack_s) {
    status.code = twinspin_bus_PRIOR_FROM_FUTURE;
    status.text = fmt::format("{}: saved {:.0f} s in the future: the clock went back, the prior's age is unknown", path,
                              s.saved_unix_s - now_unix_s);
    return o;
  }
  status.age_s = std::max(0.0, now_unix_s - s.saved_unix_s);
  const ErrorPrior old = aged(s.prior, status.age_s, theta_floor(o));
  const char* why = "";
  std::optional<EncoderCorrection> enc_a, enc_b;
  for (const auto* table : {&s.encoder_a, &s.encoder_b}) {
    if (!harmonics_in_range(*table, &why)) {
      status.code = twinspin_bus_PRIOR_UNUSABLE;
      status.text = fmt::format("{}: encoder table {}: {}", path, table == &s.encoder_a ? 'a' : 'b', why);
      return o;
    }
  }
  try {
    if (!s.encoder_a.empty()) enc_a = EncoderCorrection(s.encoder_a);
    if (!s.encoder_b.empty()) enc_b = EncoderCorrection(s.encoder_b);
  } catch (const std::invalid_argument& e) {
    status.code = twinspin_bus_PRIOR_UNUSABLE;
    status.text = fmt::format("{}: encoder table: {}", path, e.what());
    return o;
  }
  if (!usable(old, &why)) {
    status.code = twinspin_bus_PRIOR_UNUSABLE;
    status.text = fmt::format("{}: {}", path, why);
    return o;
  }
  o.prior = old;
  if (enc_a) o.encoder_a = *enc_a;
  if (enc_b) o.encoder_b = *enc_b;
  status.code = twinspin_bus_PRIOR_LOADED;
  status.text = fmt::format("loaded from {} (saved {:.0f} s ago{})", path, status.age_s,
                            enc_a || enc_b ? "; its encoder tables replace the config's" : "");
  if (s.gyro_temp_coeff_a != o.gyro_temp_coeff_a || s.gyro_temp_coeff_b != o.gyro_temp_coeff_b) {
    status.text +=
        "; note: the config's gyro temperature coefficients differ from the saved ones (the bias prior "
        "assumed the saved ones)";
  }
  return o;
}

LearnedState to_learned_state(const LearnedSnapshot& s, const std::string& rig, double now_unix_s) {
  LearnedState l;
  l.rig_id = rig;
  l.saved_unix_s = now_unix_s;
  l.prior = s.prior;
  l.prior.P = 0.5 * (s.prior.P + s.prior.P.transpose());
  l.encoder_a = s.encoder_a.harmonics();
  l.encoder_b = s.encoder_b.harmonics();
  l.gyro_temp_coeff_a = s.gyro_temp_coeff_a;
  l.gyro_temp_coeff_b = s.gyro_temp_coeff_b;
  return l;
}

StateSaver::StateSaver(std::string path, std::string rig, std::shared_ptr<spdlog::logger> log)
    : path_(std::move(path)), rig_(std::move(rig)), log_(std::move(log)) {
  thread_ = std::thread([this] { run(); });
}

StateSaver::~StateSaver() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

bool StateSaver::offer(const LearnedSnapshot& s) {
  const std::unique_lock lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return false;
  pending_ = s;
  have_pending_ = true;
  ++requested_;
  wake_.notify_one();
  return true;
}

bool StateSaver::save_now(const LearnedSnapshot& s) {
  std::unique_lock lock(mutex_);
  pending_ = s;
  have_pending_ = true;
  const std::uint64_t ticket = ++requested_;
  const std::uint64_t failures_before = failures_.load();
  wake_.notify_one();
  written_.wait(lock, [&] { return done_ >= ticket || stop_; });
  return done_ >= ticket && failures_.load() == failures_before;
}

bool StateSaver::write(const LearnedSnapshot& s) {
  const auto t0 = std::chrono::steady_clock::now();
  try {
    save_state(path_, to_learned_state(s, rig_, unix_now_s()));
  } catch (const std::exception& e) {
    ++failures_;
    log_->warn("{}", e.what());
    return false;
  }
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  last_duration_s_.store(took);
  last_t_.store(s.t);
  ++saves_;
  log_->info("saved to {} in {:.2f} ms (t {:.1f} s)", path_, 1e3 * took, s.t);
  return true;
}

void StateSaver::run() {
  std::unique_lock lock(mutex_);
  while (true) {
    wake_.wait(lock, [&] { return have_pending_ || stop_; });
    if (!have_pending_ && stop_) return;
    const LearnedSnapshot s = pending_;  // a copy: the fusion thread may offer the next meanwhile
    const std::uint64_t ticket = requested_;
    have_pending_ = false;
    lock.unlock();
    write(s);
    lock.lock();
    done_ = ticket;
    written_.notify_all();
  }
}

}  // namespace twinspin::daemon
