"""Isolation of runs on LCM without root (issue 12 item 5; exemplar.procs.isolation):
url isolation's port reservation, two url-isolated firmwares that never hear each
other, and the closed loop run by an unprivileged user, two at once.

As root the closed-loop test drops to uid/gid 65534 (setpriv --clear-groups), so
that network namespaces are out of reach and `auto` must pick url isolation; as an
ordinary user it runs as it is. The unprivileged user must read the build tree and
the .venv; where the .venv's interpreter lives in a folder it cannot enter (pyenv
under /root), a throwaway venv of the system Python of the same version is made
whose one .pth adds the project .venv's site-packages.
"""
import json
import os
import pathlib
import shutil
import socket
import subprocess
import sys
import tempfile
import time

import pytest

from exemplar.procs.isolation import PORT_BASE, PORT_SLOTS, IsolationError, isolate, reserve_port, runtime_dir

ROOT = pathlib.Path(__file__).resolve().parents[2]
NOBODY = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"]


def test_url_isolation_reserves_distinct_ports_and_gives_them_back():
    a, b = isolate("url"), isolate("url")
    try:
        assert a.port != b.port and a.url != b.url
        for iso in (a, b):
            assert iso.url.startswith("udpm://239.255.") and iso.url.endswith("?ttl=0")
            assert PORT_BASE <= iso.port < PORT_BASE + PORT_SLOTS and iso.lock_path.exists()
        port = a.port
    finally:
        a.close()
        b.close()
    assert not a.lock_path.exists()
    c = isolate("url")  # the port given back is the first free one again
    try:
        assert c.port == port
        # a port some socket is bound to (another user's run, another program) is skipped
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            nxt, fd, path = reserve_port(runtime_dir())
            os.close(fd)
            path.unlink()
            s.bind(("", nxt))
            d = isolate("url")
            assert d.port not in (nxt, c.port)
            d.close()
        finally:
            s.close()
    finally:
        c.close()


def test_bad_isolation_mode_is_refused_by_name():
    with pytest.raises(IsolationError, match="not one of auto, netns, url"):
        isolate("vlan")


def test_two_url_isolated_firmwares_never_hear_each_other(fw):
    """Each firmware answers only the commands sent on its own URL, and each listener hears only
    its own firmware's statuses."""
    from exemplar.run.fw_upload import FirmwareLink, FirmwareProcess

    with isolate("url") as a, isolate("url") as b:
        fws = [FirmwareProcess(fw, ["--transport", "lcm", "--lcm-url", iso.url, "--no-realtime"], ns=iso) for iso in (a, b)]
        try:
            la, lb = FirmwareLink(a.lcm()), FirmwareLink(b.lcm())
            la.wait_alive(5), lb.wait_alive(5)
            sa = la.command("reset")
            lb.pump(0.5)  # b's firmware did not get a's command; b's listener did not hear a's firmware
            assert sa.last_command_sequence == la._sequence
            assert lb.status.last_command_sequence != la._sequence
            sb = lb.command("reset")
            la.pump(0.3)
            assert sb.last_command_sequence == lb._sequence and la.status.last_command_sequence == la._sequence
        finally:
            for f in fws:
                f.close()


def _unprivileged_python(tmp: pathlib.Path) -> list[str]:
    """A Python the unprivileged user can run with the project's packages (see the top of the file)."""
    exe = os.path.realpath(sys.executable)
    if os.getuid() != 0 or subprocess.run([*NOBODY, "test", "-x", exe]).returncode == 0:
        return [sys.executable]
    system = shutil.which(f"python{sys.version_info.major}.{sys.version_info.minor}", path="/usr/bin:/bin")
    if not system:
        pytest.fail(f"{exe} is not reachable by uid 65534 and there is no system python"
                    f"{sys.version_info.major}.{sys.version_info.minor} to stand in", pytrace=False)
    venv = tmp / "venv"
    subprocess.run([system, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=60)
    site = next(venv.glob("lib/python*/site-packages"))
    import sysconfig
    (site / "exemplar-project.pth").write_text(f"import site; site.addsitedir({sysconfig.get_paths()['purelib']!r})\n")
    return [str(venv / "bin" / "python")]


def test_closed_loop_runs_unprivileged_two_at_once_on_their_own_urls():
    """Two closed loops in parallel as an ordinary user (isolation auto: no namespace can be made, so
    each gets an LCM URL of its own): both succeed, on distinct URLs, each log holding one run only (one of them
    recorded by lcm-logger, the other by the simulator itself, --record truth)."""
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="exemplar-unprivileged-"))
    try:
        python = _unprivileged_python(tmp)
        drop = NOBODY if os.getuid() == 0 else []
        if drop:
            os.chmod(tmp, 0o755)
            for p in (tmp / "a", tmp / "b"):
                p.mkdir()
                os.chown(p, 65534, 65534)
        env = {k: v for k, v in os.environ.items() if k not in ("XDG_RUNTIME_DIR",)}
        env["HOME"] = str(tmp)
        runs = [subprocess.Popen([*drop, *python, "-m", "exemplar.run", str(ROOT / "data/demonstration.json"),
                                  str(ROOT / "data/targets/box-30x52.json"), "--no-plots", "--isolation", "auto",
                                  "--out", str(tmp / name), *extra], cwd=str(tmp), env=env, stdout=subprocess.PIPE,
                                 stderr=subprocess.STDOUT, text=True)
                for name, extra in (("a", []), ("b", ["--record", "truth"]))]  # b: no logger, the simulator's own log
        outs = [r.communicate(timeout=240)[0] for r in runs]
        urls = []
        for name, r, out in zip("ab", runs, outs):
            assert r.returncode == 0, out[-3000:]
            assert "Traceback" not in out
            line = next((l for l in out.splitlines() if "isolation, LCM udpm://" in l), None)
            assert line is not None, out[-2000:]
            urls.append(line.split("LCM ", 1)[1].strip())
            if drop:
                assert "url isolation" in line, line
            result = json.loads((tmp / name / "result.json").read_text())
            assert result["success"] is True
            steps = result["timing"]["sim"]["steps"]
            import lcm
            from exemplar_lcm.exemplar import sim_truth_t
            truth = [sim_truth_t.decode(ev.data).step for ev in lcm.EventLog(str(tmp / name / "run.lcm"), "r")
                     if ev.channel == "EXEMPLAR_SIM_TRUTH"]
            # one run's truth: each step once (step 0 is republished while the simulator waits), none
            # beyond this run's count: no second simulator's stream mixed in
            later = [k for k in truth if k > 0]
            # (most of them: under load a log lacks some, 8,189 of 9,220 steps in one of the two in a
            # make test-all beside a fuzzer at nice 19)
            assert len(later) == len(set(later)) and max(later) <= steps and len(later) > 0.5 * steps
        assert urls[0] != urls[1]
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def test_the_host_filter_passes_only_the_channels_asked_for():
    """exemplar.procs.lcm_filter (the host's kernel-side filter; exemplar-fw and exemplar-sim use
    the same program in C, lcmtypes/filter): the others never reach the process."""
    import select

    from exemplar.procs.lcm_filter import only_channels

    with isolate("url") as iso:
        rx, tx, got = iso.lcm(), iso.lcm(), []
        names = ("EXEMPLAR_FW_STATUS", "EXEMPLAR_FW_STATUSX", "EXEMPLAR_JOINT_STATE", "EXEMPLAR_SIM_TIMING", "A", "AB")
        for c in names:
            rx.subscribe(c, lambda ch, data: got.append(ch))
        # every receive socket of this process on that URL gets it (here rx's and tx's)
        assert only_channels(rx, iso.url, ["EXEMPLAR_FW_STATUS", "EXEMPLAR_SIM_TIMING", "A"]) == 2
        for c in names:
            tx.publish(c, b"x" * 40)
        end = time.monotonic() + 0.5
        while time.monotonic() < end:
            if select.select([rx.fileno()], [], [], 0.05)[0]:
                rx.handle()
        assert sorted(got) == ["A", "EXEMPLAR_FW_STATUS", "EXEMPLAR_SIM_TIMING"]
