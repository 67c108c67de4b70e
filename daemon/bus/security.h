// DDS Security on the command domain (Cyclone's shipped plugins: dds_security_auth,
// dds_security_ac, dds_security_crypto). The files are made by tools/make-dds-certs.sh;
// which identity may publish or subscribe which topic is in its signed permissions.
#pragma once

#include <string>
#include <vector>

namespace twinspin::bus {

/// One participant's credentials: certificate and private key (signed by the identity CA),
/// and its permissions (signed by the permissions CA).
struct Identity {
  std::string certificate;
  std::string private_key;
  std::string permissions;
};

/// dds.security (absolute paths once the config is loaded).
struct SecurityOptions {
  bool enabled = false;
  std::string identity_ca;
  std::string permissions_ca;
  std::string governance;
  Identity daemon;  // twinspind's
  Identity ctl;     // twinspinctl's
};

/// The <Security> element of a Cyclone domain configuration for `who`.
std::string security_xml(const SecurityOptions& o, const Identity& who);

/// One line per file of `who` (and the shared CA and governance files) that cannot be read:
/// "dds.security.<key>: cannot read '<path>': <reason>". Empty when all can be read (or
/// security is off). `key_prefix` names the identity's keys ("" or "ctl_").
std::vector<std::string> unreadable_files(const SecurityOptions& o, const Identity& who, const std::string& key_prefix);

}  // namespace twinspin::bus
