// The transport layer without a daemon: the RouDi probe tells a live RouDi from no
// socket and from a stale socket file; the shipped Cyclone XML files for other
// subscribers say what the daemon's own domain configuration says; a domain built from
// that XML works (UDP), and shared_memory: on without RouDi fails at once with a reason
// instead of blocking.
#include <chrono>
#include <regex>
#include <thread>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "daemon/bus/domains.h"
#include "tests/support/eventually.h"
#include "tests/support/tool_runner.h"

using namespace twinspin;

namespace {

std::string normalised(std::string xml) {
  xml = std::regex_replace(xml, std::regex("<!--[^]*?-->"), "");
  xml = std::regex_replace(xml, std::regex(R"(>\s+<)"), "><");
  return std::regex_replace(xml, std::regex(R"(^\s+|\s+$)"), "");
}

}  // namespace

TEST(Transport, ShippedXmlMatchesTheDaemonsDomainConfiguration) {
  const bus::TransportOptions defaults;
  EXPECT_EQ(normalised(twinspin::testing::slurp(fmt::format("{}/config/cyclonedds-udp.xml", TWINSPIN_SOURCE_DIR))),
            bus::domain_xml(defaults, false));
  EXPECT_EQ(normalised(twinspin::testing::slurp(fmt::format("{}/config/cyclonedds-shm.xml", TWINSPIN_SOURCE_DIR))),
            bus::domain_xml(defaults, true));
}

TEST(Transport, RoudiProbeTellsALiveSocketFromAStaleFile) {
  const std::string p = fmt::format("/tmp/twinspin_probe_{}", getpid());
  EXPECT_FALSE(bus::roudi_running(p));  // nothing there
  const int fd = socket(AF_UNIX, SOCK_DGRAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", p.c_str());
  // NOLINTNEXTLINE(cppcoreguidelines-pro-type-reinterpret-cast): the sockets API takes sockaddr*
  ASSERT_EQ(bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
  EXPECT_TRUE(bus::roudi_running(p));  // bound: alive
  close(fd);
  EXPECT_FALSE(bus::roudi_running(p));  // the file is left behind, nobody listens
  unlink(p.c_str());
}

TEST(Transport, SharedMemoryOnWithoutRoudiFailsAtOnceAndAutoFallsBackToUdp) {
  if (bus::roudi_running()) GTEST_SKIP() << "a RouDi runs on this machine";
  bus::TransportOptions o;
  o.shared_memory = bus::SharedMemory::kOn;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    bus::decide_transport(o);
    ADD_FAILURE() << "no error";
  } catch (const bus::DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("RouDi is not running"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  o.shared_memory = bus::SharedMemory::kAuto;
  const bus::TransportDecision d = bus::decide_transport(o);
  EXPECT_FALSE(d.shared_memory);
  EXPECT_NE(d.warning.find("UDP"), std::string::npos);
}

TEST(Transport, WriterAndReaderMatchOverUdpAndErrorsNameTheTopic) {
  bus::BusOptions o;
  o.domain_id = 200 + static_cast<int>(getpid() % 20);
  o.command_domain_id = o.domain_id + 1;
  o.topic_prefix = fmt::format("u{}/", getpid());
  const bus::DataDomain data(o, false);
  bus::Writer<twinspin_bus_Health> w(data.participant(), data.health, bus::kStreamQos);
  bus::Reader<twinspin_bus_Health> r(data.participant(), data.health, bus::kStreamQos);
  EXPECT_FALSE(w.shared_memory());
  twinspin_bus_Health h{};
  h.seq = 7;
  w.write(h);
  std::uint64_t got = 0;
  twinspin::testing::eventually(30.0, [&] {
    r.take([&](const twinspin_bus_Health& m) { got = m.seq; });
    return got != 0;
  });
  EXPECT_EQ(got, 7u);
  // An invalid topic name: the error names the call, the topic and the type.
  try {
    bus::Topic bad(data.participant(), twinspin_bus_Attitude_desc, o.topic_prefix + "bad name*");
    ADD_FAILURE() << "no error";
  } catch (const bus::DdsError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  fmt::format("dds_create_topic '{}bad name*' (twinspin::bus::Attitude): ", o.topic_prefix)),
              std::string::npos)
        << e.what();
  }
}
