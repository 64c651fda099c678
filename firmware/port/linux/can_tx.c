/* CAN transport, frames out: SERVO_<BUS> on every bus every cycle (torques
 * clamped to the frame's range, NaN sent as 0), FW_HEARTBEAT once per its DBC
 * cycle time (10 ms: every 10 SERVO cycles) on every bus, FW_STATUS on torso
 * whenever the app publishes status; and at the end of each cycle, which drive
 * has been silent longest (fault_node of a joint-stale fault). */
#include <math.h>
#include <string.h>

#include "can_ctx.h"
#include "clock.h"

/* N m: the SERVO torque signal's range (the DBC's, as the generated header has it) */
#define TORQUE_MAX ((float)EXEMPLAR_CAN_SERVO_TORQUE_MAX)
#define TORQUE_MIN ((float)EXEMPLAR_CAN_SERVO_TORQUE_MIN)
/* FW_HEARTBEAT once every this many cycles: the DBC's FW_HEARTBEAT cycle time in
 * SERVO cycles (both GenMsgCycleTime; every SERVO_<bus> has the same one). Counted
 * in cycles, as the core steps, so the heartbeat keeps its place among the cycles
 * at any --rate-hz (at the DBC's 1 kHz: every 10 ms). */
#define FW_HEARTBEAT_EVERY_CYCLES \
    ((int64_t)(EXEMPLAR_CAN_FW_HEARTBEAT_CYCLE_TIME_MS / EXEMPLAR_CAN_SERVO_TORSO_CYCLE_TIME_MS))

static uint8_t mode_of(int fw_mode) { return (uint8_t)(fw_mode == FW_MODE_LIMP ? 0 : 1); }

void can_tx_heartbeats(void)
{
    struct exemplar_can_fw_heartbeat_t m;
    uint8_t d[EXEMPLAR_CAN_FW_HEARTBEAT_LENGTH];
    fw_snapshot_t s;
    unsigned bus;
    fw_get_snapshot(&g_can.app->fw, &s);
    m.state = (uint8_t)s.state;
    m.counter = g_can.hb_counter++;
    m.fault_bits = s.fault_bits;
    if (exemplar_can_fw_heartbeat_pack(d, &m, sizeof d) < 0) return;
    for (bus = 0; bus < EXEMPLAR_CAN_BUS_COUNT; ++bus)
        (void)can_bus_send(&g_can.bus, bus, EXEMPLAR_CAN_FW_HEARTBEAT_FRAME_ID, d, sizeof d);
    g_can.last_hb_ns = clock_mono_ns();
    g_can.cycles_since_hb = 0;
}

static void send_servo(uint8_t seq, const fw_joint_command_t *c)
{
    unsigned bus;
    for (bus = 0; bus < EXEMPLAR_CAN_BUS_COUNT; ++bus) {
        const struct exemplar_can_bus *b = &exemplar_can_buses[bus];
        int16_t raw[EXEMPLAR_CAN_SERVO_MAX_JOINTS];
        uint8_t d[CANFD_MAX_DLEN];
        int s, n;
        for (s = 0; s < b->joint_count; ++s) {
            const int jj = b->joints[s];
            float t = jj < c->num_joints ? c->torque[jj] : 0.0f;
            if (isnan(t)) t = 0.0f;
            if (t > TORQUE_MAX) t = TORQUE_MAX;
            if (t < TORQUE_MIN) t = TORQUE_MIN;
            raw[s] = exemplar_can_feedback_torque_encode((double)t);
        }
        n = exemplar_can_servo_pack(bus, seq, mode_of(c->mode), raw, d, sizeof d);
        g_can.servo_len[bus] = n > 0 ? n : 0;
        if (n > 0) {
            memcpy(g_can.servo_data[bus], d, (size_t)n);
            (void)can_bus_send(&g_can.bus, bus, b->servo_frame_id, d, (uint8_t)n);
        }
    }
    g_can.servo_sent_ns = clock_mono_ns();
}

/* The end of every cycle: the SERVO frames, the drives' staleness, the heartbeat. */
void can_tx_command(void *ctx, int64_t utime_us, int64_t sequence, const fw_joint_command_t *c)
{
    const int64_t t0 = clock_mono_ns();
    fw_snapshot_t s;
    uint8_t seq;
    int j, worst = -1;
    (void)ctx; (void)utime_us; (void)sequence;
    /* lockstep: the seq answered (run_lockstep's own timer steps, without the
     * simulator, count on from it); real time: the cycle counter */
    seq = g_can.in_step ? g_can.cur_seq : (uint8_t)(g_can.servo_seq + 1u);
    g_can.servo_seq = seq;
    send_servo(seq, c);
    for (j = 0; j < CAN_NJ; ++j) {
        g_can.missing[j] = g_can.fresh[j] ? 0 : g_can.missing[j] + 1;
        if (worst < 0 || g_can.missing[j] > g_can.missing[worst]) worst = j;
        g_can.fresh[j] = 0;
        if (g_can.lockstep) g_can.have[j] = 0;
    }
    g_can.cur_valid = 0;
    fw_get_snapshot(&g_can.app->fw, &s);
    if ((s.fault_bits & FW_FAULT_JOINT_STALE) && g_can.fault_node == 0 && worst >= 0 && g_can.missing[worst] > 0)
        g_can.fault_node = worst + 1; /* the drive silent longest (the lowest node of a tie) */
    if (++g_can.cycles_since_hb >= FW_HEARTBEAT_EVERY_CYCLES) can_tx_heartbeats();
    can_stats_add(g_can.hist_tx, clock_mono_ns() - t0, &g_can.max_tx_ns);
    can_stats_add(g_can.hist_rx, g_can.rx_ns_cycle, &g_can.max_rx_ns);
    g_can.hist_n++;
    g_can.rx_ns_cycle = 0;
    g_can.rx_cycle_frames = 0;
}

static uint32_t u32(int64_t v) { return (uint32_t)((uint64_t)v & 0xFFFFFFFFu); }

static uint32_t micro(float us) /* 0.001 us steps, saturated */
{
    const double v = (double)us * 1000.0 + 0.5;
    return v <= 0.0 ? 0u : (v >= 4294967295.0 ? 0xFFFFFFFFu : (uint32_t)v);
}

static int32_t plan_time_ms(float plan_time_s) /* rounded, saturated */
{
    const double pt = (double)plan_time_s * 1000.0;
    return pt >= 2147483647.0 ? 2147483647 : (pt <= -2147483648.0 ? (-2147483647 - 1) : (int32_t)(pt + (pt < 0 ? -0.5 : 0.5)));
}

void can_tx_status(void *ctx, const app_status_t *s)
{
    struct exemplar_can_fw_status_t m;
    uint8_t d[EXEMPLAR_CAN_FW_STATUS_LENGTH];
    (void)ctx;
    if (s->fault_bits == 0u) g_can.fault_node = 0;
    memset(&m, 0, sizeof m);
    m.state = (uint8_t)s->state;
    m.counter = g_can.status_counter++;
    m.last_command_sequence = (uint16_t)((uint32_t)s->last_command_sequence & EXEMPLAR_CAN_COMMAND_SEQUENCE_MASK);
    m.fault_bits = s->fault_bits;
    m.last_refusal = s->last_refusal;
    m.cycles = u32(s->cycles);
    m.overruns = u32(s->overruns);
    m.stale_joint_states = u32(s->stale_joint_states);
    m.stale_box_states = u32(s->stale_box_states);
    m.rx_errors = u32(s->rx_errors);
    m.plan_time = plan_time_ms(s->plan_time);
    m.period_mean = micro(s->period_mean_us);
    m.period_max_error = micro(s->period_max_error_us);
    m.step_max = micro(s->step_max_us);
    m.can_error_frames = u32((int64_t)g_can.bus.error_frames);
    m.can_tx_retries = u32((int64_t)g_can.bus.tx_retries);
    m.can_tx_dropped = u32((int64_t)g_can.bus.tx_dropped);
    m.fault_node = (uint8_t)g_can.fault_node;
    if (exemplar_can_fw_status_pack(d, &m, sizeof d) > 0)
        (void)can_bus_send(&g_can.bus, EXEMPLAR_CAN_BUS_TORSO, EXEMPLAR_CAN_FW_STATUS_FRAME_ID, d, sizeof d);
}

void can_tx_telemetry(void *ctx, int64_t utime_us, int64_t cycle, int state, int num_joints, const fw_terms_t *t)
{
    (void)ctx; (void)utime_us; (void)cycle; (void)state; (void)num_joints; (void)t; /* no telemetry frame on CAN */
}
