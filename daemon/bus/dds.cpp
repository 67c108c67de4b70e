#include "daemon/bus/dds.h"

#include <fmt/format.h>

namespace twinspin::bus {

dds_return_t check(dds_return_t rc, std::string_view what) {
  if (rc < 0) throw DdsError(fmt::format("{}: {}", what, dds_strretcode(-rc)));
  return rc;
}

namespace {

// A QoS object for the duration of one create call.
class Qos {
 public:
  explicit Qos(QosSpec spec) : qos_(dds_create_qos()) {
    if (qos_ == nullptr) throw DdsError("dds_create_qos: out of memory");
    dds_qset_reliability(qos_, spec.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, DDS_MSECS(100));
    dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, spec.depth);
    dds_qset_durability(qos_, spec.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  }
  ~Qos() { dds_delete_qos(qos_); }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  [[nodiscard]] const dds_qos_t* get() const { return qos_; }

 private:
  dds_qos_t* qos_;
};

}  // namespace

Domain::Domain(dds_domainid_t id, const std::string& xml)
    : id_(id), entity_(dds_create_domain(id, xml.c_str()), fmt::format("dds_create_domain({})", id)) {}

Participant::Participant(const Domain& domain)
    : entity_(dds_create_participant(domain.id(), nullptr, nullptr),
              fmt::format("dds_create_participant on domain {}", domain.id())) {}

Topic::Topic(const Participant& p, const dds_topic_descriptor_t& type, std::string name)
    : name_(std::move(name)),
      entity_(dds_create_topic(p.get(), &type, name_.c_str(), nullptr, nullptr),
              fmt::format("dds_create_topic '{}' ({})", name_, type.m_typename)) {}

WriterBase::WriterBase(const Participant& p, const Topic& topic, QosSpec qos)
    : topic_(topic.name()),
      entity_(dds_create_writer(p.get(), topic.get(), Qos(qos).get(), nullptr),
              fmt::format("dds_create_writer on topic '{}'", topic.name())) {}

void WriterBase::write_raw(const void* sample) { check(dds_write(entity_.get(), sample), "dds_write on " + topic_); }

std::uint32_t WriterBase::matched() const {
  dds_publication_matched_status_t st{};
  check(dds_get_publication_matched_status(entity_.get(), &st), "dds_get_publication_matched_status on " + topic_);
  return st.current_count;
}

ReaderBase::ReaderBase(const Participant& p, const Topic& topic, QosSpec qos)
    : topic_(topic.name()),
      entity_(dds_create_reader(p.get(), topic.get(), Qos(qos).get(), nullptr),
              fmt::format("dds_create_reader on topic '{}'", topic.name())) {}

std::uint32_t ReaderBase::matched() const {
  dds_subscription_matched_status_t st{};
  check(dds_get_subscription_matched_status(entity_.get(), &st), "dds_get_subscription_matched_status on " + topic_);
  return st.current_count;
}

WaitSet::WaitSet(const Participant& p)
    : waitset_(dds_create_waitset(p.get()), "dds_create_waitset"),
      guard_(dds_create_guardcondition(p.get()), "dds_create_guardcondition") {
  check(dds_waitset_attach(waitset_.get(), guard_.get(), 0), "dds_waitset_attach(guard condition)");
}

void WaitSet::attach(const ReaderBase& reader) {
  Entity cond(dds_create_readcondition(reader.get(), DDS_ANY_STATE),
              "dds_create_readcondition on " + reader.topic_name());
  check(dds_waitset_attach(waitset_.get(), cond.get(), reader.get()), "dds_waitset_attach on " + reader.topic_name());
  conditions_.push_back(std::move(cond));
}

void WaitSet::trigger() { check(dds_set_guardcondition(guard_.get(), true), "dds_set_guardcondition"); }

bool WaitSet::wait(dds_duration_t timeout_ns) {
  const dds_return_t n = check(dds_waitset_wait(waitset_.get(), nullptr, 0, timeout_ns), "dds_waitset_wait");
  bool guard = false;
  check(dds_read_guardcondition(guard_.get(), &guard), "dds_read_guardcondition");
  if (guard) check(dds_set_guardcondition(guard_.get(), false), "dds_set_guardcondition");
  return n > 0;
}

}  // namespace twinspin::bus
