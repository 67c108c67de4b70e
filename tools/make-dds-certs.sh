#!/usr/bin/env bash
# Makes the DDS Security files of the command domain (daemon/README.md, "Authenticated commands"):
# a local certificate authority, an identity (certificate + private key) for twinspind,
# twinspinctl and a GNSS fix source, the signed governance (authentication, access control
# and encryption on every domain) and the signed permissions of each identity:
#   twinspind    subscribes <prefix>command and <prefix>gnss_fix, publishes <prefix>command_reply
#   twinspinctl  publishes <prefix>command, subscribes <prefix>command_reply
#   gnss         publishes <prefix>gnss_fix (for a program that feeds fixes to twinspind)
# Nothing else may read or write on the command domain.
#
# Usage: tools/make-dds-certs.sh [--force] [--days N] DIR
#   DIR       where the files go (created; mode 700, private keys 600)
#   --force   overwrite the files of an existing DIR (else it refuses)
#   --days N  validity of the certificates and permissions, days (default 3650)
# Exit codes: 0 made, 1 failed (openssl's message), 2 bad arguments or DIR already holds files.
set -euo pipefail

usage() { sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; }

force=0 days=3650 dir=""
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) usage; exit 0 ;;
    --force) force=1 ;;
    --days)
      [ $# -ge 2 ] || { echo "make-dds-certs: --days needs a number" >&2; exit 2; }
      days=$2; shift ;;
    -*) echo "make-dds-certs: unknown option $1" >&2; usage >&2; exit 2 ;;
    *) [ -z "$dir" ] || { echo "make-dds-certs: one DIR only" >&2; exit 2; }; dir=$1 ;;
  esac
  shift
done
[ -n "$dir" ] || { usage >&2; exit 2; }
case "$days" in ''|*[!0-9]*) echo "make-dds-certs: --days must be a whole number of days, got '$days'" >&2; exit 2 ;; esac
command -v openssl >/dev/null || { echo "make-dds-certs: openssl not found (tools/install-deps.sh installs it)" >&2; exit 1; }
if [ -e "$dir/ca.pem" ] && [ "$force" -eq 0 ]; then
  echo "make-dds-certs: $dir already holds DDS Security files (ca.pem); --force replaces them" >&2
  exit 2
fi

mkdir -p "$dir"
chmod 700 "$dir"
cd "$dir"
umask 077
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

subject() { echo "/C=NL/O=twinspin/CN=$1"; }
# The same name as the permissions' <subject_name> (Cyclone compares the parsed names).
subject_xml() { echo "CN=$1,O=twinspin,C=NL"; }

# One CA signs the identities (IdentityCA) and the governance and permissions (PermissionsCA).
openssl ecparam -name prime256v1 -genkey -noout -out ca_key.pem 2>"$work/err" || { cat "$work/err" >&2; exit 1; }
openssl req -x509 -new -key ca_key.pem -sha256 -days "$days" -subj "$(subject "twinspin local CA")" \
  -out ca.pem 2>"$work/err" || { cat "$work/err" >&2; exit 1; }

now=$(date -u +%Y-%m-%dT%H:%M:%S)
until=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)

sign() {  # sign IN.xml OUT.p7s: S/MIME with the CA (Cyclone checks it against PermissionsCA)
  openssl smime -sign -in "$1" -text -out "$2" -signer ca.pem -inkey ca_key.pem 2>"$work/err" ||
    { cat "$work/err" >&2; exit 1; }
}

identity() {  # identity NAME: NAME.pem (signed by the CA) and NAME_key.pem
  openssl ecparam -name prime256v1 -genkey -noout -out "$1_key.pem" 2>"$work/err" || { cat "$work/err" >&2; exit 1; }
  openssl req -new -key "$1_key.pem" -subj "$(subject "$1")" -out "$work/$1.csr" 2>"$work/err" ||
    { cat "$work/err" >&2; exit 1; }
  openssl x509 -req -in "$work/$1.csr" -CA ca.pem -CAkey ca_key.pem -CAcreateserial -CAserial "$work/ca.srl" \
    -sha256 -days "$days" -out "$1.pem" 2>"$work/err" || { cat "$work/err" >&2; exit 1; }
}

topics() {  # topics WORD...: <topic> entries; topic names carry the configured prefix
  for t in "$@"; do printf '          <topic>*%s</topic>\n' "$t"; done
}

permissions() {  # permissions NAME PUBLISHED SUBSCRIBED: NAME_permissions.p7s
  local name=$1 pub=$2 sub=$3
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>$(subject_xml "$name")</subject_name>
      <validity><not_before>$now</not_before><not_after>$until</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>230</max></id_range></domains>
EOF
    if [ -n "$pub" ]; then
      echo "        <publish><topics>"
      # shellcheck disable=SC2086  # word lists
      topics $pub
      echo "        </topics></publish>"
    fi
    if [ -n "$sub" ]; then
      echo "        <subscribe><topics>"
      # shellcheck disable=SC2086
      topics $sub
      echo "        </topics></subscribe>"
    fi
    cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } >"${name}_permissions.xml"
  sign "${name}_permissions.xml" "${name}_permissions.p7s"
}

cat >governance.xml <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>230</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
sign governance.xml governance.p7s

identity twinspind
identity twinspinctl
identity gnss
permissions twinspind "command_reply" "command gnss_fix"
permissions twinspinctl "command" "command_reply"
permissions gnss "gnss_fix" ""
chmod 644 ./*.pem ./*.p7s ./*.xml
chmod 600 ./*_key.pem
echo "make-dds-certs: CA, identities twinspind, twinspinctl, gnss, governance and permissions in $dir (valid $days days)"
