// The fusion thread: takes samples off the queue into the FusionCore, publishes its
// outputs and Health on the data domain, and answers Commands and takes GNSS fixes on the
// command domain (each command through the CommandGuard: rate limit, repeated ids).
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <spdlog/logger.h>

#include "common/worker_pool.h"
#include "daemon/bus/domains.h"
#include "daemon/command_guard.h"
#include "daemon/encoder_watch.h"
#include "daemon/fusion_core.h"
#include "daemon/gpsd_client.h"
#include "daemon/heartbeat.h"
#include "daemon/sensor_thread.h"

namespace twinspin::daemon {

class MotorThread;

/// The data writers: the core's Outputs on DDS.
class DdsOutputs final : public Outputs {
 public:
  DdsOutputs(const bus::DataDomain& d, const PublishConfig& publish, std::shared_ptr<spdlog::logger> log);
  void attitude(const twinspin_bus_Attitude& a) override { attitude_.write(a); }
  void estimates(const twinspin_bus_ErrorEstimates& e) override { estimates_.write(e); }
  void sample(const twinspin_bus_SyncedSample& s) override { samples_.write(s); }
  void gnss(const twinspin_bus_GnssSample& g) override { fixes_.write(g); }
  /// The ROS 2 Imu: header.stamp on CLOCK_REALTIME (the sample's monotonic stamp moved by
  /// the clocks' offset now), as ROS time is.
  void imu(const bus::ImuOutput& m) override;
  /// Health, and from it the ROS 2 /diagnostics (publish.ros.diagnostics).
  void health(const twinspin_bus_Health& h);
  void note(bool warning, const std::string& text) override {
    warning ? log_->warn("{}", text) : log_->info("{}", text);
  }
  /// "topic: shm|udp" for every writer (logged at start-up, checked by tests).
  [[nodiscard]] std::string transports() const;
  /// Readers matched by the data writers, summed over the topics.
  [[nodiscard]] std::uint32_t readers() const;

 private:
  bus::Writer<twinspin_bus_Attitude> attitude_;
  bus::Writer<twinspin_bus_ErrorEstimates> estimates_;
  bus::Writer<twinspin_bus_Health> health_;
  bus::Writer<twinspin_bus_SyncedSample> samples_;
  bus::Writer<twinspin_bus_GnssSample> fixes_;
  std::optional<bus::Writer<sensor_msgs_msg_dds__Imu_>> ros_imu_;                          // publish.ros.enabled
  std::optional<bus::Writer<diagnostic_msgs_msg_dds__DiagnosticArray_>> ros_diagnostics_;  // and .diagnostics
  bus::RosDiagnostics diagnostics_;
  std::string frame_id_;
  std::shared_ptr<spdlog::logger> log_;
};

struct FusionThreadDeps {
  const DaemonConfig& config;
  const EstimatorOptions& estimator;  // config.estimator with the persisted prior (learned_state.h)
  PriorStatus prior;                  // what happened to the prior (Health)
  StateSaver* saver;                  // nullptr: persistence off
  const bus::DataDomain& data;
  const bus::CommandDomain& commands;
  SampleQueue& queue;
  Wakeup& wakeup;
  SensorBackend& sensors;
  MotorThread& motor;
  GpsdClient* gpsd;  // gnss.source: gpsd; else nullptr
  std::shared_ptr<spdlog::logger> log;
};

/// The fusion thread; also the sensor thread's EarlyPublisher: a sample read while the
/// fusion thread has nothing queued and is not working is integrated and its attitude
/// published in the sensor thread (the core is locked by whichever thread uses it).
class FusionThread final : public EarlyPublisher {
 public:
  explicit FusionThread(const FusionThreadDeps& deps);
  ~FusionThread() override;
  FusionThread(const FusionThread&) = delete;
  FusionThread& operator=(const FusionThread&) = delete;

  void start();
  /// Processes what is left in the queue, publishes a last Health, ends the thread; logs how
  /// many samples were published from the sensor thread.
  void stop();
  [[nodiscard]] const Heartbeat& heartbeat() const { return beat_; }
  /// True once the filter has processed a sample.
  [[nodiscard]] bool running() const { return running_.load(); }
  /// True when the thread ended on an error (logged).
  [[nodiscard]] bool failed() const { return failed_.load(); }
  /// The current mode (any thread).
  [[nodiscard]] Mode mode() const { return mode_.load(); }
  [[nodiscard]] const DdsOutputs& outputs() const { return outputs_; }
  [[nodiscard]] bool command_reader_shm() const { return command_reader_.shared_memory(); }
  [[nodiscard]] bool reply_writer_shm() const { return reply_writer_.shared_memory(); }
  [[nodiscard]] bool gnss_reader_shm() const { return gnss_reader_.shared_memory(); }
  /// The sensor thread: FusionCore::publish_first for `item` when the queue is empty (every
  /// sample before it has had its finish_sample) and the core is free; never waits.
  bool publish_first(StampedSample& item) override;

 private:
  void run();
  std::size_t drain(std::size_t max_items);
  void handle_commands();
  /// The fixes of gnss.source (bus or gpsd; the simulator's come with the samples).
  void take_fixes();
  void fill_gnss_source(twinspin_bus_GnssHealth& g) const;
  void reply(std::uint64_t request_id, const std::string& client, bool accepted, const std::string& reason);
  void publish_health();
  /// Offers a snapshot to the saver when save_interval_s of sample time have passed.
  void maybe_save();

  FusionThreadDeps deps_;
  DdsOutputs outputs_;
  WorkerPool bank_pool_;  // threads.bank: the grid bank's filters (outlives core_)
  FusionCore core_;
  // Held while the core is used: by the fusion thread for a loop's work, by the sensor
  // thread (try_lock only) for a sample's publish_first.
  std::mutex core_mutex_;
  std::atomic<std::uint64_t> published_first_{0};
  bus::Reader<twinspin_bus_Command> command_reader_;
  bus::Writer<twinspin_bus_CommandReply> reply_writer_;
  bus::Reader<twinspin_bus_GnssFix> gnss_reader_;
  CommandGuard guard_;
  std::atomic<bool> stop_{false}, running_{false}, failed_{false};
  std::atomic<Mode> mode_{Mode::kAlignment};
  Heartbeat beat_;
  std::int64_t start_ns_ = 0, last_health_ns_ = 0;
  double last_cpu_s_ = 0.0;
  EncoderWatch encoder_a_, encoder_b_;
  std::uint64_t seq_health_ = 0, commands_ = 0, refused_ = 0, health_write_errors_ = 0;
  double last_offer_t_ = 0.0;  // sample time of the last snapshot offered to the saver
  std::thread thread_;
};

}  // namespace twinspin::daemon
