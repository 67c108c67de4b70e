// A thin RAII layer over the Cyclone DDS C API (Debian ships no C++ binding). Every
// return code is checked; a failure throws DdsError saying which entity or topic failed
// and Cyclone's reason. QoS objects are made, used and deleted in one place (QosSpec).
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <dds/dds.h>
#include <dds/ddsc/dds_loan_api.h>  // dds_is_shared_memory_available (not in dds.h)

namespace twinspin::bus {

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws DdsError("<what>: <Cyclone's reason>") when rc < 0; returns rc otherwise.
dds_return_t check(dds_return_t rc, std::string_view what);

/// Owns one entity handle; dds_delete on destruction (deleting a parent deletes its
/// children, so a child whose parent went first is deleted silently).
class Entity {
 public:
  Entity() = default;
  Entity(dds_entity_t handle, std::string_view what) : handle_(check(handle, what)) {}
  ~Entity() { reset(); }
  Entity(Entity&& o) noexcept : handle_(std::exchange(o.handle_, 0)) {}
  Entity& operator=(Entity&& o) noexcept {
    if (this != &o) {
      reset();
      handle_ = std::exchange(o.handle_, 0);
    }
    return *this;
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;

  [[nodiscard]] dds_entity_t get() const { return handle_; }
  void reset() {
    if (handle_ > 0) dds_delete(handle_);
    handle_ = 0;
  }

 private:
  dds_entity_t handle_ = 0;
};

/// The QoS of every reader and writer of the bus: KEEP_LAST `depth`, reliable or best
/// effort, VOLATILE or TRANSIENT_LOCAL (a reader that matches late still gets the writer's
/// last `depth` samples). Shared memory needs KEEP_LAST and VOLATILE; see cyclonedds.md.
struct QosSpec {
  bool reliable = true;
  std::int32_t depth = 1;
  bool transient_local = false;
};

/// A domain created with an explicit XML configuration (instead of CYCLONEDDS_URI).
class Domain {
 public:
  Domain(dds_domainid_t id, const std::string& xml);
  [[nodiscard]] dds_domainid_t id() const { return id_; }

 private:
  dds_domainid_t id_;
  Entity entity_;
};

class Participant {
 public:
  explicit Participant(const Domain& domain);
  [[nodiscard]] dds_entity_t get() const { return entity_.get(); }

 private:
  Entity entity_;
};

class Topic {
 public:
  Topic(const Participant& p, const dds_topic_descriptor_t& type, std::string name);
  [[nodiscard]] dds_entity_t get() const { return entity_.get(); }
  [[nodiscard]] const std::string& name() const { return name_; }

 private:
  std::string name_;
  Entity entity_;
};

/// Untyped halves of Writer<T> and Reader<T>.
class WriterBase {
 public:
  WriterBase(const Participant& p, const Topic& topic, QosSpec qos);
  void write_raw(const void* sample);
  /// True when this writer publishes over iceoryx shared memory.
  [[nodiscard]] bool shared_memory() const { return dds_is_shared_memory_available(entity_.get()); }
  /// Readers currently matched.
  [[nodiscard]] std::uint32_t matched() const;
  [[nodiscard]] const std::string& topic_name() const { return topic_; }
  [[nodiscard]] dds_entity_t get() const { return entity_.get(); }

 private:
  std::string topic_;
  Entity entity_;
};

class ReaderBase {
 public:
  ReaderBase(const Participant& p, const Topic& topic, QosSpec qos);
  [[nodiscard]] bool shared_memory() const { return dds_is_shared_memory_available(entity_.get()); }
  [[nodiscard]] std::uint32_t matched() const;
  [[nodiscard]] const std::string& topic_name() const { return topic_; }
  [[nodiscard]] dds_entity_t get() const { return entity_.get(); }

 protected:
  static constexpr std::size_t kBatch = 16;
  /// Takes up to `batch` (<= kBatch) loaned samples; calls fn(const void*, const
  /// dds_sample_info_t&) for each valid one; returns how many samples were taken.
  template <class F>
  std::size_t take_raw(F&& fn, std::size_t batch = kBatch) {
    void* buf[kBatch] = {};
    dds_sample_info_t info[kBatch];
    batch = batch < kBatch ? batch : kBatch;
    const dds_return_t n =
        check(dds_take(entity_.get(), buf, info, batch, static_cast<std::uint32_t>(batch)), "dds_take on " + topic_);
    std::size_t valid = 0;
    for (dds_return_t i = 0; i < n; ++i) {
      if (!info[i].valid_data) continue;
      fn(static_cast<const void*>(buf[i]), info[i]);
      ++valid;
    }
    if (n > 0) check(dds_return_loan(entity_.get(), buf, n), "dds_return_loan on " + topic_);
    return valid;
  }

 private:
  std::string topic_;
  Entity entity_;
};

template <class T>
class Writer : public WriterBase {
 public:
  using WriterBase::WriterBase;
  void write(const T& sample) { write_raw(&sample); }
};

template <class T>
class Reader : public ReaderBase {
 public:
  using ReaderBase::ReaderBase;
  /// Calls fn(const T&) for every sample waiting (in batches); returns how many.
  template <class F>
  std::size_t take(F&& fn) {
    std::size_t total = 0, got = 0;
    do {
      got = take_raw([&](const void* p, const dds_sample_info_t&) { fn(*static_cast<const T*>(p)); });
      total += got;
    } while (got > 0);
    return total;
  }
  /// Calls fn(const T&, const dds_sample_info_t&) for at most `max` samples waiting (the
  /// rest stay for the next call: a flood cannot hold the caller); returns how many.
  template <class F>
  std::size_t take_some(F&& fn, std::size_t max) {
    std::size_t total = 0, got = 0;
    do {
      got = take_raw([&](const void* p, const dds_sample_info_t& i) { fn(*static_cast<const T*>(p), i); }, max - total);
      total += got;
    } while (got > 0 && total < max);
    return total;
  }
};

/// A waitset on readers' data plus a guard condition that another thread (or the
/// signal-handling code) triggers to wake the waiter.
class WaitSet {
 public:
  explicit WaitSet(const Participant& p);
  void attach(const ReaderBase& reader);
  /// Wakes wait() from any thread.
  void trigger();
  /// Waits up to timeout_ns; true when something (data or the guard) triggered.
  bool wait(dds_duration_t timeout_ns);

 private:
  Entity waitset_;
  Entity guard_;
  std::vector<Entity> conditions_;
};

}  // namespace twinspin::bus
