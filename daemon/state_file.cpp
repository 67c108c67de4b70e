#include "daemon/state_file.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

namespace twinspin::daemon {

namespace {

constexpr const char* kChecksumKey = "checksum: ";

std::string list(const double* v, std::size_t n) {
  std::string out = "[";
  for (std::size_t i = 0; i < n; ++i) out += fmt::format("{}{:.17g}", i ? ", " : "", v[i]);
  return out + "]";
}

std::string table(const std::vector<EncoderHarmonic>& hs) {
  std::string out = "[";
  for (std::size_t i = 0; i < hs.size(); ++i)
    out += fmt::format("{}[{}, {:.17g}, {:.17g}]", i ? ", " : "", hs[i].k, hs[i].a, hs[i].b);
  return out + "]";
}

[[noreturn]] void sys_fail(const std::string& what, const std::string& path) {
  throw std::runtime_error(fmt::format("state file {}: {} failed: {}", path, what, std::strerror(errno)));
}

// Reads n numbers of a sequence node into out; false when it is not that.
bool numbers(const YAML::Node& n, double* out, std::size_t count) {
  if (!n.IsSequence() || n.size() != count) return false;
  for (std::size_t i = 0; i < count; ++i) out[i] = n[i].as<double>();
  return true;
}

}  // namespace

std::uint64_t fnv1a64(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string serialise(const LearnedState& s) {
  std::string body = fmt::format("# twinspin learned state (SI units); do not edit: the checksum covers every byte\n");
  body += fmt::format("format: {}\nrig_id: \"{}\"\nsaved_unix_s: {:.17g}\n", kStateFormat, s.rig_id, s.saved_unix_s);
  body += fmt::format("theta: {:.17g}\nsigma_theta: {:.17g}\n", s.prior.theta, s.prior.sigma_theta);
  body += "x: " + list(s.prior.x.data(), state::kN) + "\n";
  Eigen::Matrix<double, state::kN, state::kN, Eigen::RowMajor> P = s.prior.P;
  body += "P: " + list(P.data(), static_cast<std::size_t>(state::kN * state::kN)) + "\n";
  body += "encoder_a: " + table(s.encoder_a) + "\nencoder_b: " + table(s.encoder_b) + "\n";
  body += "accel_bias_a: " + list(s.prior.accel_bias_a.data(), 3) +
          "\naccel_bias_b: " + list(s.prior.accel_bias_b.data(), 3) + "\n";
  body += "gyro_temp_coeff_a: " + list(s.gyro_temp_coeff_a.data(), 3) +
          "\ngyro_temp_coeff_b: " + list(s.gyro_temp_coeff_b.data(), 3) + "\n";
  return body + fmt::format("{}{:016x}\n", kChecksumKey, fnv1a64(body));
}

void save_state(const std::string& path, const LearnedState& s) {
  const std::string text = serialise(s);
  const std::filesystem::path p(path);
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0640);
  if (fd < 0) sys_fail("open", tmp);
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      ::close(fd);
      sys_fail("write", tmp);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    sys_fail("fsync", tmp);
  }
  if (::close(fd) != 0) sys_fail("close", tmp);
  if (::rename(tmp.c_str(), path.c_str()) != 0) sys_fail("rename", path);
  const std::string dir = p.has_parent_path() ? p.parent_path().string() : ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) sys_fail("open directory", dir);
  const int rc = ::fsync(dfd);
  ::close(dfd);
  if (rc != 0) sys_fail("fsync directory", dir);
}

LoadResult parse_state(const std::string& text, const std::string& name, const std::string& rig_id, double now_unix_s,
                       double max_age_s) {
  LoadResult r;
  auto refuse = [&](const std::string& why, LoadFailure failure = LoadFailure::kCorrupt) {
    r.reason = fmt::format("{}: {}", name, why);
    r.failure = failure;
    return r;
  };
  // The checksum line is the last line; everything before it is covered.
  const std::size_t pos = text.rfind(kChecksumKey);
  if (pos == std::string::npos || (pos > 0 && text[pos - 1] != '\n')) return refuse("no checksum line (truncated?)");
  const std::string body = text.substr(0, pos);
  const std::string stated = text.substr(pos + std::strlen(kChecksumKey));
  if (stated.size() < 16) return refuse("checksum line truncated");
  if (stated.substr(0, 16) != fmt::format("{:016x}", fnv1a64(body))) return refuse("checksum mismatch (corrupt file)");
  LearnedState s;
  try {
    const YAML::Node n = YAML::Load(body);
    if (!n.IsMap()) return refuse("not a mapping");
    if (!n["format"] || n["format"].as<int>() != kStateFormat)
      return refuse(fmt::format("format is not {}", kStateFormat), LoadFailure::kOtherFormat);
    s.rig_id = n["rig_id"].as<std::string>();
    if (s.rig_id != rig_id) {
      return refuse(fmt::format("saved for rig '{}', this is rig '{}'", s.rig_id, rig_id), LoadFailure::kForeignRig);
    }
    s.saved_unix_s = n["saved_unix_s"].as<double>();
    const double age = now_unix_s - s.saved_unix_s;
    if (!(age <= max_age_s)) {
      return refuse(fmt::format("{:.0f} s old, more than the limit of {:.0f} s", age, max_age_s), LoadFailure::kTooOld);
    }
    s.prior.theta = n["theta"].as<double>();
    s.prior.sigma_theta = n["sigma_theta"].as<double>();
    // kN states, or the kNThesis of a file saved before MODEL.md §11's states: those are
    // the first kNThesis of today's order, the rest stay zero (GridBank::start_from then
    // keeps the filter's own prior for them).
    const int count =
        n["x"].IsSequence() && n["x"].size() == static_cast<std::size_t>(state::kNThesis) ? state::kNThesis : state::kN;
    if (!numbers(n["x"], s.prior.x.data(), static_cast<std::size_t>(count)))
      return refuse(fmt::format("x: expected {} numbers (or {} from a file without the real-rig states)", state::kN,
                                state::kNThesis));
    std::vector<double> P(static_cast<std::size_t>(count * count));
    if (!numbers(n["P"], P.data(), P.size())) return refuse(fmt::format("P: expected {} x {} numbers", count, count));
    for (int i = 0; i < count; ++i)
      for (int j = 0; j < count; ++j) s.prior.P(i, j) = P[static_cast<std::size_t>(i * count + j)];
    for (auto [key, dst] : {std::pair{"encoder_a", &s.encoder_a}, std::pair{"encoder_b", &s.encoder_b}}) {
      for (const auto& h : n[key])
        dst->push_back(EncoderHarmonic{h[0].as<int>(), h[1].as<double>(), h[2].as<double>()});
    }
    if (!numbers(n["accel_bias_a"], s.prior.accel_bias_a.data(), 3) ||
        !numbers(n["accel_bias_b"], s.prior.accel_bias_b.data(), 3) ||
        !numbers(n["gyro_temp_coeff_a"], s.gyro_temp_coeff_a.data(), 3) ||
        !numbers(n["gyro_temp_coeff_b"], s.gyro_temp_coeff_b.data(), 3))
      return refuse("a 3-vector field is malformed");
  } catch (const YAML::Exception& e) {
    return refuse(std::string("malformed: ") + e.what());
  }
  if (!s.prior.x.allFinite() || !s.prior.P.allFinite()) return refuse("non-finite numbers");
  r.state = s;
  return r;
}

LoadResult load_state(const std::string& path, const std::string& rig_id, double now_unix_s, double max_age_s) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return LoadResult{std::nullopt, "no state file", LoadFailure::kNoFile};
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_state(ss.str(), path, rig_id, now_unix_s, max_age_s);
}

}  // namespace twinspin::daemon
