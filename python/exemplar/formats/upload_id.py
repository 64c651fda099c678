"""The default plan upload id, one rule for every transport.

    default_upload_id(plan)              LCM: plan_chunk_t.upload_id is an int32_t; 31 bits, so it is positive
    default_upload_id(plan, bits=16)     CAN: UPLOAD_BEGIN.upload_id is 16 bits wide; the CAN uploader passes
                                         the signal's length read from can/exemplar.dbc (exemplar.canbus.upload)

Rule: the first 4 bytes of the plan's SHA-256 as a little-endian integer, its low `bits` bits,
and 1 in place of 0 (0 is no upload). So the same plan always gets the same id on one transport
(an uploader that starts again after an interruption finds its own upload and resumes it), a
plan differing in any byte another one (but for a 2**-bits chance), and a narrower field takes
the low bits of the wider id: the CAN id of a plan is its LCM id mod 2**16 (unless that is 0).
"""
import hashlib

LCM_BITS = 31  # plan_chunk_t.upload_id, fw_status_t.upload_id: int32_t, kept positive


def default_upload_id(plan: bytes, bits: int = LCM_BITS) -> int:
    if not 1 <= bits <= 32:
        raise ValueError(f"an upload id has 1 to 32 bits, not {bits}")
    h = int.from_bytes(hashlib.sha256(bytes(plan)).digest()[:4], "little")
    return (h & ((1 << bits) - 1)) or 1
