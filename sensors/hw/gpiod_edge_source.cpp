#include "sensors/hw/gpiod_edge_source.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include <fmt/format.h>
#include <gpiod.h>
#include <gpiod.hpp>
#include <poll.h>
#include <sys/epoll.h>
#include <unistd.h>

namespace twinspin::hw {

struct GpiodEdgeSource::Impl {
  gpiod::chip chip;
  std::vector<gpiod::line> lines;
  std::string chip_name;
  int epoll_fd = -1;
  // Events read from the fds but not yet handed out (out was smaller than what was read).
  std::array<EdgeEvent, kMaxLines * kKernelBuffer> pending{};
  std::size_t pending_size = 0;
  std::size_t pending_pos = 0;
};

GpiodEdgeSource::GpiodEdgeSource(const std::string& chip, const std::vector<unsigned>& offsets,
                                 const std::string& consumer, bool active_low)
    : impl_(std::make_unique<Impl>()) {
  if (offsets.empty() || offsets.size() > kMaxLines) {
    throw std::runtime_error(
        fmt::format("gpio {}: 1 to {} lines per edge source, got {}", chip, kMaxLines, offsets.size()));
  }
  impl_->chip_name = chip;
  try {
    impl_->chip.open(chip, gpiod::chip::OPEN_LOOKUP);
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("gpio chip '{}': cannot open: {}", chip, e.what()));
  }
  impl_->epoll_fd = epoll_create1(EPOLL_CLOEXEC);
  if (impl_->epoll_fd < 0) throw std::runtime_error(fmt::format("epoll_create1: {}", std::strerror(errno)));
  gpiod::line_request req;
  req.consumer = consumer;
  req.request_type = gpiod::line_request::EVENT_BOTH_EDGES;
  if (active_low) req.flags = gpiod::line_request::FLAG_ACTIVE_LOW;
  for (std::size_t i = 0; i < offsets.size(); ++i) {
    try {
      gpiod::line line = impl_->chip.get_line(offsets[i]);
      line.request(req);
      epoll_event ev{};
      ev.events = EPOLLIN | EPOLLPRI;
      ev.data.u32 = static_cast<std::uint32_t>(i);
      if (epoll_ctl(impl_->epoll_fd, EPOLL_CTL_ADD, line.event_get_fd(), &ev) < 0)
        throw std::runtime_error(std::string("epoll_ctl: ") + std::strerror(errno));
      impl_->lines.push_back(line);
    } catch (const std::exception& e) {
      ::close(impl_->epoll_fd);
      throw std::runtime_error(
          fmt::format("gpio {} line {}: cannot request both edges: {}", chip, offsets[i], e.what()));
    }
  }
}

GpiodEdgeSource::~GpiodEdgeSource() {
  if (impl_ && impl_->epoll_fd >= 0) ::close(impl_->epoll_fd);
  for (auto& l : impl_->lines) l.release();
}

namespace {

// Reads line i's events while it has some (the v1 event fd blocks when empty: poll first).
void drain_line(GpiodEdgeSource::Impl& m, std::size_t i) {
  const int fd = m.lines[i].event_get_fd();
  std::array<gpiod_line_event, GpiodEdgeSource::kKernelBuffer> buf{};
  while (m.pending_size + buf.size() <= m.pending.size()) {
    pollfd p{fd, POLLIN | POLLPRI, 0};
    if (poll(&p, 1, 0) <= 0) return;
    const int got = gpiod_line_event_read_fd_multiple(fd, buf.data(), static_cast<unsigned>(buf.size()));
    if (got <= 0) return;
    for (int k = 0; k < got; ++k) {
      EdgeEvent& e = m.pending[m.pending_size++];
      e.t_ns = static_cast<std::int64_t>(buf[k].ts.tv_sec) * 1000000000LL + buf[k].ts.tv_nsec;
      e.line = static_cast<std::uint8_t>(i);
      e.level = buf[k].event_type == GPIOD_LINE_EVENT_RISING_EDGE;
    }
    if (static_cast<std::size_t>(got) < buf.size()) return;
  }
}

}  // namespace

std::size_t GpiodEdgeSource::read(std::span<EdgeEvent> out, std::chrono::nanoseconds timeout) {
  Impl& m = *impl_;
  if (m.pending_pos == m.pending_size) {
    m.pending_pos = m.pending_size = 0;
    std::array<epoll_event, kMaxLines> ready{};
    const int ms = static_cast<int>(std::chrono::ceil<std::chrono::milliseconds>(timeout).count());
    const int n = epoll_wait(m.epoll_fd, ready.data(), static_cast<int>(ready.size()), std::max(ms, 0));
    if (n <= 0) return 0;  // timeout or EINTR
    // Drain every line that has events, not only those epoll named: the merge needs them all.
    for (std::size_t i = 0; i < m.lines.size(); ++i) drain_line(m, i);
    std::stable_sort(m.pending.begin(), m.pending.begin() + static_cast<std::ptrdiff_t>(m.pending_size),
                     [](const EdgeEvent& a, const EdgeEvent& b) { return a.t_ns < b.t_ns; });
  }
  const std::size_t n = std::min(out.size(), m.pending_size - m.pending_pos);
  std::copy_n(m.pending.begin() + static_cast<std::ptrdiff_t>(m.pending_pos), n, out.begin());
  m.pending_pos += n;
  return n;
}

LineLevels GpiodEdgeSource::levels() {
  LineLevels l;
  for (std::size_t i = 0; i < impl_->lines.size(); ++i)
    if (impl_->lines[i].get_value() != 0) l.bits |= static_cast<std::uint8_t>(1U << i);
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  l.t_ns = static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
  return l;
}

}  // namespace twinspin::hw
