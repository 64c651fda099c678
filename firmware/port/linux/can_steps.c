/* CAN transport, step assembly: the drives' FEEDBACK frames of one cycle
 * become one fw_joint_state_t.
 *
 * Lockstep: a step runs when every drive's FEEDBACK of one seq is in (after
 * draining every socket, so a BOX_STATE sent before them is in the same step),
 * or without a joint state when a newer seq shows up or the set stays
 * incomplete for step_timeout (wall time): a silent drive then faults on the
 * core's 3rd stale cycle. FEEDBACK of the step just run again (a simulator
 * repeating its first step until it hears us) is answered with the same SERVO
 * frames (at most every 20 ms), never stepped twice. The core's clock is the
 * step count: step = the first seq seen, then + (seq - previous seq) mod 256
 * per step; now = step x period, and a BOX_STATE's capture time is that minus
 * its capture_age.
 * Real time: the timer's cycle k sends SERVO seq k; a new joint state is
 * delivered to the mailbox once every drive has sent a FEEDBACK since the last
 * one (each drive's latest sample: an answer a little late is used when it
 * comes, not thrown away), so the joint state is stale in cycles where some
 * drive has not answered yet, and a silent drive faults on the 3rd. */
#include <string.h>

#include "can_ctx.h"
#include "clock.h"

/* a repeated step's SERVO frames again at most this often: the port's choice, not the protocol's */
#define REPEAT_ANSWER_NS 20000000

int can_steps_complete(void)
{
    int j;
    for (j = 0; j < CAN_NJ; ++j)
        if (!g_can.have[j]) return 0;
    return 1;
}

int64_t can_steps_unwrap(uint8_t seq)
{
    if (!g_can.have_step) return seq;
    return g_can.last_step + (int64_t)(uint8_t)(seq - g_can.last_seq);
}

static void joint_state(fw_joint_state_t *js, int64_t step)
{
    int j;
    memset(js, 0, sizeof *js);
    js->step = step;
    js->num_joints = CAN_NJ;
    for (j = 0; j < CAN_NJ; ++j) {
        js->q[j] = g_can.q[j];
        js->qd[j] = g_can.qd[j];
        js->tau[j] = g_can.tau[j];
    }
}

void can_steps_run_lockstep(void)
{
    app_t *a = g_can.app;
    const int64_t step = can_steps_unwrap(g_can.cur_seq);
    const int64_t now_ns = step * g_can.period_ns;
    const int64_t utime = now_ns / 1000;
    g_can.have_step = 1;
    g_can.last_step = step;
    g_can.last_seq = g_can.cur_seq;
    g_can.in_step = 1;
    if (g_can.box_pending) {
        app_on_box_state(a, g_can.box_valid, g_can.box_theta, utime, utime - g_can.box_age_us);
        g_can.box_pending = 0;
    }
    if (can_steps_complete()) {
        fw_joint_state_t js;
        joint_state(&js, step);
        app_on_joint_state(a, &js, utime); /* runs the step (APP_TIMING_LOCKSTEP) */
    } else {
        const int64_t mono = clock_mono_ns();
        g_can.partial_steps++;
        a->last_joint_rx_ns = mono; /* a bus-driven step: run_lockstep's own timer stays off */
        loop_stats_start(&a->stats, mono, 0);
        app_step(a, now_ns, utime);
    }
    g_can.in_step = 0;
}

void can_steps_deliver_realtime(void)
{
    fw_joint_state_t js;
    int j;
    joint_state(&js, g_can.have_step ? g_can.last_step : 0);
    app_on_joint_state(g_can.app, &js, clock_wall_us()); /* the mailbox: the timer runs the step */
    for (j = 0; j < CAN_NJ; ++j) g_can.have[j] = 0;
}

/* The step this answers already ran: a simulator that repeats it (its first
 * step, until it hears SERVO frames) gets the same answer again, no second step. */
static void answer_repeat(void)
{
    const int64_t now = clock_mono_ns();
    unsigned bus;
    g_can.repeats++;
    if (now - g_can.servo_sent_ns < REPEAT_ANSWER_NS) return;
    for (bus = 0; bus < EXEMPLAR_CAN_BUS_COUNT; ++bus)
        if (g_can.servo_len[bus] > 0)
            (void)can_bus_send(&g_can.bus, bus, exemplar_can_buses[bus].servo_frame_id, g_can.servo_data[bus],
                               (uint8_t)g_can.servo_len[bus]);
    g_can.servo_sent_ns = now;
}

static void begin_cycle(uint8_t seq)
{
    g_can.cur_valid = 1;
    g_can.cur_seq = seq;
    g_can.cur_start_ns = clock_mono_ns();
}

int can_steps_on_feedback(int j, uint8_t seq, float q, float qd, float tau)
{
    if (g_can.lockstep) {
        if (!g_can.cur_valid && g_can.have_step && seq == g_can.last_seq) {
            answer_repeat();
            return 0;
        }
        if (!g_can.cur_valid) {
            begin_cycle(seq);
        } else if (seq != g_can.cur_seq) {
            if ((uint8_t)(seq - g_can.cur_seq) >= 128u) { /* older than the step being assembled */
                g_can.late++;
                return 0;
            }
            can_steps_run_lockstep(); /* the drives moved on: this step goes without the missing ones */
            begin_cycle(seq);
        }
    } else if (j == 0) { /* real time: the joint state's step is the drives' seq, unwrapped */
        g_can.last_step = can_steps_unwrap(seq);
        g_can.last_seq = seq;
        g_can.have_step = 1;
    }
    g_can.q[j] = q;
    g_can.qd[j] = qd;
    g_can.tau[j] = tau;
    g_can.have[j] = 1;
    g_can.fresh[j] = 1;
    return 1;
}
