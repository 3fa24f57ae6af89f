#!/usr/bin/env bash
# Credentials for a secure run (docs/security.md), with openssl:
#   security.sh DIR --agents N [--extra NAME]...
# makes in DIR, when they are not there yet (a second call is quick and changes nothing):
#   ca.pem, ca.key            the project CA: it signs the identities and the documents
#   governance.p7s            the domain's rules, S/MIME-signed by the CA
#   NAME/cert.pem, NAME/key.pem, NAME/permissions.p7s
#                             an identity and what it may do, for NAME in agent0 .. agent{N-1},
#                             obstacles, monitor, goal, hostile and every --extra NAME
# Every identity may subscribe to everything and publish only in the DDS partition named after
# it (agent7 publishes in "agent7"): the receivers take a sample for agent 7 only from there.
# Keys are EC P-256 (quick to make, supported by Cyclone's PKI-DH plugin), certificates valid
# for 10 years; nothing here is meant to be committed.
set -euo pipefail
usage() { sed -n '2,13p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2; }
dir="" agents="" extras=()
while (($#)); do
  case "$1" in
    --agents) agents="${2:-}"; shift 2 || usage ;;
    --extra) extras+=("${2:-}"); shift 2 || usage ;;
    -h|--help) usage ;;
    --*) echo "security.sh: unknown argument $1" >&2; usage ;;
    *) [[ -z "$dir" ]] || usage; dir="$1"; shift ;;
  esac
done
[[ -n "$dir" ]] || { echo "security.sh: DIR is required" >&2; usage; }
[[ "$agents" =~ ^[0-9]+$ ]] || { echo "security.sh: --agents N (an integer) is required" >&2; exit 2; }
for x in ${extras[@]+"${extras[@]}"}; do
  [[ "$x" =~ ^[a-z][a-z0-9_]*$ ]] || { echo "security.sh: --extra '$x': lower-case letters, digits and _ only" >&2; exit 2; }
done
command -v openssl >/dev/null || { echo "security.sh: needs openssl (launch-scripts/deps.sh installs it)" >&2; exit 2; }
case "${MADER_DATA_PROTECTION:-ENCRYPT}" in
  SIGN|ENCRYPT) ;;
  *) echo "security.sh: MADER_DATA_PROTECTION must be SIGN or ENCRYPT, got '$MADER_DATA_PROTECTION'" >&2; exit 2 ;;
esac
mkdir -p "$dir"
dir="$(cd "$dir" && pwd)"
# One maker at a time: runs started side by side share the folder, and two makers would write
# the same temporary files and could pair a key with another's certificate.
exec {lock_fd}>"$dir/.lock"
flock "$lock_fd"
org="mader-dds"
# Writes a file atomically (a run interrupted half-way leaves no half-made file behind).
commit() { mv -f "$1.tmp" "$1"; }

# The CA's key and certificate must belong together (an interrupt between their two commits
# leaves a new key beside the old certificate): made again when they do not.
ca_pair_ok() {
  [[ -s "$dir/ca.pem" && -s "$dir/ca.key" ]] || return 1
  [[ "$(openssl x509 -in "$dir/ca.pem" -noout -pubkey 2>/dev/null)" == \
     "$(openssl pkey -in "$dir/ca.key" -pubout 2>/dev/null)" ]]
}
if ! ca_pair_ok; then
  rm -rf "$dir"/agent* "$dir"/obstacles "$dir"/monitor "$dir"/goal "$dir"/hostile "$dir"/governance*
  openssl ecparam -name prime256v1 -genkey -noout -out "$dir/ca.key.tmp" 2>/dev/null
  openssl req -x509 -new -key "$dir/ca.key.tmp" -sha256 -days 3650 -subj "/O=$org/CN=$org CA" \
    -out "$dir/ca.pem.tmp" 2>/dev/null
  chmod 600 "$dir/ca.key.tmp"
  rm -f "$dir"/governance.p7s
  commit "$dir/ca.key"; commit "$dir/ca.pem"
  # A new CA: every identity has to be made again.
  find "$dir" -mindepth 2 -maxdepth 2 -name permissions.p7s -delete
fi
sign() {  # sign IN OUT: S/MIME (clear text, as the DDS Security plugins read it) with the CA
  openssl smime -sign -in "$1" -text -out "$2.tmp" -signer "$dir/ca.pem" -inkey "$dir/ca.key"
  commit "$2"
}
domains='<domains><id_range><min>0</min><max>230</max></id_range></domains>'
if [[ ! -s "$dir/governance.p7s" ]]; then
  # Nobody joins without an identity of this CA; discovery, liveliness and every topic's
  # metadata are signed, the payloads encrypted (AES-GCM), and reading and writing a topic
  # needs the permission for it.
  cat > "$dir/governance.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      $domains
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>SIGN</discovery_protection_kind>
      <liveliness_protection_kind>SIGN</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>SIGN</metadata_protection_kind>
          <data_protection_kind>${MADER_DATA_PROTECTION:-ENCRYPT}</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
  sign "$dir/governance.xml" "$dir/governance.p7s"
fi

identity() {  # identity NAME
  local name="$1" d="$dir/$1"
  [[ -s "$d/cert.pem" && -s "$d/key.pem" && -s "$d/permissions.p7s" ]] && return 0
  mkdir -p "$d"
  openssl ecparam -name prime256v1 -genkey -noout -out "$d/key.pem.tmp" 2>/dev/null
  chmod 600 "$d/key.pem.tmp"
  openssl req -new -key "$d/key.pem.tmp" -subj "/O=$org/CN=$name" -out "$d/req.csr" 2>/dev/null
  openssl x509 -req -in "$d/req.csr" -CA "$dir/ca.pem" -CAkey "$dir/ca.key" \
    -set_serial "0x$(openssl rand -hex 8)" -days 3650 -sha256 -out "$d/cert.pem.tmp" 2>/dev/null
  rm -f "$d/req.csr"
  commit "$d/key.pem"; commit "$d/cert.pem"
  cat > "$d/permissions.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>CN=$name,O=$org</subject_name>
      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2100-01-01T00:00:00</not_after></validity>
      <allow_rule>
        $domains
        <publish>
          <topics><topic>*</topic></topics>
          <partitions><partition>$name</partition></partitions>
        </publish>
        <subscribe>
          <topics><topic>*</topic></topics>
          <partitions><partition>*</partition></partitions>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  sign "$d/permissions.xml" "$d/permissions.p7s"
}
# Two at a time (the machines this runs on have 2 cores or more).
names=()
for ((k = 0; k < agents; ++k)); do names+=("agent$k"); done
names+=(obstacles monitor goal hostile ${extras[@]+"${extras[@]}"})
failed=0 pids=()
for name in "${names[@]}"; do
  identity "$name" & pids+=($!)
  if ((${#pids[@]} >= 2)); then wait "${pids[0]}" || failed=1; pids=("${pids[@]:1}"); fi
done
for p in ${pids[@]+"${pids[@]}"}; do wait "$p" || failed=1; done
((!failed)) || { echo "security.sh: could not make every identity in $dir" >&2; exit 1; }
