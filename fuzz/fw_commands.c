/* Fuzz harness: the firmware core's command handling and state machine, driven
 * through its public API only (fw_upload, fw_command, fw_step,
 * fw_report_drive_fault, fw_report_rx_error) by a sequence of operations the
 * input spells out, one opcode byte and its arguments each: commands with any
 * id, sequence and gains; control steps with a fresh joint state (near the
 * plan or arbitrary floats), none, or a malformed one; box samples; uploads of
 * a valid plan or of one that is refused; drive faults; time jumps.
 *
 * Invariants checked after every operation:
 *   - a refused command changes nothing but last_refusal and
 *     last_command_sequence (the whole fw_t compared byte for byte);
 *   - an accepted command leads where the transition table says (LOAD ->
 *     LOADED, ARM -> ARMED, START -> RUNNING, ABORT -> FAULT with the ABORTED
 *     bit, RESET -> IDLE with no faults and no plan, SET_GAINS: no change);
 *   - FAULT iff fault bits are latched iff a fault cycle is recorded; IDLE has
 *     no plan, LOADED..DONE have one; counters never go back, cycles + 1 a step;
 *   - every step's command: 17 joints, finite torques; LIMP (zero torque) in
 *     IDLE and LOADED, TORQUE within each joint's effort in ARMED, RUNNING and
 *     DONE, SAFE within the effort in FAULT. */
#include <math.h>
#include <string.h>

#include "exemplar_fw/fw.h"
#include "fuzz_fw.h"
#include "fuzz_input.h"
#include "plan_builder.h"

#define CAP 32768u
#define SAMPLES 6u
#define MAX_STEPS 600 /* per input: enough for a whole run at the harness's short approach */

static uint8_t g_a[CAP], g_b[CAP];
static uint8_t g_good[CAP], g_bad[CAP];
static uint32_t g_good_n, g_bad_n;
static fw_plan_t g_ref;

/* A valid plan: 17 joints, 6 rows at 100 Hz, small smooth motions, the hands in contact in the middle. */
static void build_plans(void)
{
    static float v[SAMPLES * PB_CHANNELS(FZ_ROBOT_JOINTS)];
    const fw_robot_t robot = fz_robot();
    pb_spec_t s;
    const int J = FZ_ROBOT_JOINTS, C = PB_CHANNELS(FZ_ROBOT_JOINTS);
    uint32_t k;
    int j;
    pb_spec_default(&s, J, SAMPLES, robot.identity);
    for (k = 0; k < SAMPLES; ++k) {
        float *row = v + k * (uint32_t)C;
        const float t = (float)k / (float)(SAMPLES - 1u);
        for (j = 0; j < J; ++j) {
            row[PB_Q(J, j)] = 0.25f * t * (float)((j % 3) - 1);
            row[PB_QD(J, j)] = 0.25f * (float)((j % 3) - 1);
            row[PB_TAU_ID(J, j)] = 5.0f + (float)j;
            row[PB_TAU_CONTACT(J, j)] = (k >= 2u && k <= 3u) ? 2.0f : 0.0f;
        }
        row[PB_BOX_THETA(J)] = 0.5f * t;
        row[PB_BOX_THETAD(J)] = 0.5f;
        row[PB_BOX_TORQUE(J)] = 3.0f;
        row[PB_RATIO(J, 0)] = row[PB_RATIO(J, 1)] = 1.0f;
        row[PB_CONTACT(J, 0)] = row[PB_CONTACT(J, 1)] = (k >= 2u && k <= 3u) ? 1.0f : 0.0f;
    }
    g_good_n = pb_write(&s, v, g_good, CAP);
    FZ_CHECK(g_good_n > 0u && fw_plan_parse(&g_ref, g_good, g_good_n, &robot, NULL) == FW_PLAN_OK);
    memcpy(g_bad, g_good, g_good_n);
    g_bad_n = g_good_n;
    g_bad[60] = (uint8_t)(g_bad[60] - 1u); /* joint count 16: bad_joint_count, behind a good CRC */
    pb_fix_crc(g_bad, g_bad_n);
}

static int32_t g_upload_id;

static void upload(fw_t *fw, const uint8_t *p, uint32_t n, uint32_t chunk)
{
    fw_chunk_t c;
    uint32_t off;
    c.upload_id = ++g_upload_id;
    c.total_size = (int32_t)n;
    c.plan_crc = fw_rd_u32(p + n - 4u);
    for (off = 0; off < n; off += chunk) {
        fw_ack_t a;
        c.offset = (int32_t)off;
        c.length = (int32_t)(n - off < chunk ? n - off : chunk);
        c.data = p + off;
        a = fw_upload(fw, &c);
        FZ_CHECK(!a.malformed);
        if (a.status == FW_UPLOAD_REFUSED) break;
    }
}

static float pick_gain(fz_in_t *in)
{
    static const float table[] = {-1.0f, 0.0f, 1.0f, 20.0f, 4.0f, 1e4f, 1.5e4f, 0.5f};
    const uint8_t b = fz_u8(in);
    if (b & 0x80u) return fz_f32(in); /* anything, NaN and inf included */
    return table[b & 7u];
}

static void check_invariants(const fw_t *fw)
{
    FZ_CHECK((fw->state == FW_STATE_FAULT) == (fw->fault_bits != 0u));
    FZ_CHECK((fw->fault_bits != 0u) == (fw->fault_cycle >= 0));
    if (fw->state == FW_STATE_IDLE) FZ_CHECK(fw->plan.bytes == NULL);
    if (fw->state != FW_STATE_IDLE && fw->state != FW_STATE_FAULT) FZ_CHECK(fw->plan.bytes != NULL);
    FZ_CHECK(fw->fault_joint >= -1 && fw->fault_joint < FZ_ROBOT_JOINTS);
}

static void check_output(const fw_t *fw, const fw_outputs_t *out)
{
    int j;
    FZ_CHECK(out->command.num_joints == FZ_ROBOT_JOINTS);
    for (j = 0; j < FW_MAX_JOINTS; ++j) FZ_CHECK(isfinite(out->command.torque[j]));
    switch (fw->state) {
    case FW_STATE_IDLE: case FW_STATE_LOADED:
        FZ_CHECK(out->command.mode == FW_MODE_LIMP);
        for (j = 0; j < FW_MAX_JOINTS; ++j) FZ_CHECK(out->command.torque[j] == 0.0f);
        break;
    case FW_STATE_ARMED: case FW_STATE_RUNNING: case FW_STATE_DONE:
        FZ_CHECK(out->command.mode == FW_MODE_TORQUE);
        for (j = 0; j < (int)fw->plan.joint_count; ++j) FZ_CHECK(fabsf(out->command.torque[j]) <= fw->plan.joint[j].effort);
        break;
    case FW_STATE_FAULT:
        FZ_CHECK(out->command.mode == FW_MODE_SAFE);
        for (j = 0; j < (int)fw->plan.joint_count; ++j) FZ_CHECK(fabsf(out->command.torque[j]) <= fw->plan.joint[j].effort);
        break;
    }
}

static void do_command(fw_t *fw, fz_in_t *in)
{
    static fw_t before;
    fw_command_t c;
    const uint8_t id = fz_u8(in);
    int r;
    memset(&c, 0, sizeof c);
    c.command = (id & 0x80u) ? (int)(int8_t)id : (int)(id % 8u); /* 1..6 known, the rest not */
    c.sequence = (int32_t)fz_u16(in);
    if (c.command == FW_CMD_SET_GAINS) {
        c.box_kp = pick_gain(in);
        c.box_kd = pick_gain(in);
        c.joint_gain_scale = pick_gain(in);
    }
    memcpy(&before, fw, sizeof before);
    r = fw_command(fw, &c);
    FZ_CHECK(fw->last_refusal == r && fw->last_command_sequence == c.sequence);
    if (r != 0) {
        before.last_refusal = r;
        before.last_command_sequence = c.sequence;
        FZ_CHECK(memcmp(&before, fw, sizeof before) == 0);
        return;
    }
    switch (c.command) {
    case FW_CMD_LOAD: FZ_CHECK(fw->state == FW_STATE_LOADED && fw->plan.bytes != NULL); break;
    case FW_CMD_ARM: FZ_CHECK(before.state == FW_STATE_LOADED && fw->state == FW_STATE_ARMED); break;
    case FW_CMD_START: FZ_CHECK(before.state == FW_STATE_ARMED && fw->state == FW_STATE_RUNNING); break;
    case FW_CMD_ABORT: FZ_CHECK(fw->state == FW_STATE_FAULT && (fw->fault_bits & FW_FAULT_ABORTED)); break;
    case FW_CMD_RESET:
        FZ_CHECK(before.state != FW_STATE_ARMED && before.state != FW_STATE_RUNNING);
        FZ_CHECK(fw->state == FW_STATE_IDLE && fw->fault_bits == 0u && fw->plan.bytes == NULL);
        break;
    case FW_CMD_SET_GAINS: FZ_CHECK(fw->state == before.state); break;
    default: FZ_CHECK(0 && "an unknown command was accepted");
    }
}

static void joint_near_plan(fw_t *fw, fz_in_t *in, fw_joint_state_t *js, int64_t step)
{
    const uint8_t mode = fz_u8(in);
    int j;
    memset(js, 0, sizeof *js);
    js->step = step;
    js->num_joints = FZ_ROBOT_JOINTS;
    for (j = 0; j < FZ_ROBOT_JOINTS; ++j) {
        if (mode & 0x80u) { /* arbitrary floats */
            js->q[j] = fz_f32(in);
            js->qd[j] = fz_f32(in);
            js->tau[j] = fz_f32(in);
        } else { /* row 0 of the plan, off by a little */
            const int8_t d = (int8_t)fz_u8(in);
            js->q[j] = fw_plan_value(&g_ref, FW_SLOT_Q(j), 0) + 0.002f * (float)d;
            js->qd[j] = 0.01f * (float)(mode & 0x0Fu);
            js->tau[j] = 1.0f;
        }
    }
    (void)fw;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static fw_t fw;
    static int built;
    const fw_robot_t robot = fz_robot();
    fw_config_t cfg;
    fz_in_t in;
    int64_t now = 0, step = 0, cycles = 0, rx = 0, stale_j = 0, stale_b = 0;
    int ops = 0;
    if (!built) {
        build_plans();
        built = 1;
    }
    in.p = data;
    in.n = size;
    fw_config_default(&cfg, &robot);
    /* a short approach and ramps (the defaults are 1 s, 0.3 s, 1 s): a whole run in ~60 steps */
    cfg.approach_ns = 20000000;
    cfg.contact_ramp_ns = 10000000;
    cfg.safe_ramp_ns = 50000000;
    fw_init(&fw, &cfg, g_a, g_b, CAP);
    while (fz_left(&in) && ops++ < 2000 && cycles < MAX_STEPS) {
        const uint8_t op = fz_u8(&in);
        fw_joint_state_t js;
        fw_box_sample_t box;
        fw_inputs_t inputs;
        fw_outputs_t out;
        int stepped = 0;
        memset(&inputs, 0, sizeof inputs);
        switch (op % 10u) {
        case 0: do_command(&fw, &in); break;
        case 1: case 2: case 3: { /* a step: joint state fresh / none / malformed, box sample or not */
            const uint8_t f = fz_u8(&in);
            now += cfg.period_ns * (int64_t)(1u + (f & 3u));
            if (op % 10u == 1u) {
                joint_near_plan(&fw, &in, &js, ++step);
                inputs.joint = &js;
            } else if (op % 10u == 3u) {
                joint_near_plan(&fw, &in, &js, ++step);
                js.num_joints = (int)(int8_t)fz_u8(&in);
                if (js.num_joints == FZ_ROBOT_JOINTS) js.num_joints = -1;
                js.num_joints = js.num_joints > FW_MAX_JOINTS ? FW_MAX_JOINTS : js.num_joints;
                inputs.joint = &js;
                ++rx;
            }
            if (f & 4u) {
                box.valid = (f & 8u) != 0u;
                box.theta = (f & 16u) ? fz_f32(&in) : 0.01f * (float)(int8_t)fz_u8(&in);
                box.capture_ns = now - (int64_t)fz_u8(&in) * 1000000;
                inputs.box = &box;
                if (box.valid && !isfinite(box.theta) && fw.state != FW_STATE_RUNNING && fw.state != FW_STATE_DONE) ++rx;
            }
            inputs.now_ns = now;
            fw_step(&fw, &inputs, &out);
            stepped = 1;
            break;
        }
        case 4: upload(&fw, g_good, g_good_n, 1u + fz_u8(&in) * 4u); break;
        case 5: upload(&fw, g_bad, g_bad_n, FW_UPLOAD_CHUNK_MAX); break;
        case 6: {
            const fw_state_t s0 = fw.state;
            const uint32_t bits0 = fw.fault_bits;
            fw_report_drive_fault(&fw, (int)(int8_t)fz_u8(&in));
            FZ_CHECK(fw.state == FW_STATE_FAULT);
            FZ_CHECK(s0 == FW_STATE_FAULT ? fw.fault_bits == bits0 : (fw.fault_bits & FW_FAULT_DRIVE) != 0u);
            break;
        }
        case 7: fw_report_rx_error(&fw); ++rx; break;
        case 8: /* a pause: time jumps without a step */
            now += (int64_t)fz_u16(&in) * 1000000;
            break;
        default: { /* several plain steps with joint states near the plan (lets ARMED time pass) */
            const int k = 1 + fz_u8(&in) % 32;
            int i;
            for (i = 0; i < k; ++i) {
                memset(&js, 0, sizeof js);
                js.step = ++step;
                js.num_joints = FZ_ROBOT_JOINTS;
                if (fw.plan.bytes != NULL) {
                    fw_setpoint_t sp;
                    int j;
                    fw_plan_sample(&fw.plan, fw.state == FW_STATE_RUNNING ? now - fw.state_t0_ns : 0, &sp);
                    for (j = 0; j < FZ_ROBOT_JOINTS; ++j) js.q[j] = sp.q[j];
                }
                box.valid = 1;
                box.theta = 0.0f;
                box.capture_ns = now;
                now += cfg.period_ns;
                inputs.now_ns = now;
                inputs.joint = &js;
                inputs.box = (i % 16 == 0) ? &box : NULL;
                fw_step(&fw, &inputs, &out);
                check_output(&fw, &out);
                check_invariants(&fw);
                FZ_CHECK(fw.cycles == ++cycles);
            }
            break;
        }
        }
        if (stepped) {
            check_output(&fw, &out);
            FZ_CHECK(fw.cycles == ++cycles);
        }
        check_invariants(&fw);
#ifdef FZ_TRACE /* -DFZ_TRACE: the states a script goes through */
        fprintf(stderr, "op %u: state %d, refusal %d, cycles %lld\n", op % 10u, (int)fw.state, fw.last_refusal,
                (long long)fw.cycles);
#endif
        FZ_CHECK(fw.rx_errors >= rx && fw.stale_joint_states >= stale_j && fw.stale_box_states >= stale_b);
        rx = fw.rx_errors;
        stale_j = fw.stale_joint_states;
        stale_b = fw.stale_box_states;
    }
    return 0;
}
