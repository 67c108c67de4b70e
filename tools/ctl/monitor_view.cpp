#include "tools/ctl/monitor_view.h"

#include <string_view>

#include <fmt/format.h>

#include "daemon/bus/messages.h"
#include "fusion/state_layout.h"
#include "fusion/units.h"

namespace twinspin::ctl {
namespace {

enum class Tone { kPlain, kGood, kWarn, kBad };

/// text in the tone's colour (ANSI SGR 32 green, 33 yellow, 31 red; bold for bad).
std::string paint(std::string_view text, Tone tone) {
  switch (tone) {
    case Tone::kGood: return fmt::format("\033[32m{}\033[0m", text);
    case Tone::kWarn: return fmt::format("\033[33m{}\033[0m", text);
    case Tone::kBad: return fmt::format("\033[1;31m{}\033[0m", text);
    default: return std::string(text);
  }
}

Tone device_tone(std::uint8_t state) {
  switch (state) {
    case twinspin_bus_DEVICE_OK: return Tone::kGood;
    case twinspin_bus_DEVICE_DEGRADED: return Tone::kWarn;
    default: return Tone::kBad;
  }
}

Tone mode_tone(std::uint8_t mode) { return mode == twinspin_bus_MODE_ALIGNMENT ? Tone::kWarn : Tone::kGood; }

Tone bank_tone(std::uint8_t status) {
  switch (status) {
    case twinspin_bus_BANK_CONVERGING: return Tone::kWarn;
    case twinspin_bus_BANK_RESET: return Tone::kBad;
    default: return Tone::kGood;
  }
}

/// "not aided", "requested" or "aided", and how it should look.
std::pair<std::string_view, Tone> gnss_state(const twinspin_bus_GnssHealth& g) {
  if (g.aided) return {"aided", Tone::kGood};
  if (g.requested) return {"requested, not aided", Tone::kWarn};
  return {"not aided", Tone::kPlain};
}

/// One device per entry of Health: name and state.
struct Device {
  std::string_view name;
  std::uint8_t state;
};

std::array<Device, 5> devices(const twinspin_bus_Health& h) {
  return {{{"imu_a", h.imu_a.state},
           {"imu_b", h.imu_b.state},
           {"enc_a", h.encoder_a.state},
           {"enc_b", h.encoder_b.state},
           {"motor", h.motor.state}}};
}

std::string bias_text(const twinspin_bus_ErrorEstimates& e, int first, std::string_view sep) {
  return fmt::format("[{:7.2f} {:7.2f} {:7.2f}] {} [{:5.2f} {:5.2f} {:5.2f}] deg/h", e.x[first] / kDph,
                     e.x[first + 1] / kDph, e.x[first + 2] / kDph, sep, e.sigma[first] / kDph,
                     e.sigma[first + 1] / kDph, e.sigma[first + 2] / kDph);
}

std::string attitude_fields(const twinspin_bus_Attitude& a, std::string_view pm) {
  return fmt::format("heading {:8.3f} {} {:.3f}  pitch {:7.3f} {} {:.3f}  roll {:7.3f} {} {:.3f} deg",
                     a.euler_rad[0] / kDeg, pm, a.sigma_euler_rad[0] / kDeg, a.euler_rad[1] / kDeg, pm,
                     a.sigma_euler_rad[1] / kDeg, a.euler_rad[2] / kDeg, pm, a.sigma_euler_rad[2] / kDeg);
}

std::string theta_fields(const twinspin_bus_ErrorEstimates& e, std::string_view pm) {
  return fmt::format("{:.3e} {} {:.1e} deg/s^2/rtHz", e.theta / kDeg, pm, e.sigma_theta / kDeg);
}

/// A screen line: the text, then "erase to the end of the line" and a newline.
void line(std::string& out, std::string_view label, std::string_view text) {
  out += fmt::format("{:<10} {}\033[K\n", label, text);
}

}  // namespace

std::string monitor_screen(const MonitorHeader& head, const Latest& l) {
  std::string out = "\033[H";
  const double t = l.health ? l.health->t : l.attitude ? l.attitude->t : 0.0;
  out += fmt::format("twinspind  data domain {}  prefix {}  t {:.3f} s{}   (Ctrl-C ends)\033[K\n", head.domain_id,
                     head.topic_prefix, t, l.health ? fmt::format("  up {:.0f} s", l.health->uptime_s) : "");
  const std::string none = paint("(nothing received yet)", Tone::kWarn);
  if (l.attitude) {
    const std::uint8_t mode = l.attitude->mode;
    std::string m = paint(bus::mode_text(mode), mode_tone(mode));
    if (l.estimates) {
      m += fmt::format("   bank {} ({} filter{})",
                       paint(bus::bank_text(l.estimates->bank_status), bank_tone(l.estimates->bank_status)),
                       l.estimates->bank_size, l.estimates->bank_size == 1 ? "" : "s");
    }
    line(out, "mode", m);
    line(out, "attitude", attitude_fields(*l.attitude, "±"));
  } else {
    line(out, "mode", none);
    line(out, "attitude", none);
  }
  if (l.health) {
    const twinspin_bus_Health& h = *l.health;
    std::string flags;
    for (const Device& d : devices(h))
      flags += fmt::format("{} {}  ", d.name, paint(bus::device_text(d.state), device_tone(d.state)));
    flags += fmt::format(
        "queue {}/{} ({} dropped)", h.sample_queue.fill, h.sample_queue.capacity,
        paint(fmt::format("{}", h.sample_queue.drops), h.sample_queue.drops > 0 ? Tone::kWarn : Tone::kGood));
    flags += fmt::format("  write errors {}",
                         paint(fmt::format("{}", h.write_errors), h.write_errors > 0 ? Tone::kBad : Tone::kGood));
    line(out, "health", flags);
    line(out, "filter",
         fmt::format("steps {}  NIS {:.3f} (expected 1)  cpu {:.1f} %  commands {} ({} refused)", h.filter_steps,
                     h.filter_nis, 100.0 * h.cpu_load, h.commands, h.commands_refused));
    const twinspin_bus_AlignmentHealth& a = h.alignment;
    line(out, "alignment",
         a.aligning
             ? paint(fmt::format("aligning, waiting for {} ({:.1f} s of still data)",
                                 a.waiting_for == twinspin_bus_ALIGN_READY ? std::string_view("`mode autonomous`")
                                                                           : bus::alignment_wait_text(a.waiting_for),
                                 a.elapsed_s),
                     Tone::kWarn)
             : std::string("done"));
  } else {
    line(out, "health", none);
  }
  if (l.estimates) {
    line(out, "eps_a", bias_text(*l.estimates, state::kEpsA, "±"));
    line(out, "eps_b", bias_text(*l.estimates, state::kEpsB, "±"));
    line(out, "delta",
         fmt::format("{:.4f} ± {:.4f} deg", l.estimates->x[state::kDelta] / kDeg,
                     l.estimates->sigma[state::kDelta] / kDeg));
    line(out, "theta", theta_fields(*l.estimates, "±"));
  } else {
    line(out, "estimates", none);
  }
  if (l.health) {
    const twinspin_bus_GnssHealth& g = l.health->gnss;
    const auto [text, tone] = gnss_state(g);
    std::string s = fmt::format("{}; fixes {} ({} used, {} rejected)", paint(text, tone), g.received, g.used,
                                g.rejected_gate + g.rejected_accuracy);
    s += g.last_fix_age_s >= 0.0 ? fmt::format("; last fix {:.1f} s ago", g.last_fix_age_s) : "; no fix yet";
    line(out, "gnss", s);
  }
  if (!l.transports.empty()) line(out, "bus", l.transports);
  out += "\033[J";  // the rest of the screen: what a longer earlier block left
  return out;
}

std::string monitor_line(const Latest& l) {
  std::string out;
  if (l.attitude) {
    out += fmt::format("t {:.3f} s  mode {}  {}", l.attitude->t, bus::mode_text(l.attitude->mode),
                       attitude_fields(*l.attitude, "+-"));
  } else {
    out += "attitude none";
  }
  if (l.health) {
    out += "  health";
    for (const Device& d : devices(*l.health)) out += fmt::format(" {}={}", d.name, bus::device_text(d.state));
    out += fmt::format(" drops={} write_errors={}", l.health->sample_queue.drops, l.health->write_errors);
  } else {
    out += "  health none";
  }
  if (l.estimates) {
    out += fmt::format("  eps_a {}  eps_b {}  theta {}  bank {}", bias_text(*l.estimates, state::kEpsA, "+-"),
                       bias_text(*l.estimates, state::kEpsB, "+-"), theta_fields(*l.estimates, "+-"),
                       bus::bank_text(l.estimates->bank_status));
  }
  if (l.health) {
    const twinspin_bus_GnssHealth& g = l.health->gnss;
    out += fmt::format("  gnss {}, {} fixes", gnss_state(g).first, g.received);
  }
  return out;
}

}  // namespace twinspin::ctl
