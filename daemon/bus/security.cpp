#include "daemon/bus/security.h"

#include <cerrno>
#include <cstring>
#include <fstream>

#include <fmt/format.h>

namespace twinspin::bus {

namespace {

/// A file: URI with the XML specials escaped.
std::string file_uri(const std::string& path) {
  std::string out = "file:";
  for (const char c : path) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

std::string security_xml(const SecurityOptions& o, const Identity& who) {
  return fmt::format(
      "<Security>"
      R"(<Authentication><Library path="dds_security_auth" initFunction="init_authentication" )"
      R"(finalizeFunction="finalize_authentication"/>)"
      "<IdentityCA>{}</IdentityCA><IdentityCertificate>{}</IdentityCertificate><PrivateKey>{}</PrivateKey>"
      "</Authentication>"
      R"(<AccessControl><Library path="dds_security_ac" initFunction="init_access_control" )"
      R"(finalizeFunction="finalize_access_control"/>)"
      "<PermissionsCA>{}</PermissionsCA><Governance>{}</Governance><Permissions>{}</Permissions>"
      "</AccessControl>"
      R"(<Cryptographic><Library path="dds_security_crypto" initFunction="init_crypto" )"
      R"(finalizeFunction="finalize_crypto"/></Cryptographic>)"
      "</Security>",
      file_uri(o.identity_ca), file_uri(who.certificate), file_uri(who.private_key), file_uri(o.permissions_ca),
      file_uri(o.governance), file_uri(who.permissions));
}

std::vector<std::string> unreadable_files(const SecurityOptions& o, const Identity& who,
                                          const std::string& key_prefix) {
  std::vector<std::string> out;
  if (!o.enabled) return out;
  const auto check = [&](const std::string& key, const std::string& path) {
    if (path.empty()) {
      out.push_back(fmt::format("dds.security.{}: no file given", key));
      return;
    }
    std::ifstream f(path);
    if (!f || f.peek() == std::ifstream::traits_type::eof()) {
      const int err = errno;
      out.push_back(fmt::format("dds.security.{}: cannot read '{}': {}", key, path,
                                f ? "empty, or not a file" : std::strerror(err)));
    }
  };
  check("identity_ca", o.identity_ca);
  check("permissions_ca", o.permissions_ca);
  check("governance", o.governance);
  check(key_prefix + "certificate", who.certificate);
  check(key_prefix + "private_key", who.private_key);
  check(key_prefix + "permissions", who.permissions);
  return out;
}

}  // namespace twinspin::bus
