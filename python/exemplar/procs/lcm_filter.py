"""Lets the kernel drop the LCM messages a Python peer does not want, before they wake it.

LCM's udpm provider gives every process on a URL every message on it; each one wakes
LCM's receive thread, crosses its notify pipe and costs a Python lc.handle(). The
closed loop's host (exemplar.run.lcm_link) wants a few messages a second (fw_status_t,
plan_ack_t, box_state_t, sim_timing_t) out of about four a simulated millisecond
(joint state, joint command, truth every step; telemetry at 100 Hz, vision at 60 Hz).
only_channels(lc, url, names) attaches a classic BPF socket filter (SO_ATTACH_FILTER)
to lc's receive socket that passes only those channels (and LCM's fragments, which
carry no channel name in every piece), so the rest never reaches the process. (Every channel the host listens to is a
single packet; large fragmented messages are not relied on through the filter.)

Cost measured on box-30x52 (issue 12 item 7; CPU s of the host's python per trial, user+sys,
/proc/PID/stat): see exemplar.run.lcm_link, where it is used.

LCM short message, as the filter sees it (offsets from the UDP header): 0-7 UDP header,
8 magic "LC02" (fragments "LC03"), 12 sequence number, 16 channel name, NUL-terminated.
"""
from __future__ import annotations

import ctypes
import os
import socket
import struct

SO_ATTACH_FILTER = 26
_LD_W_ABS, _ALU_AND_K, _JEQ_K, _RET_K = 0x20, 0x54, 0x15, 0x06
_MAGIC_FRAGMENT = int.from_bytes(b"LC03", "big")
_CHANNEL_AT = 16


def _words(name: str) -> list[tuple[int, int, int]]:
    """(offset, mask, value) per 4-byte word of the channel name and its NUL."""
    b = name.encode() + b"\0"
    out = []
    for i in range(0, len(b), 4):
        chunk = b[i:i + 4]
        mask = int.from_bytes(b"\xff" * len(chunk) + b"\0" * (4 - len(chunk)), "big")
        out.append((_CHANNEL_AT + i, mask, int.from_bytes(chunk.ljust(4, b"\0"), "big")))
    return out


def program(channels) -> list[tuple[int, int, int, int]]:
    """The filter as (code, jt, jf, k): accept fragments and the named channels, drop the rest."""
    blocks = [_words(c) for c in channels]
    # instructions: 2 (magic) + per channel per word 2 or 3, + 2 returns
    ins: list[tuple[int, int, int, int]] = []
    sizes = [sum(3 if m != 0xFFFFFFFF else 2 for _, m, _ in w) for w in blocks]
    total = 2 + sum(sizes) + 2
    accept, drop = total - 1, total - 2
    ins.append((_LD_W_ABS, 0, 0, 8))
    ins.append((_JEQ_K, accept - 2, 0, _MAGIC_FRAGMENT))
    for w, size in zip(blocks, sizes):
        next_channel = len(ins) + size
        for off, mask, value in w:
            ins.append((_LD_W_ABS, 0, 0, off))
            if mask != 0xFFFFFFFF:
                ins.append((_ALU_AND_K, 0, 0, mask))
            here = len(ins)
            ins.append((_JEQ_K, 0, next_channel - here - 1, value))
        code, jt, jf, k = ins[-1]  # the last word matched too: jump to accept
        ins[-1] = (code, accept - (len(ins) - 1) - 1, jf, k)
    assert len(ins) == drop, (len(ins), drop)
    ins.append((_RET_K, 0, 0, 0))
    ins.append((_RET_K, 0, 0, 0xFFFFFFFF))
    for i, (code, jt, jf, k) in enumerate(ins):
        if code == _JEQ_K:
            assert 0 <= jt < 256 and 0 <= jf < 256 and i + 1 + max(jt, jf) < len(ins), (i, jt, jf)
    return ins


def receive_socket_fds(url: str) -> list[int]:
    """This process's UDP sockets bound to the URL's port (LCM's receive socket)."""
    port = int(url.split("//", 1)[-1].split("?", 1)[0].rsplit(":", 1)[1])
    fds = []
    for name in os.listdir("/proc/self/fd"):
        fd = int(name)
        try:
            if not os.readlink(f"/proc/self/fd/{name}").startswith("socket:"):
                continue
            s = socket.socket(fileno=os.dup(fd))
        except OSError:
            continue
        try:
            if s.type == socket.SOCK_DGRAM and s.family == socket.AF_INET and s.getsockname()[1] == port:
                fds.append(fd)
        except OSError:
            pass
        finally:
            s.close()
    return fds


def only_channels(lc, url: str, channels) -> int:
    """Attach the filter to every LCM receive socket of this process on url (lc's among them); how
    many got it (0: none found,
    the process then simply receives everything, as before)."""
    lc.fileno()  # the receive side exists
    ins = program(channels)
    buf = (ctypes.c_ubyte * (8 * len(ins)))()
    for i, (code, jt, jf, k) in enumerate(ins):
        struct.pack_into("HBBI", buf, 8 * i, code, jt, jf, k)
    fprog = struct.pack("HL", len(ins), ctypes.addressof(buf))
    n = 0
    for fd in receive_socket_fds(url):
        s = socket.socket(fileno=os.dup(fd))
        try:
            s.setsockopt(socket.SOL_SOCKET, SO_ATTACH_FILTER, fprog)
            n += 1
        finally:
            s.close()
    return n
