"""exemplar.canbus.cycle_periods: the firmware's cycle periods from a candump -L log's
SERVO_TORSO receive times (what a real-time CAN run's result.json reports as
timing["cycle_periods"]), on a log written here with known periods."""
import json
import subprocess
import sys

import pytest

from exemplar.canbus.cycle_periods import period_stats, servo_stamps


def write_log(path, periods_us, t0=1700000000.0, lose=()):
    """A candump -L log: SERVO_TORSO on vcan0 (seq = cycle mod 256) after each period, with a
    FEEDBACK frame and a SERVO_TORSO on vcan5 (another run's torso bus) between; cycles in `lose`
    left out (frames candump lost)."""
    lines, t = [], t0
    for k, p in enumerate([0] + list(periods_us)):
        t += p * 1e-6
        if k not in lose:
            lines.append(f"({t:.6f}) vcan0 001##1{k % 256:02X}01000000000000")
        lines.append(f"({t + 2e-4:.6f}) vcan0 029##1{k % 256:02X}00112233445566")
        lines.append(f"({t + 3e-4:.6f}) vcan5 001##1{(k + 7) % 256:02X}01000000000000")
    path.write_text("\n".join(lines) + "\n")


def test_periods_errors_and_late_cycles(tmp_path):
    periods = [1000] * 996 + [1100, 900, 2500, 1000]  # one cycle 1.5 ms late: more than one period
    write_log(tmp_path / "c.log", periods)
    ts, seq = servo_stamps(tmp_path / "c.log", "vcan0")
    assert len(ts) == 1001 and list(seq[:3]) == [0, 1, 2] and seq[300] == 300 % 256
    st = period_stats(ts, seq)
    assert st["periods"] == 1000 and st["lost_intervals"] == 0
    assert st["period_error_us_p50"] == pytest.approx(0, abs=2)
    assert st["period_error_us_max"] == pytest.approx(1500, abs=2)
    assert st["late_cycles"] == 1 and st["late_fraction"] == pytest.approx(1e-3)
    # p99 over 1000 errors of which 3 are large: still the small ones
    assert st["period_error_us_p99"] < 5


def test_a_lost_frame_is_not_a_long_period_and_the_window_cuts(tmp_path):
    write_log(tmp_path / "c.log", [1000] * 600, lose={300})
    ts, seq = servo_stamps(tmp_path / "c.log", "vcan0")
    st = period_stats(ts, seq)
    assert st["lost_intervals"] == 1 and st["periods"] == 598 and st["late_cycles"] == 0
    assert st["period_error_us_max"] < 5
    part = period_stats(ts, seq, t_from=ts[100], t_to=ts[200])
    assert part["frames"] == 101 and part["periods"] == 100


def test_the_command_line_prints_json(tmp_path):
    write_log(tmp_path / "c.log", [1000, 1000, 3000, 1000])
    r = subprocess.run([sys.executable, "-m", "exemplar.canbus.cycle_periods", str(tmp_path / "c.log"), "--json"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    st = json.loads(r.stdout)
    assert st["periods"] == 4 and st["late_cycles"] == 1 and st["period_error_us_max"] == pytest.approx(2000, abs=2)
    r = subprocess.run([sys.executable, "-m", "exemplar.canbus.cycle_periods", str(tmp_path / "c.log"), "--iface", "vcan3"],
                       capture_output=True, text=True)
    assert r.returncode == 1 and "fewer than 2 SERVO_TORSO frames on vcan3" in r.stderr
