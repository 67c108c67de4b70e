// The DDS Security files of a test: tools/make-dds-certs.sh into a directory of the
// test's own (~0.3 s of openssl), so the shipped configs' dds.security (dir: dds-certs,
// relative to the config file) works for a config written next to it.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include "daemon/bus/security.h"

#ifndef TWINSPIN_SOURCE_DIR
#error "TWINSPIN_SOURCE_DIR must be defined (tests/CMakeLists.txt)"
#endif

namespace twinspin::testing {

/// Makes the CA, identities, governance and permissions in `dir` unless they are there;
/// false (with a test failure) when the script fails.
inline bool make_dds_certs(const std::string& dir) {
  if (std::filesystem::exists(dir + "/ca.pem")) return true;
  const std::string cmd =
      fmt::format("'{}/tools/make-dds-certs.sh' '{}' >'{}.log' 2>&1", TWINSPIN_SOURCE_DIR, dir, dir);
  const int rc = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0) << cmd << " failed";
  return WIFEXITED(rc) && WEXITSTATUS(rc) == 0;
}

/// The `gnss` identity of make_dds_certs(dir): it may publish GNSS fixes, nothing else.
inline bus::Identity gnss_identity(const std::string& dir) {
  return {dir + "/gnss.pem", dir + "/gnss_key.pem", dir + "/gnss_permissions.p7s"};
}

}  // namespace twinspin::testing
