"""`mader credentials DIR --agents N [--extra NAME]...`: the credentials of secure runs
(docs/security.md), made with openssl in DIR when they are not there yet (a second call is quick
and changes nothing):

  ca.pem, ca.key            the project CA: it signs the identities and the documents
  governance.p7s            the domain's rules, S/MIME-signed by the CA
  NAME/cert.pem, NAME/key.pem, NAME/permissions.p7s
                            an identity and what it may do, for NAME in agent0 .. agent{N-1},
                            obstacles, monitor, goal, hostile and every --extra NAME

Every identity may subscribe to everything and publish only in the DDS partition named after it
(agent7 publishes in "agent7"): the receivers take a sample for agent 7 only from there. Keys are
EC P-256, certificates valid for 10 years; $MADER_DATA_PROTECTION (SIGN or ENCRYPT, the default)
is the payloads' protection. Nothing here is meant to be committed."""
import argparse
import concurrent.futures
import fcntl
import glob
import os
import re
import shutil
import subprocess
import sys

ORG = "mader-dds"
FIXED = ("obstacles", "monitor", "goal", "hostile")
DOMAINS = "<domains><id_range><min>0</min><max>230</max></id_range></domains>"

GOVERNANCE = """<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      {domains}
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
          <data_protection_kind>{protection}</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
"""

PERMISSIONS = """<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="{name}">
      <subject_name>CN={name},O={org}</subject_name>
      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2100-01-01T00:00:00</not_after></validity>
      <allow_rule>
        {domains}
        <publish>
          <topics><topic>*</topic></topics>
          <partitions><partition>{name}</partition></partitions>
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
"""


class CredentialsError(RuntimeError):
    pass


def register(sub):
    p = sub.add_parser(
        "credentials",
        help="the credentials of secure runs (openssl)",
        description=__doc__,
    )
    p.add_argument("dir", metavar="DIR")
    p.add_argument("--agents", required=True, type=_count, metavar="N")
    p.add_argument("--extra", action="append", default=[], type=_extra, metavar="NAME")
    p.set_defaults(func=lambda a: make(a.dir, a.agents, a.extra))


def _count(text):
    if not re.fullmatch(r"[0-9]+", text):
        raise argparse.ArgumentTypeError(f"'{text}': an integer is required")
    return int(text)


def _extra(text):
    if not re.fullmatch(r"[a-z][a-z0-9_]*", text):
        raise argparse.ArgumentTypeError(f"'{text}': lower-case letters, digits and _ only")
    return text


def _openssl(*args, stdin=None):
    r = subprocess.run(["openssl", *args], capture_output=True, text=True, input=stdin)
    if r.returncode != 0:
        raise CredentialsError(f"openssl {args[0]}: {r.stderr.strip()}")
    return r.stdout


def make(folder, agents, extras=()):
    """Makes what is missing in `folder`; 0 when done, 2 on bad use, 1 when something failed."""
    if not shutil.which("openssl"):
        print(
            "mader credentials: needs openssl (launch-scripts/deps.sh installs it)", file=sys.stderr
        )
        return 2
    protection = os.environ.get("MADER_DATA_PROTECTION") or "ENCRYPT"
    if protection not in ("SIGN", "ENCRYPT"):
        print(
            f"mader credentials: MADER_DATA_PROTECTION must be SIGN or ENCRYPT, got '{protection}'",
            file=sys.stderr,
        )
        return 2
    os.makedirs(folder, exist_ok=True)
    folder = os.path.abspath(folder)
    # One maker at a time: runs started side by side share the folder.
    with open(os.path.join(folder, ".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            _make_ca(folder)
            _make_governance(folder, protection)
            names = [f"agent{k}" for k in range(agents)] + list(FIXED) + list(extras)
            with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
                for f in [pool.submit(_identity, folder, n) for n in names]:
                    f.result()
        except CredentialsError as e:
            print(
                f"mader credentials: could not make every identity in {folder}: {e}",
                file=sys.stderr,
            )
            return 1
    return 0


def _commit(path):
    """Writes a file atomically: PATH.tmp becomes PATH."""
    os.replace(path + ".tmp", path)


def _nonempty(*paths):
    return all(os.path.isfile(p) and os.path.getsize(p) > 0 for p in paths)


def _ca_pair_ok(folder):
    """The CA's key and certificate exist and belong together."""
    pem, key = os.path.join(folder, "ca.pem"), os.path.join(folder, "ca.key")
    if not _nonempty(pem, key):
        return False
    try:
        return _openssl("x509", "-in", pem, "-noout", "-pubkey") == _openssl(
            "pkey", "-in", key, "-pubout"
        )
    except CredentialsError:
        return False


def _make_ca(folder):
    if _ca_pair_ok(folder):
        return
    for name in ("agent*", *FIXED, "governance*"):
        for path in glob.glob(os.path.join(folder, name)):
            shutil.rmtree(path) if os.path.isdir(path) else os.remove(path)
    key, pem = os.path.join(folder, "ca.key"), os.path.join(folder, "ca.pem")
    _openssl("ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", key + ".tmp")
    _openssl(
        "req",
        "-x509",
        "-new",
        "-key",
        key + ".tmp",
        "-sha256",
        "-days",
        "3650",
        "-subj",
        f"/O={ORG}/CN={ORG} CA",
        "-out",
        pem + ".tmp",
    )
    os.chmod(key + ".tmp", 0o600)
    _commit(key)
    _commit(pem)
    # A new CA: every identity has to be made again.
    for path in glob.glob(os.path.join(folder, "*", "permissions.p7s")):
        os.remove(path)


def _sign(folder, src, dst):
    """S/MIME (clear text, as the DDS Security plugins read it), signed by the CA."""
    _openssl(
        "smime",
        "-sign",
        "-in",
        src,
        "-text",
        "-out",
        dst + ".tmp",
        "-signer",
        os.path.join(folder, "ca.pem"),
        "-inkey",
        os.path.join(folder, "ca.key"),
    )
    _commit(dst)


def _make_governance(folder, protection):
    """Nobody joins without an identity of this CA; discovery, liveliness and every topic's
    metadata are signed, the payloads encrypted (or signed), and reading and writing a topic
    needs the permission for it."""
    p7s = os.path.join(folder, "governance.p7s")
    if _nonempty(p7s):
        return
    xml = os.path.join(folder, "governance.xml")
    with open(xml, "w", encoding="utf-8") as f:
        f.write(GOVERNANCE.format(domains=DOMAINS, protection=protection))
    _sign(folder, xml, p7s)


def _identity(folder, name):
    d = os.path.join(folder, name)
    cert, key, perm = (os.path.join(d, x) for x in ("cert.pem", "key.pem", "permissions.p7s"))
    if _nonempty(cert, key, perm):
        return
    os.makedirs(d, exist_ok=True)
    _openssl("ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", key + ".tmp")
    os.chmod(key + ".tmp", 0o600)
    csr = os.path.join(d, "req.csr")
    _openssl("req", "-new", "-key", key + ".tmp", "-subj", f"/O={ORG}/CN={name}", "-out", csr)
    serial = "0x" + os.urandom(8).hex()
    _openssl(
        "x509",
        "-req",
        "-in",
        csr,
        "-CA",
        os.path.join(folder, "ca.pem"),
        "-CAkey",
        os.path.join(folder, "ca.key"),
        "-set_serial",
        serial,
        "-days",
        "3650",
        "-sha256",
        "-out",
        cert + ".tmp",
    )
    os.remove(csr)
    _commit(key)
    _commit(cert)
    xml = os.path.join(d, "permissions.xml")
    with open(xml, "w", encoding="utf-8") as f:
        f.write(PERMISSIONS.format(name=name, org=ORG, domains=DOMAINS))
    _sign(folder, xml, perm)
