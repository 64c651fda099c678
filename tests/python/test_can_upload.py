"""The CAN block-transfer plan upload (exemplar.canbus.upload) over a
simulated lossy link, without a bus: the uploader's frames go to the reference
receiver, and some are lost on the way. Over vcan it runs in test_can_vcan.py."""
import random
import struct
import zlib

import cantools
import pytest

from exemplar.canbus import upload as cu


def make_plan(n, seed=1):
    body = random.Random(seed).randbytes(n - 4)
    return body + struct.pack("<I", zlib.crc32(body) & 0xFFFFFFFF)


class LoopBus:
    """A python-can-like bus whose far end is an UploadReceiver; drop(k) loses data frames."""

    def __init__(self, db, drop=(), cut_acks=()):
        import can
        self.can = can
        self.db, self.rx, self.queue = db, cu.UploadReceiver(), []
        self.drop, self.cut_acks, self.n_data, self.n_acks = set(drop), set(cut_acks), 0, 0

    def send(self, m):
        msg = self.db.get_message_by_frame_id(m.arbitration_id)
        s = msg.decode(m.data, decode_choices=False)
        if msg.name == "UPLOAD_DATA":
            self.n_data += 1
            if self.n_data in self.drop:
                return
            ack = self.rx.data(s)
        else:
            ack = self.rx.begin(s)
        if ack is not None:
            self.n_acks += 1
            if self.n_acks in self.cut_acks:
                return
            a = self.db.get_message_by_name("UPLOAD_ACK")
            self.queue.append(self.can.Message(arbitration_id=a.frame_id, data=a.encode(ack), is_fd=True))

    def recv(self, timeout=None):
        return self.queue.pop(0) if self.queue else None


@pytest.fixture(scope="module")
def db():
    return cantools.database.load_file(str(cu.DBC))


def test_clean_upload_acks_each_block(db):
    plan = make_plan(3000)
    bus = LoopBus(db)
    up = cu.CanUploader(bus, db, frame_gap_s=0, timeout_s=0)
    assert up.upload(plan)["status"] == cu.COMPLETE
    assert bus.rx.plan == plan and up.sent_frames == 50 and up.resends == 0
    assert bus.n_acks == 1 + 3 + 1  # BEGIN, blocks at 960/1920/2880, COMPLETE


def test_lost_frames_and_acks_are_recovered(db):
    plan = make_plan(5000, 2)
    bus = LoopBus(db, drop={7, 40, 41}, cut_acks={3})
    up = cu.CanUploader(bus, db, frame_gap_s=0, timeout_s=0)
    assert up.upload(plan)["status"] == cu.COMPLETE
    assert bus.rx.plan == plan and up.resends >= 2


def test_a_cut_upload_is_never_complete_and_resumes(db):
    plan = make_plan(4000, 3)
    bus = LoopBus(db)
    up = cu.CanUploader(bus, db, frame_gap_s=0, timeout_s=0)
    assert up.upload(plan, stop_after_frames=30) is None
    assert bus.rx.status == cu.OK and bus.rx.plan is None and bus.rx.next == 30 * cu.FRAME_BYTES
    up2 = cu.CanUploader(bus, db, frame_gap_s=0, timeout_s=0)
    assert up2.upload(plan)["status"] == cu.COMPLETE
    assert up2.sent_frames == 67 - 30 and bus.rx.plan == plan


def test_a_corrupt_plan_is_refused(db):
    plan = bytearray(make_plan(2000, 4))
    plan[100] ^= 1
    bus = LoopBus(db)
    with pytest.raises(cu.UploadRefused) as e:
        cu.CanUploader(bus, db, frame_gap_s=0, timeout_s=0).upload(bytes(plan))
    assert e.value.ack["reason"] == cu.REASON_CRC and bus.rx.plan is None
    bus = LoopBus(db)
    with pytest.raises(cu.UploadRefused) as e:
        cu.CanUploader(bus, db, frame_gap_s=0, timeout_s=0).upload(bytes(plan[:-2]))
    assert e.value.ack["reason"] == cu.REASON_SIZE
