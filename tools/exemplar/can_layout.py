"""The CAN node and bus layout, read from can/exemplar.dbc (the one source).

Python:  from exemplar.can_layout import Layout; lay = Layout.load()
         lay.joints (robot-model order), lay.buses (interface order), lay.joint("r_elbow").bus,
         lay.servo_message(bus), lay.message("R_ELBOW_FEEDBACK"), lay.db (cantools Database)
C:       python -m exemplar.can_layout --c-out DIR  writes exemplar_can_layout.{h,c}:
         bus/joint tables, node and command ids, the one-layout aliases for every
         joint's FEEDBACK/HEARTBEAT/REQUEST, and per-bus SERVO pack/unpack
         (can/CMakeLists.txt runs it at build time next to cantools' exemplar_can.{h,c}).
"""
import argparse
import dataclasses
import pathlib
import sys

import cantools

ROOT = pathlib.Path(__file__).resolve().parents[2]
DBC = ROOT / "can" / "exemplar.dbc"
PREFIX = "exemplar_can"  # cantools --database-name: exemplar_can.h, exemplar_can_<message>_pack()

# Per-node command ids (id = node_id << 5 | cmd). Drives and vision use the same
# numbers for the same kind of frame.
CMD_HEARTBEAT = 0x01
CMD_REQUEST = 0x02
CMD_FEEDBACK = 0x09
CMD_BOX_STATE = 0x0A
CMD_FW_STATUS = 0x04
CMD_FW_COMMAND = 0x05
CMD_UPLOAD_BEGIN = 0x10
CMD_UPLOAD_DATA = 0x11
CMD_UPLOAD_ACK = 0x12
DRIVE_KINDS = {"HEARTBEAT": CMD_HEARTBEAT, "REQUEST": CMD_REQUEST, "FEEDBACK": CMD_FEEDBACK}
UPLOAD_FRAME_BYTES = 60
UPLOAD_BLOCK_FRAMES = 16
DRIVE_WATCHDOG_MS = 5


def attr(obj, name, default=None):
    a = obj.dbc.attributes.get(name) if obj.dbc else None
    return default if a is None else a.value


@dataclasses.dataclass(frozen=True)
class Joint:
    name: str      # URDF joint name, e.g. "r_elbow"
    index: int     # robot-model actuated-joint order (firmware arrays)
    node: str      # DBC node name, e.g. "R_ELBOW"
    node_id: int
    bus: str
    bus_index: int  # interface index: vcan<bus_index>
    slot: int      # position of its torque in its bus's SERVO frame


class Layout:
    def __init__(self, db):
        self.db = db
        self.buses = [b for b in attr(db, "Buses", "").split(",") if b]
        self.arbitration_bitrate = int(attr(db, "Baudrate"))
        self.data_bitrate = int(attr(db, "BaudrateCANFD"))
        self.node_ids = {n.name: int(attr(n, "NodeId")) for n in db.nodes}
        joints = []
        for n in db.nodes:
            idx = int(attr(n, "JointIndex", -1))
            if idx < 0:
                continue
            bus = attr(n, "Bus")
            servo = self.servo_message(bus)
            slot = [s.name for s in servo.signals if s.name.endswith("_torque")].index(n.name.lower() + "_torque")
            joints.append(Joint(n.name.lower(), idx, n.name, self.node_ids[n.name], bus, self.buses.index(bus), slot))
        self.joints = sorted(joints, key=lambda j: j.index)

    @classmethod
    def load(cls, path=DBC):
        return cls(cantools.database.load_file(str(path), strict=True))

    def joint(self, name):
        return next(j for j in self.joints if j.name == name)

    def message(self, name):
        return self.db.get_message_by_name(name)

    def servo_message(self, bus):
        return self.db.get_message_by_name(f"SERVO_{bus.upper()}")

    def bus_joints(self, bus):
        return sorted((j for j in self.joints if j.bus == bus), key=lambda j: j.slot)

    def message_buses(self, msg):
        b = attr(msg, "Bus", "")
        return list(self.buses) if b == "*" else [b]


def c_sources(lay):
    """(header text, source text) of exemplar_can_layout.{h,c}."""
    db = lay.db
    first = lay.joints[0].node.lower()
    h = [f"/* {PREFIX}_layout.h: generated at build time from can/exemplar.dbc by",
         " * tools/exemplar/can_layout.py. Do not edit; change the DBC. */",
         "#ifndef EXEMPLAR_CAN_LAYOUT_H", "#define EXEMPLAR_CAN_LAYOUT_H", "",
         "#include <stddef.h>", "#include <stdint.h>", f'#include "{PREFIX}.h"', "",
         f"#define EXEMPLAR_CAN_BUS_COUNT {len(lay.buses)}u",
         f"#define EXEMPLAR_CAN_JOINT_COUNT {len(lay.joints)}u",
         f"#define EXEMPLAR_CAN_ARBITRATION_BITRATE {lay.arbitration_bitrate}u",
         f"#define EXEMPLAR_CAN_DATA_BITRATE {lay.data_bitrate}u",
         "#define EXEMPLAR_CAN_IS_FD 1",
         "#define EXEMPLAR_CAN_ID(node, cmd) ((((uint32_t)(node)) << 5) | ((uint32_t)(cmd)))",
         "#define EXEMPLAR_CAN_NODE_OF(id) (((uint32_t)(id)) >> 5)",
         "#define EXEMPLAR_CAN_CMD_OF(id) (((uint32_t)(id)) & 0x1fu)"]
    for n in db.nodes:
        if int(attr(n, "JointIndex", -1)) < 0:
            h.append(f"#define EXEMPLAR_CAN_NODE_{n.name} {lay.node_ids[n.name]}u")
    h.append("#define EXEMPLAR_CAN_JOINT_NODE(j) ((uint32_t)(j) + 1u)  /* joint index -> drive node id */")
    for name, val in [("HEARTBEAT", CMD_HEARTBEAT), ("REQUEST", CMD_REQUEST), ("FEEDBACK", CMD_FEEDBACK),
                      ("BOX_STATE", CMD_BOX_STATE), ("FW_STATUS", CMD_FW_STATUS), ("FW_COMMAND", CMD_FW_COMMAND),
                      ("UPLOAD_BEGIN", CMD_UPLOAD_BEGIN), ("UPLOAD_DATA", CMD_UPLOAD_DATA), ("UPLOAD_ACK", CMD_UPLOAD_ACK)]:
        h.append(f"#define EXEMPLAR_CAN_CMD_{name} 0x{val:02x}u")
    h += [f"#define EXEMPLAR_CAN_UPLOAD_FRAME_BYTES {UPLOAD_FRAME_BYTES}u",
          f"#define EXEMPLAR_CAN_UPLOAD_BLOCK_FRAMES {UPLOAD_BLOCK_FRAMES}u",
          f"#define EXEMPLAR_CAN_DRIVE_WATCHDOG_MS {DRIVE_WATCHDOG_MS}u",
          f"#define EXEMPLAR_CAN_SERVO_MAX_JOINTS {max(len(lay.bus_joints(b)) for b in lay.buses)}u"]
    for i, b in enumerate(lay.buses):
        h.append(f"#define EXEMPLAR_CAN_BUS_{b.upper()} {i}u")
    for j in lay.joints:
        h.append(f"#define EXEMPLAR_CAN_JOINT_{j.node} {j.index}u")
    h += ["",
          "struct exemplar_can_joint {",
          "    const char *name;  /* URDF joint name */",
          "    uint8_t node_id;   /* its drive's node id */",
          "    uint8_t bus;       /* interface index (vcan<bus>) */",
          "    uint8_t slot;      /* its torque's place in the bus's SERVO frame */",
          "};",
          "struct exemplar_can_bus {",
          "    const char *name;",
          "    uint32_t servo_frame_id;",
          "    uint8_t servo_length;  /* bytes (CAN FD) */",
          "    uint8_t joint_count;",
          "    uint8_t joints[EXEMPLAR_CAN_SERVO_MAX_JOINTS];  /* joint indices in slot order */",
          "};",
          "/* Indexed by joint index (robot-model order) and by bus index. */",
          "extern const struct exemplar_can_joint exemplar_can_joints[EXEMPLAR_CAN_JOINT_COUNT];",
          "extern const struct exemplar_can_bus exemplar_can_buses[EXEMPLAR_CAN_BUS_COUNT];",
          "",
          "/* Joint index of a drive node id, or -1. */",
          "int exemplar_can_joint_of_node(uint32_t node_id);",
          "",
          "/* SERVO_<bus>: seq, mode and the raw torques of the bus's joints in slot order",
          " * (raw = exemplar_can_feedback_torque_encode(N m): the same 0.005 N m scale).",
          " * pack returns the frame length or -EINVAL; unpack returns 0 or -EINVAL. */",
          "int exemplar_can_servo_pack(unsigned bus, uint8_t seq, uint8_t mode, const int16_t torque[],",
          "                            uint8_t *dst, size_t size);",
          "int exemplar_can_servo_unpack(unsigned bus, const uint8_t *src, size_t size,",
          "                              uint8_t *seq, uint8_t *mode, int16_t torque[]);",
          "",
          "/* Every joint's <JOINT>_FEEDBACK, _HEARTBEAT and _REQUEST has one and the same layout",
          " * (tests/python/test_can_dbc.py fails otherwise), so these aliases of the first",
          f" * joint's ({first}) generated functions work for every joint: */"]
    for kind in DRIVE_KINDS:
        msg = db.get_message_by_name(f"{lay.joints[0].node}_{kind}")
        k = kind.lower()
        h.append(f"typedef struct {PREFIX}_{first}_{k}_t {PREFIX}_{k}_t;")
        h.append(f"#define EXEMPLAR_CAN_{kind}_LENGTH {msg.length}u")
        for fn in ("pack", "unpack", "init"):
            h.append(f"#define {PREFIX}_{k}_{fn} {PREFIX}_{first}_{k}_{fn}")
        for s in msg.signals:
            for fn in ("encode", "decode", "is_in_range"):
                h.append(f"#define {PREFIX}_{k}_{s.name}_{fn} {PREFIX}_{first}_{k}_{s.name}_{fn}")
    h += ["", "#endif", ""]

    c = [f"/* {PREFIX}_layout.c: generated at build time from can/exemplar.dbc by",
         " * tools/exemplar/can_layout.py. Do not edit; change the DBC. */",
         f'#include "{PREFIX}_layout.h"', "", "#include <errno.h>", "",
         "const struct exemplar_can_joint exemplar_can_joints[EXEMPLAR_CAN_JOINT_COUNT] = {"]
    for j in lay.joints:
        c.append(f'    {{"{j.name}", {j.node_id}u, {j.bus_index}u, {j.slot}u}},')
    c += ["};", "", "const struct exemplar_can_bus exemplar_can_buses[EXEMPLAR_CAN_BUS_COUNT] = {"]
    for b in lay.buses:
        m = lay.servo_message(b)
        js = ", ".join(f"{j.index}u" for j in lay.bus_joints(b))
        c.append(f'    {{"{b}", 0x{m.frame_id:03x}u, {m.length}u, {len(lay.bus_joints(b))}u, {{{js}}}}},')
    c += ["};", "", "int exemplar_can_joint_of_node(uint32_t node_id)", "{", "    switch (node_id) {"]
    for j in lay.joints:
        c.append(f"    case {j.node_id}u: return {j.index};")
    c += ["    default: return -1;", "    }", "}", "",
          "int exemplar_can_servo_pack(unsigned bus, uint8_t seq, uint8_t mode, const int16_t torque[],",
          "                            uint8_t *dst, size_t size)", "{", "    switch (bus) {"]
    for i, b in enumerate(lay.buses):
        mn = f"{PREFIX}_servo_{b}"
        c += [f"    case {i}u: {{", f"        struct {mn}_t m;", f"        m.seq = seq;", f"        m.mode = mode;"]
        for j in lay.bus_joints(b):
            c.append(f"        m.{j.name}_torque = torque[{j.slot}];")
        c += [f"        return {mn}_pack(dst, &m, size);", "    }"]
    c += ["    default: return -EINVAL;", "    }", "}", "",
          "int exemplar_can_servo_unpack(unsigned bus, const uint8_t *src, size_t size,",
          "                              uint8_t *seq, uint8_t *mode, int16_t torque[])", "{",
          "    int r;", "    switch (bus) {"]
    for i, b in enumerate(lay.buses):
        mn = f"{PREFIX}_servo_{b}"
        c += [f"    case {i}u: {{", f"        struct {mn}_t m;", f"        r = {mn}_unpack(&m, src, size);",
              "        if (r != 0) {", "            return r;", "        }",
              "        *seq = m.seq;", "        *mode = m.mode;"]
        for j in lay.bus_joints(b):
            c.append(f"        torque[{j.slot}] = m.{j.name}_torque;")
        c += ["        return 0;", "    }"]
    c += ["    default: return -EINVAL;", "    }", "}", ""]
    return "\n".join(h), "\n".join(c)


def c_type(sig):
    bits = 8 if sig.length <= 8 else 16 if sig.length <= 16 else 32 if sig.length <= 32 else 64
    return f"{'' if sig.is_signed else 'u'}int{bits}_t"


def c_roundtrip_source(lay):
    """A test driver: per stdin line `MESSAGE raw1 raw2 ...` (raw signal values in DBC
    order) it packs with the generated C and prints `hex | raws unpacked | decoded`;
    `SERVO bus seq mode t0..` packs through exemplar_can_servo_pack."""
    c = ["/* Generated by tools/exemplar/can_layout.py: C side of tests/python/test_can_dbc.py. */",
         f'#include "{PREFIX}_layout.h"', "#include <stdio.h>", "#include <stdlib.h>", "#include <string.h>", "",
         "static void hex(const uint8_t *b, int n)", "{", "    int i;",
         "    for (i = 0; i < n; i++) {", '        printf("%02x", b[i]);', "    }", "}", "",
         "static int handle(char *name, long long *v, int nv)", "{", "    uint8_t buf[64];", "    int n;"]
    for m in lay.db.messages:
        mn = f"{PREFIX}_{cantools_snake(m.name)}"
        c += [f'    if (strcmp(name, "{m.name}") == 0) {{', f"        struct {mn}_t m;",
              f"        if (nv != {len(m.signals)}) {{", "            return -1;", "        }",
              f"        {mn}_init(&m);"]
        for i, sg in enumerate(m.signals):
            c.append(f"        m.{sg.name} = ({c_type(sg)})v[{i}];")
        c += [f"        n = {mn}_pack(buf, &m, sizeof buf);", "        if (n < 0) {", "            return -1;", "        }",
              "        hex(buf, n);", f"        memset(&m, 0xa5, sizeof m);",
              f"        if ({mn}_unpack(&m, buf, (size_t)n) != 0) {{", "            return -1;", "        }",
              '        printf(" |");']
        for sg in m.signals:
            c.append(f'        printf(" %lld", (long long)m.{sg.name});')
        c.append('        printf(" |");')
        for sg in m.signals:
            fn = f"{mn}_{sg.name}"
            c.append(f'        printf(" %.17g %d %lld", {fn}_decode(m.{sg.name}), {fn}_is_in_range(m.{sg.name}) ? 1 : 0, '
                     f"(long long){fn}_encode({fn}_decode(m.{sg.name})));")
        c += ['        printf("\\n");', "        return 0;", "    }"]
    c += ['    if (strcmp(name, "SERVO") == 0 && nv >= 3) {', "        int16_t t[EXEMPLAR_CAN_SERVO_MAX_JOINTS];",
          "        int16_t back[EXEMPLAR_CAN_SERVO_MAX_JOINTS];", "        uint8_t seq, mode;", "        int i;",
          "        for (i = 0; i < nv - 3; i++) {", "            t[i] = (int16_t)v[3 + i];", "        }",
          "        n = exemplar_can_servo_pack((unsigned)v[0], (uint8_t)v[1], (uint8_t)v[2], t, buf, sizeof buf);",
          "        if (n < 0 || exemplar_can_servo_unpack((unsigned)v[0], buf, (size_t)n, &seq, &mode, back) != 0) {",
          "            return -1;", "        }", "        hex(buf, n);", '        printf(" | %u %u", seq, mode);',
          "        for (i = 0; i < nv - 3; i++) {", '            printf(" %d", back[i]);', "        }",
          '        printf("\\n");', "        return 0;", "    }",
          '    if (strcmp(name, "JOINTS") == 0) {', "        unsigned j;",
          "        for (j = 0; j < EXEMPLAR_CAN_JOINT_COUNT; j++) {",
          '            printf("%s %u %u %u %d\\n", exemplar_can_joints[j].name, exemplar_can_joints[j].node_id,',
          "                   exemplar_can_joints[j].bus, exemplar_can_joints[j].slot,",
          "                   exemplar_can_joint_of_node(exemplar_can_joints[j].node_id));", "        }", "        return 0;", "    }",
          "    return -1;", "}", "",
          "int main(void)", "{", "    char line[4096];",
          "    while (fgets(line, sizeof line, stdin) != NULL) {", "        long long v[80];", "        int nv = 0;",
          '        char *tok = strtok(line, " \\n");', "        char *name = tok;", "        if (name == NULL) {",
          "            continue;", "        }", '        while ((tok = strtok(NULL, " \\n")) != NULL && nv < 80) {',
          "            v[nv++] = strtoll(tok, NULL, 0);", "        }", "        if (handle(name, v, nv) != 0) {",
          '            printf("ERROR %s\\n", name);', "        }", "        fflush(stdout);", "    }", "    return 0;", "}", ""]
    return "\n".join(c)


def cantools_snake(name):
    from cantools.database.can.c_source import camel_to_snake_case
    return camel_to_snake_case(name)


def main(argv=None):
    ap = argparse.ArgumentParser(description="print the CAN layout, or write exemplar_can_layout.{h,c}")
    ap.add_argument("--dbc", default=str(DBC))
    ap.add_argument("--c-out", help="directory for exemplar_can_layout.h and .c")
    ap.add_argument("--c-roundtrip", help="also write this test driver source (tests/python/test_can_dbc.py)")
    a = ap.parse_args(argv)
    lay = Layout.load(a.dbc)
    if a.c_out:
        out = pathlib.Path(a.c_out)
        out.mkdir(parents=True, exist_ok=True)
        hdr, src = c_sources(lay)
        for name, text in ((f"{PREFIX}_layout.h", hdr), (f"{PREFIX}_layout.c", src)):
            p = out / name
            if not p.is_file() or p.read_text() != text:
                p.write_text(text)
        if a.c_roundtrip:
            p = pathlib.Path(a.c_roundtrip)
            text = c_roundtrip_source(lay)
            if not p.is_file() or p.read_text() != text:
                p.write_text(text)
        return 0
    for i, b in enumerate(lay.buses):
        print(f"vcan{i} {b}: " + ", ".join(f"{j.name} (node {j.node_id}, slot {j.slot})" for j in lay.bus_joints(b)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
