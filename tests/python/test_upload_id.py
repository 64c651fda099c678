"""exemplar.formats.upload_id: one default upload id rule for LCM and CAN."""
import hashlib
import random

import pytest

from exemplar.canbus import upload as cu
from exemplar.canbus.layout import Layout
from exemplar.formats.upload_id import LCM_BITS, default_upload_id


def plans(n=200, seed=11):
    rng = random.Random(seed)
    return [rng.randbytes(rng.randint(8, 400)) for _ in range(n)]


def test_lcm_ids_are_31_bit_positive_and_stable():
    for p in plans():
        uid = default_upload_id(p)
        assert 1 <= uid < 1 << 31 and uid == default_upload_id(bytearray(p))
        # the LCM rule as it was in fw_upload.py
        assert uid == ((int.from_bytes(hashlib.sha256(p).digest()[:4], "little") & 0x7FFFFFFF) or 1)
    assert LCM_BITS == 31


def test_can_ids_take_the_width_of_the_dbc_signal():
    lay = Layout.default()
    bits = lay.message("UPLOAD_BEGIN").get_signal_by_name("upload_id").length
    assert bits == lay.message("UPLOAD_DATA").get_signal_by_name("upload_id").length
    for p in plans():
        uid = cu.can_upload_id(p)
        assert uid == default_upload_id(p, bits=bits) and 1 <= uid < 1 << bits
        # the narrower id is the wider one's low bits (but 0 -> 1), i.e. what can_upload.py gave before, but 0
        old = int.from_bytes(hashlib.sha256(p).digest()[:2], "little")
        assert uid == (old or 1) and uid == (default_upload_id(p) & ((1 << bits) - 1) or 1)


def test_distinct_plans_get_distinct_ids_and_zero_is_never_an_id():
    ids = {default_upload_id(p, bits=16) for p in plans(300)}
    assert len(ids) >= 298  # 300 plans in 65535 ids: a collision or two at most
    assert all(default_upload_id(p, bits=1) == 1 for p in plans(20))
    with pytest.raises(ValueError):
        default_upload_id(b"x", bits=0)
    with pytest.raises(ValueError):
        default_upload_id(b"x", bits=33)


def test_the_can_uploader_uses_it():
    class Bus:
        def __init__(self):
            self.sent = []

        def send(self, m):
            self.sent.append(m)

        def recv(self, timeout=None):
            return None
    plan = plans(1)[0]
    bus = Bus()
    with pytest.raises(cu.UploadTimeout):
        cu.CanUploader(bus, timeout_s=0, retries=1).upload(plan)
    begin = Layout.default().message("UPLOAD_BEGIN")
    assert begin.decode(bus.sent[0].data)["upload_id"] == default_upload_id(plan, bits=16)
