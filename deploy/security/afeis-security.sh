#!/bin/bash
# The DDS Security material of one deployment (docs/security.md), made with
# the openssl command: `afeis security` runs this script.
#
#   afeis-security.sh init DIR
#   afeis-security.sh issue DIR --role ROLE --name NAME
#
# Exit codes: 0 done, 2 bad arguments or a DIR it must not touch (nothing
# written), 1 openssl failed.
set -euo pipefail
set -f  # no globbing: a topic '*' is a topic

case "${BASH_SOURCE[0]}" in */*) here="${BASH_SOURCE[0]%/*}" ;; *) here=. ;; esac
here="$(cd "$here" && pwd)"
# $OPENSSL: the openssl program to run (default: the one on PATH).
openssl="${OPENSSL:-openssl}"
prog="afeis security"
readonly days=3650

usage() {
  cat <<EOF
usage: $prog init DIR
       $prog issue DIR --role ROLE --name NAME

The DDS Security material of a deployment (docs/security.md).

init DIR    creates DIR with the Identity CA, a separate Permissions CA, a Web
            CA (HTTPS of the web console), the governance signed by the
            Permissions CA, and one identity (key, certificate, signed
            permissions) for each service of the shipped launch sets:
            recognizer camera-1, interpreter interpreter, vehicles sim-1,
            vehicle-1, bluerov-1, console console, recorder record
            (afeis record); the
            web console's HTTPS certificate for 127.0.0.1 and its ABORT token
            (DIR/web-token).
issue DIR   adds one: --role recognizer|interpreter|vehicle|console|recorder
            (a DDS identity in DIR/identities/NAME; NAME is the service's id)
            or --role web (an HTTPS certificate in DIR/web/NAME; NAME is the
            address or host name the browser opens).

Keys are written with mode 0600. Keep DIR out of git (security/ of the source
tree is ignored) and the CA keys off the vehicle.
EOF
}

die() { echo "$prog: $1" >&2; exit "${2:-2}"; }

# Every openssl call, quiet unless it fails (then its output says why).
ossl() {
  local out
  if ! out="$("$openssl" "$@" 2>&1)"; then
    echo "$out" >&2
    die "openssl $1 failed (above)" 1
  fi
}

need_openssl() {
  command -v "$openssl" >/dev/null 2>&1 ||
    die "the openssl command ($openssl) is missing: install Debian's openssl package (deploy/install-deps.sh does)"
}

# The id rule of docs/errors.md: a name, never a path.
check_name() {
  local name="$1" what="$2"
  [[ -n "$name" ]] || die "$what: empty"
  (( ${#name} <= 64 )) || die "$what: '$name': longer than 64 characters"
  [[ "$name" =~ ^[A-Za-z0-9][A-Za-z0-9._-]*$ ]] ||
    die "$what: '$name': must start with a letter or a digit and hold only letters, digits and . _ -"
}

# What each role may publish and subscribe: the topics its service opens
# (services/*/ *_service.cpp, docs/dds.md).
role_publish() {
  case "$1" in
    recognizer) echo "gesture/frames gesture/vocabulary camera/preview" ;;
    interpreter) echo "afeis/signals afeis/state afeis/keymaps vehicle/programs" ;;
    vehicle) echo "vehicle/capabilities vehicle/status vehicle/acks vehicle/snapshots" ;;
    console) echo "vehicle/abort" ;;
  esac
}
role_subscribe() {
  case "$1" in
    recognizer) echo "vehicle/snapshots" ;;
    interpreter) echo "gesture/frames gesture/vocabulary vehicle/capabilities vehicle/status vehicle/acks" ;;
    vehicle) echo "vehicle/programs vehicle/abort afeis/signals gesture/frames" ;;
    console|recorder) echo "*" ;;
  esac
}
readonly roles="recognizer interpreter vehicle console recorder web"

# A new key (EC P-256, 0600) and a self-signed CA certificate.
make_ca() {
  local dir="$1" cn="$2" usage="$3"
  mkdir -m 0700 "$dir"
  (umask 077 && ossl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$dir/key.pem")
  ossl req -x509 -new -key "$dir/key.pem" -out "$dir/cert.pem" -days "$days" -subj "/O=AFEIS/CN=$cn" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,$usage"
  chmod 0644 "$dir/cert.pem"
}

# A key and a certificate for SUBJECT signed by the CA in CA_DIR.
make_cert() {
  local dir="$1" ca="$2" subject="$3" ext="$4"
  mkdir -m 0700 -p "$dir"
  (umask 077 && ossl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$dir/key.pem")
  ossl req -new -key "$dir/key.pem" -out "$dir/request.csr" -subj "$subject"
  printf '%s\n' "$ext" >"$dir/ext.cnf"
  ossl x509 -req -in "$dir/request.csr" -CA "$ca/cert.pem" -CAkey "$ca/key.pem" -set_serial "0x$("$openssl" rand -hex 12)" \
    -days "$days" -out "$dir/cert.pem" -extfile "$dir/ext.cnf"
  rm -f "$dir/request.csr" "$dir/ext.cnf"
  chmod 0644 "$dir/cert.pem"
}

# Signs FILE (S/MIME, text) with the Permissions CA: what Fast DDS verifies.
sign() {
  local dir="$1" in="$2" out="$3"
  ossl smime -sign -in "$in" -text -out "$out" -signer "$dir/permissions_ca/cert.pem" -inkey "$dir/permissions_ca/key.pem"
  chmod 0644 "$out"
}

xml_topics() {
  local t
  for t in $1; do printf '            <topic>%s</topic>\n' "$t"; done
}

# The grant of NAME in ROLE, valid as long as its certificate.
permissions_xml() {
  local name="$1" role="$2" subject="$3"
  local from to
  from="$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)"
  to="$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)"
  local pub sub
  pub="$(role_publish "$role")"
  sub="$(role_subscribe "$role")"
  cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- The permissions of $name (role $role), made by afeis security (docs/security.md). -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>$subject</subject_name>
      <validity>
        <not_before>$from</not_before>
        <not_after>$to</not_after>
      </validity>
EOF
  cat <<EOF
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
EOF
  if [[ -n "$pub" ]]; then
    printf '        <publish>\n          <topics>\n%s\n          </topics>\n        </publish>\n' "$(xml_topics "$pub")"
  fi
  if [[ -n "$sub" ]]; then
    printf '        <subscribe>\n          <topics>\n%s\n          </topics>\n        </subscribe>\n' "$(xml_topics "$sub")"
  fi
  echo "      </allow_rule>"
  cat <<EOF
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
}

# The public key of a certificate and of a key, to see that they belong together.
cert_pubkey() { "$openssl" x509 -in "$1" -noout -pubkey 2>/dev/null; }
key_pubkey() { "$openssl" pkey -in "$1" -pubout 2>/dev/null; }

# DIR must hold the three CAs this script made, each certificate with its
# key, the Identity CA distinct from the Permissions CA.
check_cas() {
  local dir="$1" ca
  for ca in identity_ca permissions_ca web_ca; do
    [[ -f "$dir/$ca/cert.pem" && -f "$dir/$ca/key.pem" ]] ||
      die "$dir: has no $ca/cert.pem and $ca/key.pem: not made by '$prog init' (run that first)"
    [[ "$(cert_pubkey "$dir/$ca/cert.pem")" == "$(key_pubkey "$dir/$ca/key.pem")" && -n "$(cert_pubkey "$dir/$ca/cert.pem")" ]] ||
      die "$dir/$ca: cert.pem and key.pem do not belong together (a different CA was put there?)"
  done
  [[ "$(cert_pubkey "$dir/identity_ca/cert.pem")" != "$(cert_pubkey "$dir/permissions_ca/cert.pem")" ]] ||
    die "$dir: the Identity CA and the Permissions CA are the same key: refused (CVE-2023-24010, docs/security.md)"
  ossl smime -verify -in "$dir/governance.p7s" -CAfile "$dir/permissions_ca/cert.pem" -out /dev/null
}

issue_identity() {
  local dir="$1" role="$2" name="$3"
  local out="$dir/identities/$name"
  [[ ! -e "$out" ]] || die "$out: exists already (an identity is issued once; remove it to issue it again)"
  local subject="CN=$name,OU=$role,O=AFEIS"
  make_cert "$out" "$dir/identity_ca" "/O=AFEIS/OU=$role/CN=$name" \
    "basicConstraints=critical,CA:FALSE
keyUsage=critical,digitalSignature,keyAgreement"
  permissions_xml "$name" "$role" "$subject" >"$out/permissions.xml"
  sign "$dir" "$out/permissions.xml" "$out/permissions.p7s"
  echo "$role" >"$out/role"
  echo "$prog: identity $name (role $role) in $out"
}

issue_web() {
  local dir="$1" name="$2"
  [[ "$name" =~ ^[A-Za-z0-9][A-Za-z0-9.:-]*$ ]] || die "--name: '$name': not an address or host name"
  local out="$dir/web/$name"
  [[ ! -e "$out" ]] || die "$out: exists already (remove it to issue it again)"
  local san="DNS:localhost,IP:127.0.0.1"
  if [[ "$name" =~ ^[0-9.]+$ || "$name" == *:* ]]; then san="IP:$name,$san"; else san="DNS:$name,$san"; fi
  mkdir -m 0700 -p "$dir/web"
  make_cert "$out" "$dir/web_ca" "/O=AFEIS/OU=web/CN=$name" \
    "basicConstraints=critical,CA:FALSE
keyUsage=critical,digitalSignature
extendedKeyUsage=serverAuth
subjectAltName=$san"
  echo "$prog: HTTPS certificate for $name in $out (install $dir/web_ca/cert.pem in the browser once)"
}

cmd_init() {
  [[ $# -eq 1 ]] || { usage >&2; exit 2; }
  local dir="$1"
  need_openssl
  if [[ -e "$dir" ]]; then
    [[ -d "$dir" ]] || die "$dir: exists and is not a directory"
    [[ ! -e "$dir/identity_ca" && ! -e "$dir/permissions_ca" ]] ||
      die "$dir: holds CAs already: use '$prog issue $dir --role ROLE --name NAME' to add identities"
    [[ -z "$(ls -A "$dir")" ]] || die "$dir: exists and is not empty (give a new or an empty directory)"
  fi
  mkdir -m 0700 -p "$dir"
  dir="$(cd "$dir" && pwd)"
  # The Permissions CA signs documents itself (S/MIME): digitalSignature.
  make_ca "$dir/identity_ca" "AFEIS Identity CA" keyCertSign,cRLSign
  make_ca "$dir/permissions_ca" "AFEIS Permissions CA" digitalSignature,keyCertSign,cRLSign
  make_ca "$dir/web_ca" "AFEIS Web CA" keyCertSign,cRLSign
  cp "$here/governance.xml" "$dir/governance.xml"
  chmod 0644 "$dir/governance.xml"
  sign "$dir" "$dir/governance.xml" "$dir/governance.p7s"
  mkdir -m 0700 "$dir/identities"
  issue_identity "$dir" recognizer camera-1
  issue_identity "$dir" interpreter interpreter
  issue_identity "$dir" vehicle sim-1
  issue_identity "$dir" vehicle vehicle-1
  issue_identity "$dir" vehicle bluerov-1
  issue_identity "$dir" console console
  issue_identity "$dir" recorder record
  issue_web "$dir" 127.0.0.1
  # The web console's ABORT token (--token-file): 32 random bytes, hex.
  (umask 077 && "$openssl" rand -hex 32 >"$dir/web-token")
  echo "$prog: made $dir (CA keys: $dir/*_ca/key.pem; keep them off the vehicle)"
}

cmd_issue() {
  [[ $# -ge 1 ]] || { usage >&2; exit 2; }
  local dir="$1" role="" name=""
  shift
  while [[ $# -gt 0 ]]; do
    case "$1" in
      --role) [[ $# -ge 2 ]] || die "--role: needs a value ($roles)"; role="$2"; shift 2 ;;
      --name) [[ $# -ge 2 ]] || die "--name: needs a value"; name="$2"; shift 2 ;;
      *) die "unknown argument '$1' (issue DIR --role ROLE --name NAME)" ;;
    esac
  done
  [[ -n "$role" ]] || die "issue: needs --role ($roles)"
  [[ -n "$name" ]] || die "issue: needs --name"
  [[ " $roles " == *" $role "* ]] || die "--role: '$role' is not one of: $roles"
  need_openssl
  [[ -d "$dir" ]] || die "$dir: no such directory (make it with '$prog init $dir')"
  dir="$(cd "$dir" && pwd)"
  check_cas "$dir"
  if [[ "$role" == web ]]; then
    issue_web "$dir" "$name"
  else
    check_name "$name" "--name"
    issue_identity "$dir" "$role" "$name"
  fi
}

case "${1:-}" in
  init) shift; cmd_init "$@" ;;
  issue) shift; cmd_issue "$@" ;;
  -h | --help | help) usage ;;
  "") usage >&2; exit 2 ;;
  *) die "unknown command '$1' (init or issue; --help)" ;;
esac
