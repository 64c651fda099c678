"""Private network namespaces, so that LCM multicast between processes stays on loopback.

Process tests (and anything else that runs exemplar-fw, exemplar-sim and a Python peer
together) put every participant into one fresh network namespace whose only interface
is `lo`, with the multicast route on it; LCM then uses URL LCM_URL (ttl=0) and no
packet can leave the machine, nor meet another test's traffic.

    with NetNamespace() as ns:
        fw = ns.popen(["build/bin/exemplar-fw", "--transport", "lcm", "--lcm-url", LCM_URL])
        lc = ns.lcm()               # an lcm.LCM whose sockets live in the namespace
        ...

How: a holder process `unshare -n sh -c 'ip link set lo up; ip route add 224.0.0.0/4
dev lo; ...; exec sleep'` owns the namespace. Commands start inside it through
`nsenter --net=/proc/PID/ns/net`; Python LCM objects are created while the calling
thread is switched into it with setns(2) and switched straight back (a socket stays in
the namespace it was created in). Needs CAP_SYS_ADMIN (root, or a user namespace);
`NetNamespace.available()` says whether it works here and why not.

From a shell: `python -m exemplar.procs.netns -- CMD ARGS...` runs CMD in a fresh namespace
(e.g. a shell script that starts the simulator, the firmware and the orchestrator).
"""
from __future__ import annotations

import contextlib
import ctypes
import os
import shutil
import subprocess
import sys
import threading

from exemplar.procs.process import ChildGroup, stop_process

LCM_URL = "udpm://239.255.76.67:7667?ttl=0"


def lcm_tool(name: str) -> str:
    """The LCM wheel's own binary (lcm-logger, lcm-gen, ...), not the .venv/bin
    console script: that is a Python wrapper that runs the binary as its child,
    so terminating it left the binary running (measured: 214 lcm-logger
    processes left behind by a day of closed-loop runs)."""
    import lcm

    path = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(lcm.__file__))), "bin", name)
    if not os.path.exists(path):
        raise NetnsError(f"{name} not found in the LCM wheel ({path})")
    return path


CLONE_NEWNET = 0x40000000
_SETUP = "ip link set lo up && ip route add 224.0.0.0/4 dev lo && echo ready && exec sleep 2147483647"

_libc = ctypes.CDLL(None, use_errno=True)
_setns_lock = threading.Lock()
_available: tuple[bool, str] | None = None


class NetnsError(RuntimeError):
    """The namespace could not be made or entered; the message says which step failed."""


def _setns(fd: int) -> None:
    if _libc.setns(fd, CLONE_NEWNET) != 0:
        err = ctypes.get_errno()
        raise NetnsError(f"setns(CLONE_NEWNET) failed: {os.strerror(err)}")


class NetNamespace(ChildGroup):
    """A private network namespace (loopback + multicast route) owned by a holder process."""

    def __init__(self, timeout: float = 5.0):
        for tool in ("unshare", "nsenter", "ip"):
            if not shutil.which(tool):
                raise NetnsError(f"`{tool}` not found (Debian: util-linux, iproute2)")
        self._holder = subprocess.Popen(["unshare", "-n", "sh", "-c", _SETUP], stdout=subprocess.PIPE,
                                        stderr=subprocess.PIPE, text=True)
        ready = _readline(self._holder.stdout, timeout)
        if ready.strip() != "ready":
            self._holder.kill()  # at once: it never became ready
            _, err = self._holder.communicate(timeout=timeout)
            raise NetnsError(f"could not create a network namespace with `unshare -n` "
                             f"(exit {self._holder.returncode}): {err.strip() or 'no output'}")
        self.pid = self._holder.pid
        self.path = f"/proc/{self.pid}/ns/net"
        ChildGroup.__init__(self)

    @staticmethod
    def available() -> tuple[bool, str]:
        """(True, "") if a namespace can be made and entered here, else (False, why)."""
        global _available
        if _available is None:
            try:
                with NetNamespace() as ns, ns.entered():
                    pass
                _available = (True, "")
            except (NetnsError, OSError) as e:
                _available = (False, str(e))
        return _available

    # -- processes -----------------------------------------------------------------
    def command(self, argv) -> list[str]:
        """argv prefixed so that it runs inside the namespace."""
        return ["nsenter", f"--net={self.path}", "--", *map(str, argv)]

    # -- this process's sockets -------------------------------------------------------
    @contextlib.contextmanager
    def entered(self):
        """Switches the calling thread into the namespace for the block (sockets made here stay there)."""
        with _setns_lock:
            own = os.open("/proc/thread-self/ns/net", os.O_RDONLY)
            target = os.open(self.path, os.O_RDONLY)
            try:
                _setns(target)
                try:
                    yield self
                finally:
                    _setns(own)
            finally:
                os.close(target)
                os.close(own)

    def lcm(self, url: str = LCM_URL, subscriptions=()):
        """An lcm.LCM inside the namespace. Subscribe inside too (LCM may open its receive socket
        lazily): pass (channel, handler) pairs, or call subscribe within `with ns.entered():`."""
        import lcm

        with self.entered():
            lc = lcm.LCM(url)
            for channel, handler in subscriptions:
                lc.subscribe(channel, handler)
            lc.fileno()  # make sure the receive side exists now
        return lc

    # -- teardown ------------------------------------------------------------------
    def close(self, timeout: float = 3.0) -> None:
        self.stop_children(timeout)
        stop_process(self._holder, timeout)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _readline(stream, timeout: float) -> str:
    out: list[str] = []
    t = threading.Thread(target=lambda: out.append(stream.readline()), daemon=True)
    t.start()
    t.join(timeout)
    return out[0] if out else ""


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "--":
        argv = argv[1:]
    if not argv or argv[0] in ("-h", "--help"):
        print("usage: python -m exemplar.procs.netns -- CMD [ARGS...]\n"
              f"Runs CMD in a fresh network namespace (loopback only, multicast routed to lo);\n"
              f"use LCM URL {LCM_URL}.")
        return 0 if argv else 2
    try:
        with NetNamespace() as ns:
            return ns.run(argv).returncode
    except NetnsError as e:
        print(f"exemplar.procs.netns: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
