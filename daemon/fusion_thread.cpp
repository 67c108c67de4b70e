#include "daemon/fusion_thread.h"

#include <chrono>

#include <fmt/format.h>
#include <sys/resource.h>

#include "daemon/bus/printable.h"
#include "daemon/command_dispatch.h"
#include "daemon/motor_thread.h"

namespace twinspin::daemon {

namespace {

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

const char* transport(bool shm) { return shm ? "shm" : "udp"; }

// Per loop: a flood of commands or fixes waits in the readers (KEEP_LAST, the oldest goes)
// instead of holding the samples back.
constexpr std::size_t kMaxCommandsPerLoop = 16;
constexpr std::size_t kMaxFixesPerLoop = 32;

}  // namespace

DdsOutputs::DdsOutputs(const bus::DataDomain& d, const PublishConfig& publish, std::shared_ptr<spdlog::logger> log)
    : attitude_(d.participant(), d.attitude, bus::kStreamQos),
      estimates_(d.participant(), d.estimates, bus::kStreamQos),
      health_(d.participant(), d.health, bus::kStreamQos),
      samples_(d.participant(), d.samples, bus::kRecordedStreamQos),
      fixes_(d.participant(), d.fixes, bus::kRecordedStreamQos),
      frame_id_(publish.ros.frame_id),
      log_(std::move(log)) {
  // ROS 2's default QoS: reliable, volatile, KEEP_LAST 10.
  if (publish.ros.enabled) ros_imu_.emplace(d.participant(), d.ros_imu, bus::QosSpec{true, 10});
  if (publish.ros.enabled && publish.ros.diagnostics)
    ros_diagnostics_.emplace(d.participant(), d.ros_diagnostics, bus::QosSpec{true, 10});
}

void DdsOutputs::health(const twinspin_bus_Health& h) {
  health_.write(h);
  if (ros_diagnostics_) ros_diagnostics_->write(diagnostics_.from(h, h.stamp_ns + realtime_offset_ns()));
}

void DdsOutputs::imu(const bus::ImuOutput& m) {
  if (!ros_imu_) return;
  const sensor_msgs_msg_dds__Imu_ msg = bus::to_ros_imu(m, m.stamp_ns + realtime_offset_ns(), frame_id_);
  ros_imu_->write(msg);
}

std::string DdsOutputs::transports() const {
  std::string out =
      fmt::format("{}: {}, {}: {}, {}: {}, {}: {}, {}: {}", attitude_.topic_name(),
                  transport(attitude_.shared_memory()), estimates_.topic_name(), transport(estimates_.shared_memory()),
                  health_.topic_name(), transport(health_.shared_memory()), samples_.topic_name(),
                  transport(samples_.shared_memory()), fixes_.topic_name(), transport(fixes_.shared_memory()));
  if (ros_imu_) out += fmt::format(", {}: {}", ros_imu_->topic_name(), transport(ros_imu_->shared_memory()));
  if (ros_diagnostics_) {
    out += fmt::format(", {}: {}", ros_diagnostics_->topic_name(), transport(ros_diagnostics_->shared_memory()));
  }
  return out;
}

std::uint32_t DdsOutputs::readers() const {
  return attitude_.matched() + estimates_.matched() + health_.matched() + samples_.matched() + fixes_.matched();
}

FusionThread::FusionThread(const FusionThreadDeps& deps)
    : deps_(deps),
      outputs_(deps.data, deps.config.publish, deps.log),
      bank_pool_(std::min(deps.config.bank_threads, deps.estimator.bank.size)),
      core_(deps.estimator, deps.config.publish, mode_options(deps.config), calibration_options(deps.config), outputs_,
            deps.config.motor == MotorBackendKind::kNone || deps.config.sensors == SensorBackendKind::kReplay
                ? nullptr
                : static_cast<TableLaws*>(&deps.motor)),
      command_reader_(deps.commands.participant(), deps.commands.command(), bus::kCommandQos),
      reply_writer_(deps.commands.participant(), deps.commands.reply(), bus::kCommandQos),
      gnss_reader_(deps.commands.participant(), deps.commands.gnss(), bus::kStreamQos),
      guard_(deps.config.commands) {
  core_.set_bank_runner(&bank_pool_);
  core_.set_gnss_limits(deps.config.gnss_input);
  core_.set_gnss_source(static_cast<std::uint8_t>(gnss_source_code(deps.config.gnss.source)));
  core_.set_time_scale(deps.config.sensors == SensorBackendKind::kSim      ? deps.config.sim.time_scale
                       : deps.config.sensors == SensorBackendKind::kReplay ? deps.config.replay.time_scale
                                                                           : 1.0);
}

FusionThread::~FusionThread() { stop(); }

void FusionThread::start() {
  start_ns_ = monotonic_ns();
  last_health_ns_ = start_ns_;
  last_cpu_s_ = cpu_seconds();
  thread_ = std::thread([this] { run(); });
}

void FusionThread::stop() {
  if (!thread_.joinable()) return;
  stop_.store(true);
  deps_.wakeup.release();
  thread_.join();
  const std::lock_guard lock(core_mutex_);
  while (drain(1024) > 0) {
  }
  deps_.log->info("publish first: {} of {} samples integrated and published in the sensor thread",
                  published_first_.load(), core_.samples());
  // Shutdown saves last: what the filter learnt up to the last sample.
  if (deps_.saver != nullptr && core_.filter_steps() > 0) {
    const auto t0 = std::chrono::steady_clock::now();
    if (deps_.saver->save_now(core_.snapshot())) {
      deps_.log->info("state: saved at shutdown to {} ({:.1f} ms)", deps_.saver->path(),
                      1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    } else {
      deps_.log->error("state: NOT saved at shutdown (see above)");
    }
  }
  publish_health();
}

void FusionThread::maybe_save() {
  if (deps_.saver == nullptr || core_.filter_steps() == 0) return;
  if (core_.last_t() - last_offer_t_ < deps_.config.state.save_interval_s) return;
  // The snapshot is taken here (fixed size); serialising and writing happen in the saver's thread.
  if (deps_.saver->offer(core_.snapshot())) last_offer_t_ = core_.last_t();
}

std::size_t FusionThread::drain(std::size_t max_items) {
  StampedSample item;
  std::size_t n = 0;
  while (n < max_items && deps_.queue.pop(item)) {
    if (!item.published_first) item.placed = core_.publish_first(item.sample, item.stamp_ns, item.seq);
    core_.finish_sample(item.sample, item.stamp_ns, item.placed);
    // The simulator's receiver, on the sample time.
    if (item.has_gnss && deps_.config.gnss.source == GnssSourceKind::kSim) core_.gnss(item.gnss);
    ++n;
  }
  if (n > 0) {
    running_.store(true);
    mode_.store(core_.mode());
  }
  return n;
}

void FusionThread::run() {
  const auto health_period_ns = static_cast<std::int64_t>(1e9 / deps_.config.publish.health_hz);
  while (!stop_.load(std::memory_order_relaxed)) {
    beat_.beat();
    deps_.wakeup.wait_for(std::chrono::milliseconds(20));
    const std::lock_guard lock(core_mutex_);
    try {
      // Bounded batches, so commands are answered promptly on a virtual clock too.
      drain(256);
      maybe_save();
      handle_commands();
      take_fixes();
      if (monotonic_ns() - last_health_ns_ >= health_period_ns) publish_health();
    } catch (const bus::DdsError& e) {
      deps_.log->error("{}", e.what());  // one message lost; the bus stays up
    } catch (const std::exception& e) {
      deps_.log->error("fusion failed: {}", e.what());
      failed_.store(true);
      return;
    }
  }
}

bool FusionThread::publish_first(StampedSample& item) {
  // Only the sensor thread queues samples: an empty queue stays empty until it pushes this
  // one, and the fusion thread takes a sample and finishes it under the lock.
  if (deps_.queue.size() != 0 || failed_.load(std::memory_order_relaxed)) return false;
  const std::unique_lock lock(core_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return false;
  item.placed = core_.publish_first(item.sample, item.stamp_ns, item.seq);
  published_first_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

void FusionThread::take_fixes() {
  switch (deps_.config.gnss.source) {
    case GnssSourceKind::kBus:
      gnss_reader_.take_some(
          [&](const twinspin_bus_GnssFix& f, const dds_sample_info_t&) { core_.gnss_fix(f, monotonic_ns()); },
          kMaxFixesPerLoop);
      break;
    case GnssSourceKind::kGpsd:
      // The same checks as a bus fix (gnss_intake.h): its stamp is on CLOCK_MONOTONIC too.
      if (deps_.gpsd != nullptr)
        deps_.gpsd->take([&](const twinspin_bus_GnssFix& f) { core_.gnss_fix(f, monotonic_ns()); });
      break;
    case GnssSourceKind::kSim:
    case GnssSourceKind::kNone: break;
  }
}

void FusionThread::fill_gnss_source(twinspin_bus_GnssHealth& g) const {
  g.source = gnss_source_code(deps_.config.gnss.source);
  if (deps_.gpsd != nullptr) {
    const GpsdStatus s = deps_.gpsd->status();
    g.fix_mode = s.fix_mode;
    g.satellites_used = s.satellites_used;
    g.satellites_visible = s.satellites_visible;
    g.connected = s.connected;
    g.connects = s.connects;
    g.connect_failures = s.connect_failures;
    g.reports = s.reports;
    g.unusable = s.unusable;
    g.read_errors = s.read_errors;
    g.receive_time = s.receive_time;
    return;
  }
  // The simulator and the bus carry no receiver status: a 3D fix while valid fixes come.
  const GnssCounters& c = core_.gnss_counters();
  g.fix_mode = !c.any                                                     ? twinspin_bus_GNSS_FIX_NOT_SEEN
               : core_.last_t() - c.last_t <= deps_.config.gnss_timeout_s ? twinspin_bus_GNSS_FIX_3D
                                                                          : twinspin_bus_GNSS_FIX_NONE;
}

void FusionThread::handle_commands() {
  command_reader_.take_some(
      [&](const twinspin_bus_Command& c, const dds_sample_info_t& info) {
        ++commands_;
        const CommandOutcome o = dispatch_command(c, info.publication_handle, monotonic_ns(), guard_, core_);
        const std::string& client = o.intake.client;
        const std::string& name = o.intake.request.name;
        switch (o.verdict) {
          case CommandGuard::Verdict::kDropped: ++refused_; return;
          case CommandGuard::Verdict::kRateLimited:
            ++refused_;
            deps_.log->warn("command #{} from {}: {}", c.request_id, bus::printable(client, 64), o.reason);
            break;
          case CommandGuard::Verdict::kRepeat: break;
          case CommandGuard::Verdict::kRun:
            if (!o.accepted) ++refused_;
            mode_.store(core_.mode());
            (o.accepted ? deps_.log->info("command {} #{} from {}: accepted: {}", bus::printable(name, 64),
                                          c.request_id, bus::printable(client, 64), o.reason)
                        : deps_.log->warn("command '{}' #{} from {}: refused: {}", bus::printable(name, 64),
                                          c.request_id, bus::printable(client, 64), o.reason));
            break;
        }
        reply(c.request_id, client, o.accepted, o.reason);
      },
      kMaxCommandsPerLoop);
}

void FusionThread::reply(std::uint64_t request_id, const std::string& client, bool accepted,
                         const std::string& reason) {
  twinspin_bus_CommandReply reply{};
  reply.request_id = request_id;
  // The C type has char* fields; dds_write only reads them.
  reply.client = const_cast<char*>(client.c_str());  // NOLINT(cppcoreguidelines-pro-type-const-cast)
  reply.accepted = accepted;
  reply.reason = const_cast<char*>(reason.c_str());  // NOLINT(cppcoreguidelines-pro-type-const-cast)
  reply.mode = bus::to_bus(core_.mode());
  reply_writer_.write(reply);
}

void FusionThread::publish_health() {
  const std::int64_t now = monotonic_ns();
  const double cpu = cpu_seconds();
  const double wall = static_cast<double>(now - last_health_ns_) * 1e-9;
  twinspin_bus_Health h{};
  h.t = core_.last_t();
  h.stamp_ns = now;
  h.seq = seq_health_++;
  const SensorCounters sc = deps_.sensors.counters();
  auto imu = [&](twinspin_bus_ImuHealth& out, char which, std::uint64_t overflows, std::uint64_t bus_errors,
                 std::uint64_t lost_events) {
    const ImuView v = core_.imu(which);
    out.state = v.state;
    out.samples = v.samples;
    out.invalid = v.invalid;
    out.fifo_overflows = overflows;
    out.bus_errors = bus_errors;
    out.lost_events = lost_events;
  };
  imu(h.imu_a, 'a', sc.fifo_overflows_a, sc.bus_errors_a, sc.lost_events_a);
  imu(h.imu_b, 'b', sc.fifo_overflows_b, sc.bus_errors_b, sc.lost_events_b);
  const bool have = core_.samples() > 0;
  h.encoder_a = {encoder_a_.state(have, sc.lost_counts_a, h.t), core_.samples(), sc.lost_counts_a};
  h.encoder_b = {encoder_b_.state(have, sc.lost_counts_b, h.t), core_.samples(), sc.lost_counts_b};
  h.motor = deps_.motor.health();
  h.backend = deps_.sensors.kind();
  h.realtime = deps_.sensors.realtime();
  h.sample_queue.fill = static_cast<std::uint32_t>(deps_.queue.size());
  h.sample_queue.capacity = static_cast<std::uint32_t>(deps_.queue.capacity());
  h.sample_queue.drops = deps_.queue.drops();
  h.filter_steps = core_.filter_steps();
  h.pseudo_updates = core_.pseudo_updates();
  h.filter_nis = core_.mean_nis();
  h.mode = bus::to_bus(core_.mode());
  h.uptime_s = static_cast<double>(now - start_ns_) * 1e-9;
  h.cpu_load = wall > 0 ? (cpu - last_cpu_s_) / wall : 0.0;
  h.write_errors = core_.output_errors() + health_write_errors_;
  h.commands = commands_;
  h.commands_refused = refused_;
  h.commands_repeated = guard_.repeats();
  h.commands_rate_limited = guard_.rate_limited();
  core_.fill_health(h);
  fill_gnss_source(h.gnss);
  h.state.prior = deps_.prior.code;
  h.state.prior_age_s = deps_.prior.age_s;
  if (deps_.saver != nullptr) {
    h.state.saves = deps_.saver->saves();
    h.state.save_failures = deps_.saver->failures();
    h.state.last_save_duration_s = deps_.saver->last_duration_s();
    h.state.last_save_t = deps_.saver->last_t();
  }
  try {
    outputs_.health(h);
  } catch (const bus::DdsError& e) {
    if (health_write_errors_++ % 1000 == 0) deps_.log->error("Health not published: {}", e.what());
  }
  last_health_ns_ = now;
  last_cpu_s_ = cpu;
}

}  // namespace twinspin::daemon
