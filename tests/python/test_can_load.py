"""Bus load at the 1 kHz cycle from the DBC's schedule: every bus under its limit,
worst-case bit stuffing counted (python/exemplar/canbus/bus_load.py)."""
import pathlib

import pytest

from exemplar.canbus import bus_load as can_load

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def db():
    return can_load.load_db()


def test_every_bus_is_under_the_limit(db):
    cfg = can_load.bus_config(db)
    assert cfg["limit_percent"] == 50
    loads = can_load.bus_loads(db)
    assert set(loads) == set(cfg["buses"])
    for bus, v in loads.items():
        assert v["load"] * 100 < cfg["limit_percent"], f"bus {bus}: {v['load'] * 100:.1f}% >= {cfg['limit_percent']}%"
    assert can_load.main([]) == 0


def test_worst_case_frame_lengths():
    assert can_load.classic_bits(8) == 135  # 7,407 frames/s fill 1 Mbit/s
    assert can_load.classic_bits(0) == 55
    # CAN FD, 8 bytes: 34 arbitration-rate bits; 1+4+64 + 17 stuff + 4 + 17 CRC + 6 fixed stuff = 113 data-rate bits
    assert can_load.fd_bits(8) == (34, 113)
    # 64 bytes, CRC-21: 1+4+512 + 129 + 4 + 21 + 7
    assert can_load.fd_bits(64) == (34, 678)
    assert can_load.fd_bits(16)[1] - can_load.fd_bits(12)[1] == 40  # 32 bits + 8 stuff, same CRC
    assert can_load.fd_bits(20)[1] - can_load.fd_bits(16)[1] == 32 + 8 + 4 + 1  # CRC-21 and one more fixed stuff bit


def test_the_check_fails_a_schedule_that_breaks_the_budget(tmp_path):
    """Doubling the upload rate puts the torso bus over 50%: the check must say so."""
    text = (ROOT / "can" / "exemplar.dbc").read_text()
    upload = can_load.load_db().get_message_by_name("UPLOAD_DATA").frame_id
    line = f'BA_ "BudgetHz" BO_ {upload} 1000;'
    assert line in text
    bad = tmp_path / "bad.dbc"
    bad.write_text(text.replace(line, f'BA_ "BudgetHz" BO_ {upload} 2000;'))
    loads = can_load.bus_loads(can_load.load_db(bad))
    assert loads["torso"]["load"] > 0.5
    assert can_load.main(["--dbc", str(bad)]) == 1
