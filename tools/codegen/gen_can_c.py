"""Build-time generator: exemplar_can_layout.{h,c} (and the test driver of
tests/python/test_can_dbc.py) from can/exemplar.dbc, next to cantools' exemplar_can.{h,c}.
can/CMakeLists.txt runs it; the numbers come from exemplar.canbus.layout, which reads
them from the DBC's attributes (none is written here).

    python tools/codegen/gen_can_c.py [--dbc FILE] --c-out DIR [--c-roundtrip FILE.c]
"""
import argparse
import pathlib
import sys

from exemplar.canbus.layout import CONSTANTS, PREFIX, Layout, attr

GENERATOR = "tools/codegen/gen_can_c.py"


def c_sources(lay):
    """(header text, source text) of exemplar_can_layout.{h,c}."""
    db = lay.db
    first = lay.joints[0].node.lower()
    h = [f"/* {PREFIX}_layout.h: generated at build time from can/exemplar.dbc by",
         f" * {GENERATOR}. Do not edit; change the DBC. */",
         "#ifndef EXEMPLAR_CAN_LAYOUT_H", "#define EXEMPLAR_CAN_LAYOUT_H", "",
         "#include <stddef.h>", "#include <stdint.h>", f'#include "{PREFIX}.h"', "",
         f"#define EXEMPLAR_CAN_BUS_COUNT {len(lay.buses)}u",
         f"#define EXEMPLAR_CAN_JOINT_COUNT {len(lay.joints)}u",
         f"#define EXEMPLAR_CAN_ARBITRATION_BITRATE {lay.arbitration_bitrate}u",
         f"#define EXEMPLAR_CAN_DATA_BITRATE {lay.data_bitrate}u",
         "#define EXEMPLAR_CAN_IS_FD 1",
         "/* Protocol numbers: the DBC's database attributes (docs/can-protocol.md). */"]
    for a, (cname, what) in CONSTANTS.items():
        h.append(f"#define EXEMPLAR_CAN_{cname} {lay.constants[a]}u  /* {a}: {what} */")
    h += [f"#define EXEMPLAR_CAN_CMD_MASK 0x{lay.cmd_mask:02x}u  /* the cmd bits of an id */",
          f"#define EXEMPLAR_CAN_NODE_MASK 0x{lay.node_mask:03x}u  /* the node bits: kernel filter mask of one node */",
          f"#define EXEMPLAR_CAN_UPLOAD_BLOCK_BYTES {lay.upload_block_bytes}u",
          f"#define EXEMPLAR_CAN_UPLOAD_DATA_OFFSET {lay.upload_data_offset}u  /* byte of data_00 in UPLOAD_DATA */",
          f"#define EXEMPLAR_CAN_UPLOAD_ID_MASK 0x{lay.upload_id_mask:x}u  /* upload_id's width (UPLOAD_BEGIN/DATA/ACK) */",
          f"#define EXEMPLAR_CAN_COMMAND_SEQUENCE_MASK 0x{lay.command_sequence_mask:x}u"
          "  /* FW_COMMAND.sequence's width (= FW_STATUS.last_command_sequence) */",
          "#define EXEMPLAR_CAN_ID(node, cmd) ((((uint32_t)(node)) << EXEMPLAR_CAN_ID_NODE_SHIFT) | ((uint32_t)(cmd)))",
          "#define EXEMPLAR_CAN_NODE_OF(id) (((uint32_t)(id)) >> EXEMPLAR_CAN_ID_NODE_SHIFT)",
          "#define EXEMPLAR_CAN_CMD_OF(id) (((uint32_t)(id)) & EXEMPLAR_CAN_CMD_MASK)"]
    for n in db.nodes:
        if int(attr(n, "JointIndex", -1)) < 0:
            h.append(f"#define EXEMPLAR_CAN_NODE_{n.name} {lay.node_ids[n.name]}u")
    h.append("#define EXEMPLAR_CAN_JOINT_NODE(j) ((uint32_t)(j) + 1u)  /* joint index -> drive node id */")
    for name, val in lay.cmds.items():
        h.append(f"#define EXEMPLAR_CAN_CMD_{name} 0x{val:02x}u  /* {lay.cmd_attrs[name]} */")
    h.append(f"#define EXEMPLAR_CAN_SERVO_MAX_JOINTS {max(len(lay.bus_joints(b)) for b in lay.buses)}u")
    h.append("/* Physical ranges of the scaled signals (encode does not saturate: clamp first). */")
    for name, lo, hi in signal_ranges(lay):
        h.append(f"#define EXEMPLAR_CAN_{name}_MIN ({c_double(lo)})")
        h.append(f"#define EXEMPLAR_CAN_{name}_MAX ({c_double(hi)})")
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
    for kind in lay.drive_kinds:
        msg = db.get_message_by_name(f"{lay.joints[0].node}_{kind}")
        k = kind.lower()
        h.append(f"typedef struct {PREFIX}_{first}_{k}_t {PREFIX}_{k}_t;")
        h.append(f"#define EXEMPLAR_CAN_{kind}_LENGTH {msg.length}u")
        if attr(msg, "GenMsgCycleTime", 0):
            h.append(f"#define EXEMPLAR_CAN_{kind}_CYCLE_TIME_MS {attr(msg, 'GenMsgCycleTime')}u")
        for fn in ("pack", "unpack", "init"):
            h.append(f"#define {PREFIX}_{k}_{fn} {PREFIX}_{first}_{k}_{fn}")
        for s in msg.signals:
            for fn in ("encode", "decode", "is_in_range"):
                h.append(f"#define {PREFIX}_{k}_{s.name}_{fn} {PREFIX}_{first}_{k}_{s.name}_{fn}")
    h += ["", "#endif", ""]

    c = [f"/* {PREFIX}_layout.c: generated at build time from can/exemplar.dbc by",
         f" * {GENERATOR}. Do not edit; change the DBC. */",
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


def signal_ranges(lay):
    """(C name, minimum, maximum) of every scaled signal: the drive kinds under their alias
    (FEEDBACK_POSITION), the SERVO torque once (one scale for all, test_can_dbc.py), and the
    signals of the other messages (BOX_STATE_THETA, ...)."""
    out = []
    joint_nodes = {j.node for j in lay.joints}
    first = lay.joints[0].node
    servo = lay.servo_message(lay.buses[0])
    for m in lay.db.messages:
        node = attr(m, "Node")
        if m.name.startswith("SERVO_"):
            if m is not servo:
                continue
            sigs = [("SERVO_TORQUE", s) for s in m.signals if s.name.endswith("_torque")][:1]
        elif node in joint_nodes:
            if node != first:
                continue
            kind = lay.message_kind(m)
            sigs = [(f"{kind}_{s.name.upper()}", s) for s in m.signals]
        else:
            sigs = [(f"{m.name}_{s.name.upper()}", s) for s in m.signals]
        out += [(n, s.minimum, s.maximum) for n, s in sigs
                if s.scale != 1 and s.minimum is not None and s.maximum is not None]
    return out


def constant_names(lay):
    """The integer macros of the header after EXEMPLAR_CAN_ (the test driver prints them)."""
    return ([c for c, _ in CONSTANTS.values()] + [f"CMD_{k}" for k in lay.cmds]
            + ["CMD_MASK", "NODE_MASK", "UPLOAD_BLOCK_BYTES", "UPLOAD_DATA_OFFSET", "UPLOAD_ID_MASK",
               "COMMAND_SEQUENCE_MASK"]
            + [f"{k}_CYCLE_TIME_MS" for k in lay.drive_kinds
               if attr(lay.message(f"{lay.joints[0].node}_{k}"), "GenMsgCycleTime", 0)])


def c_double(v):
    return repr(float(v))


def c_type(sig):
    bits = 8 if sig.length <= 8 else 16 if sig.length <= 16 else 32 if sig.length <= 32 else 64
    return f"{'' if sig.is_signed else 'u'}int{bits}_t"


def c_roundtrip_source(lay):
    """A test driver: per stdin line `MESSAGE raw1 raw2 ...` (raw signal values in DBC
    order) it packs with the generated C and prints `hex | raws unpacked | decoded`;
    `SERVO bus seq mode t0..` packs through exemplar_can_servo_pack."""
    c = [f"/* Generated by {GENERATOR}: C side of tests/python/test_can_dbc.py. */",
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
          '    if (strcmp(name, "CONSTANTS") == 0) {'] + [
              f'        printf("{n} %lu\\n", (unsigned long)EXEMPLAR_CAN_{n});' for n in constant_names(lay)] + [
              f'        printf("{n}_MIN %.17g\\n{n}_MAX %.17g\\n", EXEMPLAR_CAN_{n}_MIN, EXEMPLAR_CAN_{n}_MAX);'
              for n, _, _ in signal_ranges(lay)] + [
          "        return 0;", "    }",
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


def write_if_changed(path, text):
    p = pathlib.Path(path)
    if not p.is_file() or p.read_text() != text:
        p.write_text(text)


def main(argv=None):
    ap = argparse.ArgumentParser(description="write exemplar_can_layout.{h,c} from the DBC")
    ap.add_argument("--dbc", default=None, help="default: can/exemplar.dbc")
    ap.add_argument("--c-out", required=True, help="directory for exemplar_can_layout.h and .c")
    ap.add_argument("--c-roundtrip", help="also write this test driver source (tests/python/test_can_dbc.py)")
    a = ap.parse_args(argv)
    lay = Layout.load(a.dbc) if a.dbc else Layout.default()
    out = pathlib.Path(a.c_out)
    out.mkdir(parents=True, exist_ok=True)
    hdr, src = c_sources(lay)
    write_if_changed(out / f"{PREFIX}_layout.h", hdr)
    write_if_changed(out / f"{PREFIX}_layout.c", src)
    if a.c_roundtrip:
        write_if_changed(a.c_roundtrip, c_roundtrip_source(lay))
    return 0


if __name__ == "__main__":
    sys.exit(main())
