"""How a run's processes are kept apart from every other run's LCM traffic: the one
place the closed-loop link, the trials and the process tests ask for it.

    with isolate("auto") as iso:          # "auto", "netns" or "url"
        fw = iso.popen([FW, "--lcm-url", iso.url, ...])
        lc = iso.lcm()                     # an lcm.LCM on iso.url, where the processes are
        with iso.entered(): lc.subscribe(...)

Two kinds, one interface (url, popen, run, command, entered, lcm, close):
- netns: a private network namespace (exemplar.procs.netns: `unshare -n`, needs
  root or CAP_SYS_ADMIN); every process of the run is inside it, LCM uses the
  fixed URL udpm://239.255.76.67:7667?ttl=0 there, and nothing outside can hear it.
- url: no namespace; the run gets an LCM URL of its own,
  udpm://239.255.<a>.<b>:<port>?ttl=0. ttl=0 keeps every packet on this host.
  The port is what keeps runs apart: on Linux a UDP socket bound to a port receives
  every group joined on that port (IP_MULTICAST_ALL), so two runs on one port hear
  each other whatever their groups. The port is reserved with an flock(2) on
  <runtime dir>/lcm-port-<port>.lock ($XDG_RUNTIME_DIR/exemplar when it is this
  user's, else /tmp/exemplar-<uid>, mode 0700) for as long as the run holds it; the
  kernel drops the lock when the holder exits, however it exits. Ports bound by
  anyone (/proc/net/udp, udp6: other users' runs, other programs) are skipped, and
  each user starts the search at a place of their own (uid), so two users seldom
  meet. Before handing out the URL a probe message is sent and must come back:
  without a multicast route it cannot, and the error names the `ip route` line
  that fixes it.
`auto` is netns when NetNamespace.available() (root, or where unshare -n is
allowed), else url.

From a shell: `python -m exemplar.procs.isolation [--isolation MODE] -- CMD ...` runs
CMD isolated with LCM_DEFAULT_URL set to the run's URL (LCM's default for
programs given no URL); `--check` says which kind `auto` picks here and why.
"""
from __future__ import annotations

import argparse
import contextlib
import errno
import fcntl
import os
import pathlib
import select
import shutil
import stat
import subprocess
import sys
import tempfile
import time

from exemplar.procs.netns import LCM_URL as NETNS_URL, NetNamespace, NetnsError
from exemplar.procs.process import ChildGroup

MODES = ("auto", "netns", "url")
PORT_BASE = 17100   # url isolation's ports: PORT_BASE .. PORT_BASE + PORT_SLOTS - 1
PORT_SLOTS = 1000   # (7667, LCM's default, is outside: a run never shares a port with an un-isolated LCM)
PROBE_CHANNEL = "EXEMPLAR_ISOLATION_PROBE"


class IsolationError(RuntimeError):
    """No isolation of the asked kind can be had here; the message says why and what would fix it."""


class Isolation(ChildGroup):
    """What the links and tests use: the run's LCM URL and its processes."""

    kind = "?"
    url = ""

    def describe(self) -> str:
        return f"{self.kind} isolation, LCM {self.url}"

    # -- processes: ChildGroup's popen / run (command: argv as is) -------------------

    # -- this process's sockets -------------------------------------------------------
    @contextlib.contextmanager
    def entered(self):
        """Sockets made in this block are inside the isolation (a namespace switch, or nothing)."""
        yield self

    def lcm(self, url: str | None = None, subscriptions=()):
        """An lcm.LCM on the run's URL (or `url`), inside the isolation, its receive side open now."""
        import lcm

        with self.entered():
            lc = lcm.LCM(url or self.url)
            for channel, handler in subscriptions:
                lc.subscribe(channel, handler)
            lc.fileno()
        return lc

    # -- teardown ------------------------------------------------------------------
    def close(self, timeout: float = 3.0) -> None:
        self.stop_children(timeout)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class NetnsIsolation(Isolation):
    """A private network namespace (exemplar.procs.netns) around every process of the run."""

    kind = "netns"
    url = NETNS_URL

    def __init__(self):
        super().__init__()
        try:
            self.ns = NetNamespace()
        except (NetnsError, OSError) as e:
            raise IsolationError(f"netns isolation: {e}") from e

    def command(self, argv):
        return self.ns.command(argv)

    def entered(self):
        return self.ns.entered()

    def close(self, timeout: float = 3.0) -> None:
        super().close(timeout)
        self.ns.close(timeout)


class UrlIsolation(Isolation):
    """A multicast port (and group) of the run's own, reserved by a lock file; ttl=0."""

    kind = "url"

    def __init__(self, probe_s: float = 1.0):
        super().__init__()
        self.lock_dir = runtime_dir()
        self.port, self._lock_fd, self.lock_path = reserve_port(self.lock_dir)
        slot = self.port - PORT_BASE
        self.group = f"239.255.{100 + slot // 256}.{slot % 256}"
        self.url = f"udpm://{self.group}:{self.port}?ttl=0"
        try:
            probe(self.url, probe_s)
        except BaseException:
            self.release()
            raise

    def release(self) -> None:
        """Gives the port back (also done by the kernel if this process dies)."""
        if self._lock_fd is not None:
            with contextlib.suppress(OSError):
                os.unlink(self.lock_path)  # while still locked: no one else holds this file
            os.close(self._lock_fd)
            self._lock_fd = None

    def close(self, timeout: float = 3.0) -> None:
        super().close(timeout)
        self.release()


def netns_available() -> tuple[bool, str]:
    return NetNamespace.available()


def choose(mode: str = "auto") -> tuple[str, str]:
    """(kind, why) for `mode`: the kind isolate(mode) makes and a sentence on why; IsolationError
    when netns is asked for and not available here."""
    if mode not in MODES:
        raise IsolationError(f"--isolation: {mode!r} is not one of {', '.join(MODES)}")
    if mode == "url":
        return "url", "asked for"
    ok, why = netns_available()
    if mode == "netns" and not ok:
        raise IsolationError(f"--isolation netns: no network namespace here ({why}); "
                             "--isolation url (or auto) runs without one")
    if mode == "netns":
        return "netns", "asked for"
    return ("netns", "network namespaces work here") if ok else ("url", f"no network namespace: {why}")


def isolate(mode: str = "auto") -> Isolation:
    """A new isolation of kind `mode` (auto: netns where available, else url); IsolationError if none."""
    kind, _ = choose(mode)
    return NetnsIsolation() if kind == "netns" else UrlIsolation()


# -- the url kind's parts ---------------------------------------------------------------
def runtime_dir() -> pathlib.Path:
    """This user's private folder for the port locks: $XDG_RUNTIME_DIR/exemplar when that folder
    is this user's (not another's inherited through the environment), else /tmp/exemplar-<uid>."""
    uid = os.getuid()
    xdg = os.environ.get("XDG_RUNTIME_DIR")
    if xdg:
        with contextlib.suppress(OSError):
            st = os.stat(xdg)
            if st.st_uid == uid and os.access(xdg, os.W_OK | os.X_OK):
                return _own_dir(pathlib.Path(xdg) / "exemplar")
    return _own_dir(pathlib.Path(tempfile.gettempdir()) / f"exemplar-{uid}")


def _own_dir(d: pathlib.Path) -> pathlib.Path:
    try:
        d.mkdir(mode=0o700, exist_ok=True)
        st = os.lstat(d)
    except OSError as e:
        raise IsolationError(f"url isolation: cannot make the port-lock folder {d}: {e.strerror}") from e
    if not stat.S_ISDIR(st.st_mode) or st.st_uid != os.getuid():
        raise IsolationError(f"url isolation: {d} is not a folder of this user's (uid {os.getuid()}); "
                             "remove it or set XDG_RUNTIME_DIR to a folder of your own")
    return d


def bound_udp_ports() -> set[int]:
    """Local UDP ports any socket of this network namespace is bound to (any user's)."""
    ports: set[int] = set()
    for name in ("/proc/net/udp", "/proc/net/udp6"):
        with contextlib.suppress(OSError):
            with open(name) as f:
                next(f, None)
                for line in f:
                    fields = line.split()
                    if len(fields) > 1 and ":" in fields[1]:
                        ports.add(int(fields[1].rsplit(":", 1)[1], 16))
    return ports


def reserve_port(lock_dir: pathlib.Path) -> tuple[int, int, pathlib.Path]:
    """(port, fd of its held lock, lock path): the first port from this user's starting place that
    no socket is bound to and whose lock file is not held; IsolationError when all are taken."""
    busy = bound_udp_ports()
    start = (os.getuid() * 97) % PORT_SLOTS
    for i in range(PORT_SLOTS):
        port = PORT_BASE + (start + i) % PORT_SLOTS
        if port in busy:
            continue
        path = lock_dir / f"lcm-port-{port}.lock"
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o600)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            os.close(fd)
            if e.errno in (errno.EWOULDBLOCK, errno.EAGAIN):
                continue
            raise IsolationError(f"url isolation: cannot lock {path}: {e.strerror}") from e
        # A holder that unlinked the file after we opened it: ours is a stale name, try the next.
        if os.fstat(fd).st_ino != _ino(path):
            os.close(fd)
            continue
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        return port, fd, path
    raise IsolationError(f"url isolation: all {PORT_SLOTS} ports {PORT_BASE}-{PORT_BASE + PORT_SLOTS - 1} are "
                         f"in use or reserved (locks in {lock_dir})")


def _ino(path) -> int:
    try:
        return os.stat(path).st_ino
    except OSError:
        return -1


def probe(url: str, timeout_s: float = 1.0) -> None:
    """Sends one message on url and waits for it to come back (multicast loopback);
    IsolationError saying what would fix it when it does not."""
    import lcm

    group = url.split("//", 1)[-1].split(":", 1)[0]
    if shutil.which("ip"):  # said first, before LCM prints its own longer advice on stderr
        r = subprocess.run(["ip", "route", "get", group], capture_output=True, text=True)
        if r.returncode != 0:
            raise IsolationError(f"url isolation: no route for {url}. {route_hint(url)}")
    try:
        lc = lcm.LCM(url)
        lc.fileno()
    except Exception as e:  # LCM raises a bare exception ("LCM initialization failed")
        raise IsolationError(f"url isolation: LCM cannot open {url}: {e}. {route_hint(url)}") from e
    got: list[bytes] = []
    token = os.urandom(8)
    lc.subscribe(PROBE_CHANNEL, lambda ch, data: got.append(data))
    try:
        lc.publish(PROBE_CHANNEL, token)
    except Exception as e:
        raise IsolationError(f"url isolation: cannot send on {url}: {e}. {route_hint(url)}") from e
    end = time.monotonic() + timeout_s
    while token not in got:
        left = end - time.monotonic()
        if left <= 0:
            raise IsolationError(f"url isolation: a message sent on {url} did not come back within "
                                 f"{timeout_s:g} s (multicast loopback). {route_hint(url)}")
        if select.select([lc.fileno()], [], [], left)[0]:
            lc.handle()


def route_hint(url: str) -> str:
    """What `ip route get GROUP` says, and the line that would route multicast on this host."""
    group = url.split("//", 1)[-1].split(":", 1)[0]
    fix = "ip route add 224.0.0.0/4 dev lo"
    if not shutil.which("ip"):
        return f"Is there a multicast route? As root, `{fix}` adds one (keeps multicast on this host)."
    r = subprocess.run(["ip", "route", "get", group], capture_output=True, text=True)
    said = (r.stdout or r.stderr).strip().splitlines()
    said = said[0] if said else f"exit {r.returncode}"
    if r.returncode != 0:
        return f"`ip route get {group}`: {said}: no route for multicast; as root, `{fix}` adds one."
    return (f"`ip route get {group}`: {said}. If that interface does not loop multicast back, as root "
            f"`{fix}` routes it on loopback; or run as root (netns isolation).")


# -- command line ---------------------------------------------------------------------------
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m exemplar.procs.isolation", allow_abbrev=False,
                                 description="Runs a command isolated for LCM (LCM_DEFAULT_URL set to the run's URL), "
                                             "or says which isolation `auto` picks here.")
    ap.add_argument("--isolation", choices=MODES, default="auto",
                    help="netns: a private network namespace (root); url: an LCM URL and port of the run's own; "
                         "auto: netns where available, else url")
    ap.add_argument("--check", action="store_true", help="only say which isolation would be used and why, and try it")
    ap.add_argument("cmd", nargs=argparse.REMAINDER, help="-- CMD [ARGS...]")
    a = ap.parse_args(argv)
    cmd = a.cmd[1:] if a.cmd[:1] == ["--"] else a.cmd
    try:
        kind, why = choose(a.isolation)
        with isolate(kind) as iso:
            if a.check or not cmd:
                print(f"{iso.describe()} ({why})")
                return 0 if a.check else 2
            env = {**os.environ, "LCM_DEFAULT_URL": iso.url}
            return iso.run(cmd, env=env).returncode
    except IsolationError as e:
        print(f"exemplar.procs.isolation: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
