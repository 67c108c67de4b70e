// Helpers for tests that run the command-line tools (twinspin-sim, -replay, -eval) end to
// end: a fresh temp directory per test, running a tool with stdout/stderr captured, and
// reading numbers out of the tools' --json output.
//
// The tools are required, not optional: a missing binary is a test FAILURE (a skipped test
// in CI would hide a broken build). tests/CMakeLists.txt makes every test target depend on
// the tool targets, so building a test builds the tools it runs.
#pragma once

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#ifndef TWINSPIN_TOOLS_DIR
#error "TWINSPIN_TOOLS_DIR must be defined (the build directory of the tools; see tests/CMakeLists.txt)"
#endif

namespace twinspin::testing {

/// The whole content of a file ("" when it cannot be opened).
inline std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

/// The non-empty lines of a text.
inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(line);
  return out;
}

/// The number after "key": in a JSON text (NaN when the key is missing).
inline double json_value(const std::string& json, const std::string& key) {
  const std::string k = "\"" + key + "\": ";
  const std::size_t pos = json.find(k);
  if (pos == std::string::npos) return std::nan("");
  return std::strtod(json.c_str() + pos + k.size(), nullptr);
}

/// The string after "key": in a JSON text ("" when the key is missing).
inline std::string json_text(const std::string& json, const std::string& key) {
  const std::string k = "\"" + key + "\": \"";
  const std::size_t p = json.find(k);
  if (p == std::string::npos) return "";
  const std::size_t e = json.find('"', p + k.size());
  return json.substr(p + k.size(), e - p - k.size());
}

/// Where the build puts the tool called name.
inline std::filesystem::path tool_path(const std::string& name) {
  return std::filesystem::path(TWINSPIN_TOOLS_DIR) / name;
}

/// Fixture base: a temp directory per test, removed afterwards, and run() for the tools.
/// A derived fixture that overrides SetUp() calls ToolTest::SetUp() first and returns when
/// HasFatalFailure().
class ToolTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "_" + info->name();
    for (char& c : name)
      if (std::isalnum(static_cast<unsigned char>(c)) == 0) c = '_';  // parameterised names have '/'
    dir_ = std::filesystem::temp_directory_path() / ("twinspin_test_" + std::to_string(::getpid()) + "_" + name);
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    if (!dir_.empty()) std::filesystem::remove_all(dir_, ec);
  }

  /// A fatal failure (not a skip) when the tool has not been built.
  static void require_tool(const std::string& name) {
    const std::filesystem::path p = tool_path(name);
    ASSERT_TRUE(std::filesystem::exists(p)) << name << " not built: " << p << " (build the target " << name << ")";
  }

  /// path of a file inside this test's temp directory.
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  /// Runs the tool with args (a shell command line fragment); returns its exit code (-1 when
  /// it did not exit normally or is not built, which also fails the test), its stdout and
  /// stderr in out/err.
  int run(const std::string& tool_name, const std::string& args, std::string& out, std::string& err) const {
    out.clear();
    err.clear();
    const std::filesystem::path tool = tool_path(tool_name);
    if (!std::filesystem::exists(tool)) {
      ADD_FAILURE() << tool_name << " not built: " << tool << " (build the target " << tool_name << ")";
      return -1;
    }
    // Built with += rather than "'" + ...: GCC 12 warns falsely (-Wrestrict) on the latter.
    std::string cmd = "'";
    cmd += tool.string();
    cmd += "' ";
    cmd += args;
    cmd += " >'";
    cmd += path("out.txt");
    cmd += "' 2>'";
    cmd += path("err.txt");
    cmd += "'";
    const int status = std::system(cmd.c_str());
    out = slurp(path("out.txt"));
    err = slurp(path("err.txt"));
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  std::filesystem::path dir_;
};

}  // namespace twinspin::testing
