"""Plan upload to the real exemplar-fw over LCM, in a private network namespace: a whole
plan (acknowledged chunk by chunk, then LOADED with its CRC), one with a flipped byte
(refused: crc_mismatch, never loadable), one interrupted halfway and resumed by a new
uploader from where the firmware says it stopped, one with a lost chunk (RESEND), and a
partial upload that CMD_LOAD refuses."""
import pathlib

import pytest

from exemplar.formats.fw_codes import State, Upload
from exemplar.run.fw_upload import (ACK_COMPLETE, ACK_OK, ACK_REFUSED, CommandRefused, FirmwareLink, FirmwareProcess,
                                PlanRefused, default_upload_id)
from exemplar.formats.plan_table import Reason, read_plan

ROOT = pathlib.Path(__file__).resolve().parents[2]
from conftest import FW  # noqa: E402


@pytest.fixture(scope="module")
def plan_bytes(shipped_plan_file):
    return shipped_plan_file.read_bytes()




def start(ns, *args):
    fw = FirmwareProcess(FW, ["--transport", "lcm", "--lcm-url", ns.url, "--no-realtime", *args], ns=ns)
    link = FirmwareLink(ns.lcm())
    try:
        link.wait_alive(5.0)
    except Exception:
        print(fw.output())
        raise
    return fw, link


def test_upload_load_and_status(ns, plan_bytes):
    fw, link = start(ns)
    assert link.status.state == State.IDLE and link.status.upload_status == Upload.NONE
    ack = link.upload(plan_bytes)
    assert ack.status == ACK_COMPLETE and ack.next_offset == len(plan_bytes)
    assert link.sent_offsets == list(range(0, len(plan_bytes), 1024))  # each chunk once, in order
    s = link.command("load")
    assert s.state == State.LOADED
    assert s.plan_crc & 0xFFFFFFFF == read_plan(plan_bytes).crc
    assert s.rx_errors == 0
    # the upload was consumed by LOAD: a second LOAD has nothing to take
    with pytest.raises(CommandRefused, match="no_upload"):
        link.command("load")
    assert fw.stop() == 0


def test_flipped_byte_is_refused_and_never_loaded(ns, plan_bytes):
    fw, link = start(ns)
    bad = bytearray(plan_bytes)
    bad[len(bad) // 3] ^= 0x08
    with pytest.raises(PlanRefused) as e:
        link.upload(bytes(bad))
    assert e.value.reason == Reason.CRC_MISMATCH
    assert link.status is not None
    link.pump(0.05)
    assert link.status.last_refusal == Reason.CRC_MISMATCH and link.status.upload_status == ACK_REFUSED
    with pytest.raises(CommandRefused) as e:
        link.command("load")
    assert e.value.reason == Reason.CRC_MISMATCH and e.value.status.state == State.IDLE  # still IDLE
    # a bad magic is refused for what it is, before the CRC
    bad = bytearray(plan_bytes)
    bad[0] ^= 0x01
    assert link.upload(bytes(bad), check=False).reason == Reason.BAD_MAGIC
    # and the good plan still goes in afterwards
    assert link.upload(plan_bytes).status == ACK_COMPLETE
    assert link.command("load").state == State.LOADED
    fw.stop()


def test_interrupted_upload_resumes_where_it_stopped(ns, plan_bytes):
    fw, link = start(ns)
    half = (len(plan_bytes) // 2) // 1024 * 1024
    ack = link.upload(plan_bytes, stop_after=half)  # the uploader "dies" half way
    assert ack.status == ACK_OK and ack.next_offset == half
    with pytest.raises(CommandRefused, match="upload_incomplete"):
        link.command("load")  # a partial plan is never loaded
    other = FirmwareLink(ns.lcm())  # a new uploader, same plan: same upload id
    ack = other.upload(plan_bytes)
    assert ack.status == ACK_COMPLETE and ack.upload_id == default_upload_id(plan_bytes)
    assert other.resumed_from == half
    assert other.sent_offsets[0] == half and len(other.sent_offsets) == -(-(len(plan_bytes) - half) // 1024)
    s = other.command("load")
    assert s.state == State.LOADED
    fw.stop()


def test_lost_chunk_is_resent(ns, plan_bytes):
    fw, link = start(ns)
    ack = link.upload(plan_bytes, drop={5, 20})
    assert ack.status == ACK_COMPLETE
    offs = link.sent_offsets
    # chunk 5 skipped, chunk 6 sent, the firmware asks again from chunk 5
    i = offs.index(6 * 1024)
    assert offs[i + 1] == 5 * 1024 and offs[i + 2] == 6 * 1024
    assert sorted(set(offs)) == list(range(0, len(plan_bytes), 1024))
    assert link.command("load").state == State.LOADED
    fw.stop()


def test_plan_preloaded_with_the_plan_option(ns, plan_bytes, tmp_path):
    (tmp_path / "p.bin").write_bytes(plan_bytes)
    fw, link = start(ns, "--plan", tmp_path / "p.bin")
    s = link.wait_state("LOADED")
    assert s.plan_crc & 0xFFFFFFFF == read_plan(plan_bytes).crc
    fw.stop()
