"""--netns: every process of a run in a network namespace of its own, joined by a bridge.

Names are unique to the run (its PID): a switch namespace with the bridge, a hub namespace for
the obstacle process and the monitor, one per agent. Every namespace made is deleted by
delete_all(), whatever happened."""
import subprocess

HUB_ADDRESS = "10.201.2.1"


class NetnsError(RuntimeError):
    pass


def agent_address(ident):
    return f"10.201.1.{int(ident) + 1}"


class Namespaces:
    def __init__(self, tag):
        self.tag = tag
        self.made = []

    def _ip(self, *args):
        r = subprocess.run(["ip", *args], capture_output=True, text=True)
        if r.returncode != 0:
            raise NetnsError(f"ip {' '.join(args)}: {r.stderr.strip()}")

    def add(self, name):
        """`ip netns add NAME`, recorded for delete_all()."""
        self._ip("netns", "add", name)
        self.made.append(name)

    def make_switch(self):
        sw = f"{self.tag}-sw"
        self.add(sw)
        self._ip("-n", sw, "link", "set", "lo", "up")
        self._ip("-n", sw, "link", "add", "br0", "type", "bridge")
        self._ip("-n", sw, "link", "set", "br0", "up")

    def make(self, name, port, address):
        """A namespace joined to the bridge by a veth pair (PORT on the switch side, eth0 in it)."""
        sw = f"{self.tag}-sw"
        self.add(name)
        self._ip(
            "-n", sw, "link", "add", port, "type", "veth", "peer", "name", "eth0", "netns", name
        )
        self._ip("-n", sw, "link", "set", port, "master", "br0", "up")
        self._ip("-n", name, "link", "set", "lo", "up")
        self._ip("-n", name, "addr", "add", f"{address}/16", "dev", "eth0")
        self._ip("-n", name, "link", "set", "eth0", "up")
        self._ip("-n", name, "route", "add", "224.0.0.0/4", "dev", "eth0")

    def queue_agent_input(self, name):
        """Packets from the other agents go through NFQUEUE 0 (mader-netq: delay, loss,
        partition)."""
        r = subprocess.run(
            [
                "ip",
                "netns",
                "exec",
                name,
                "iptables-legacy",
                "-A",
                "INPUT",
                "-p",
                "udp",
                "-s",
                "10.201.1.0/24",
                "-j",
                "NFQUEUE",
                "--queue-num",
                "0",
                "--queue-bypass",
            ],
            capture_output=True,
            text=True,
        )
        if r.returncode != 0:
            raise NetnsError(f"iptables-legacy in {name}: {r.stderr.strip()}")

    def delete_all(self):
        for name in self.made:
            subprocess.run(["ip", "netns", "del", name], capture_output=True)
        self.made = []


def exec_in(name):
    """The argv prefix that runs a program in namespace `name` (none for None)."""
    return ["ip", "netns", "exec", name] if name else []
