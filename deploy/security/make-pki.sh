#!/usr/bin/env bash
# Makes (or completes) the DDS Security PKI of a pkm stack with openssl only:
#   make-pki.sh DIR [--operator NAME]... [--days N] [--group GROUP]
# DIR is then what `--security DIR` takes (README "DDS Security"). It holds
#   identity_ca.pem, permissions_ca.pem       the two CAs' certificates (ECDSA P-256)
#   ca-private/*.key                          the CAs' keys (0600; keep them off the rig)
#   identities/NAME/{cert.pem,key.pem,role}   one identity per service and person (key 0600)
#   governance.xml, permissions.xml           generated; what Fast DDS reads is the S/MIME-
#   governance.p7s, permissions.p7s           signed copy (.p7s, signed by the permissions CA)
# Identities: gateway, estimator, controller, supervisor, operator, monitor, and one operator
# per --operator NAME. --group GROUP: the identities' keys are 0640 and of that group (the
# systemd units run as user pkm: --group pkm), else 0600. Re-running it keeps existing CAs and
# keys (nothing is re-keyed), adds the identities that are missing, and regenerates and
# re-signs both documents from access.table (next to this script) for every identity in DIR.
set -euo pipefail
umask 077

here=$(cd "$(dirname "$0")" && pwd)
table=${PKM_ACCESS_TABLE:-$here/access.table}
usage() { echo "usage: make-pki.sh DIR [--operator NAME]... [--days N] [--group GROUP]" >&2; exit 2; }
[[ $# -ge 1 && $1 != -* ]] || usage
dir=$1
shift
days=1825
group=
operators=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --operator) [[ $# -ge 2 ]] || usage; operators+=("$2"); shift 2 ;;
    --days) [[ $# -ge 2 && $2 =~ ^[1-9][0-9]*$ ]] || usage; days=$2; shift 2 ;;
    --group) [[ $# -ge 2 && -n $2 ]] || usage; group=$2; shift 2 ;;
    *) usage ;;
  esac
done
command -v openssl >/dev/null || { echo "make-pki.sh: openssl is not installed" >&2; exit 1; }
[[ -r $table ]] || { echo "make-pki.sh: $table: access table not readable" >&2; exit 1; }
if [[ -n $group ]] && ! getent group "$group" >/dev/null; then
  echo "make-pki.sh: --group '$group': no such group" >&2
  exit 1
fi
for n in "${operators[@]}"; do
  [[ $n =~ ^[a-z][a-z0-9_-]{0,31}$ ]] ||
    { echo "make-pki.sh: --operator '$n': a name is [a-z][a-z0-9_-]* (at most 32)" >&2; exit 2; }
done

mkdir -p "$dir/ca-private" "$dir/identities"
chmod 700 "$dir/ca-private"
subject() { echo "/O=pkm/CN=$1"; }
# The subject as Fast DDS prints it (RFC 2253: last RDN first), which permissions.xml names.
subject_rfc2253() { echo "CN=$1,O=pkm"; }

newkey() {  # newkey FILE: an ECDSA P-256 key, 0600
  openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2>/dev/null
  chmod 600 "$1"
}

# A CA signs certificates and (the permissions CA) the S/MIME documents: digitalSignature too.
make_ca() {  # make_ca NAME: a self-signed CA unless it exists
  local key=$dir/ca-private/$1.key cert=$dir/$1.pem
  if [[ -e $cert || -e $key ]]; then
    [[ -s $cert && -s $key ]] ||
      { echo "make-pki.sh: $dir: $1 is incomplete (certificate or key missing)" >&2; exit 1; }
    return
  fi
  newkey "$key"
  openssl req -new -x509 -key "$key" -out "$cert" -days "$days" -sha256 \
    -subj "/O=pkm/CN=pkm $1" -addext "basicConstraints=critical,CA:TRUE" \
    -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" 2>/dev/null
  chmod 644 "$cert"
  echo "make-pki.sh: made $cert"
}

make_identity() {  # make_identity NAME ROLE: key and certificate signed by the identity CA
  local d=$dir/identities/$1
  if [[ -s $d/cert.pem && -s $d/key.pem ]]; then return; fi
  mkdir -p "$d"
  chmod 755 "$d"
  newkey "$d/key.pem"
  openssl req -new -key "$d/key.pem" -subj "$(subject "$1")" -out "$d/req.csr" 2>/dev/null
  printf 'basicConstraints=CA:FALSE\nkeyUsage=critical,digitalSignature,keyAgreement\n' \
    >"$d/ext.cnf"
  openssl x509 -req -in "$d/req.csr" -CA "$dir/identity_ca.pem" \
    -CAkey "$dir/ca-private/identity_ca.key" -CAcreateserial -days "$days" -sha256 \
    -extfile "$d/ext.cnf" -out "$d/cert.pem" 2>/dev/null
  rm -f "$d/req.csr" "$d/ext.cnf"
  chmod 644 "$d/cert.pem"
  echo "$2" >"$d/role"
  chmod 644 "$d/role"
  echo "make-pki.sh: made identity $1 ($2)"
}

make_ca identity_ca
make_ca permissions_ca
for n in gateway estimator controller supervisor operator monitor; do make_identity "$n" "$n"; done
for n in "${operators[@]}"; do make_identity "$n" operator; done

# The table: role -> "pub topics" and "sub topics".
declare -A pubs subs
while read -r role p1 rest; do
  [[ -z $role || $role == \#* ]] && continue
  [[ $p1 == pub: && $rest == *sub:* ]] ||
    { echo "make-pki.sh: $table: row '$role' is not 'role pub: ... sub: ...'" >&2; exit 1; }
  pubs[$role]=${rest%%sub:*}
  subs[$role]=${rest#*sub:}
done <"$table"

# Each topic under both of its names: the DDS name pkm/X and the ROS 2 name rt/pkm/X that the
# stack uses with --ros2-names / PKM_ROS2_NAMES=1 (libs/dds ros2TopicName).
topics_xml() {  # topics_xml "a b c": <topic> elements ("*": every pkm topic, "-": none)
  local t prefix
  local -a words
  read -r -a words <<<"$1"  # no pathname expansion of "*"
  for t in "${words[@]}"; do
    [[ $t == - ]] && continue
    for prefix in pkm rt/pkm; do echo "            <topic>$prefix/$t</topic>"; done
  done
}

# Governance. Discovery and liveliness are encrypted; unauthenticated participants are not
# admitted (a participant without credentials discovers nothing of pkm). The pkm topics use
# submessage protection (metadata_protection_kind ENCRYPT), not rtps_protection_kind: the
# DATA submessage is encrypted whole (payload included) and so are the writer's heartbeats
# and the readers' acknacks, per topic, once per submessage; RTPS protection would encrypt
# each message again on top (twice the AES-GCM work for the same guarantee here), and
# data_protection_kind would encrypt the payload a second time inside the already encrypted
# submessage (that only pays off through an untrusted relay, which pkm has none of).
# The same rule for the pkm topics under their ROS 2 names (rt/pkm/*, --ros2-names).
# Write access control on every pkm topic, read access control on every pkm topic too (the
# command topics at least are required; the rest costs nothing more). Other topics (Fast DDS
# statistics) stay unprotected.
cat >"$dir/governance.xml" <<'EOF'
<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated by deploy/security/make-pki.sh: edit the script, not this file. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>pkm/*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>NONE</data_protection_kind>
        </topic_rule>
        <topic_rule>
          <topic_expression>rt/pkm/*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>NONE</data_protection_kind>
        </topic_rule>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>false</enable_discovery_protection>
          <enable_liveliness_protection>false</enable_liveliness_protection>
          <enable_read_access_control>false</enable_read_access_control>
          <enable_write_access_control>false</enable_write_access_control>
          <metadata_protection_kind>NONE</metadata_protection_kind>
          <data_protection_kind>NONE</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF

# Permissions: one grant per identity in DIR, valid as long as its certificate.
{
  cat <<'EOF'
<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated by deploy/security/make-pki.sh from access.table: edit the table, not this file. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
EOF
  for d in "$dir"/identities/*/; do
    name=$(basename "$d")
    role=$(cat "$d/role")
    [[ -n ${pubs[$role]+x} ]] ||
      { echo "make-pki.sh: $d/role: role '$role' is not in $table" >&2; exit 1; }
    not_before=$(date -u -d "$(openssl x509 -in "$d/cert.pem" -noout -startdate | cut -d= -f2)" +%Y-%m-%dT%H:%M:%S)
    not_after=$(date -u -d "$(openssl x509 -in "$d/cert.pem" -noout -enddate | cut -d= -f2)" +%Y-%m-%dT%H:%M:%S)
    echo "    <grant name=\"$name\">"
    echo "      <subject_name>$(subject_rfc2253 "$name")</subject_name>"
    echo "      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>"
    echo "      <allow_rule>"
    echo "        <domains><id_range><min>0</min><max>232</max></id_range></domains>"
    pub=$(topics_xml "${pubs[$role]}")
    sub=$(topics_xml "${subs[$role]}")
    if [[ -n $pub ]]; then printf '        <publish>\n          <topics>\n%s\n          </topics>\n        </publish>\n' "$pub"; fi
    if [[ -n $sub ]]; then printf '        <subscribe>\n          <topics>\n%s\n          </topics>\n        </subscribe>\n' "$sub"; fi
    echo "      </allow_rule>"
    echo "      <default>DENY</default>"
    echo "    </grant>"
  done
  echo "  </permissions>"
  echo "</dds>"
} >"$dir/permissions.xml.new"
mv "$dir/permissions.xml.new" "$dir/permissions.xml"

for doc in governance permissions; do
  openssl smime -sign -text -in "$dir/$doc.xml" -out "$dir/$doc.p7s" \
    -signer "$dir/permissions_ca.pem" -inkey "$dir/ca-private/permissions_ca.key" 2>/dev/null
  chmod 644 "$dir/$doc.xml" "$dir/$doc.p7s"
done
if [[ -n $group ]]; then  # every identity's key readable by the group (the CA keys stay 0600)
  for k in "$dir"/identities/*/key.pem; do chgrp "$group" "$k" && chmod 640 "$k"; done
fi
chmod 755 "$dir" "$dir/identities"
echo "make-pki.sh: $dir: signed governance.p7s and permissions.p7s ($(ls "$dir/identities" | wc -l) identities)"
