/* LCM <-> core structs. Every array the firmware decodes is fixed-size; a
 * num_joints outside 0..24 is counted as an rx error and dropped, and so is a
 * time (utime, capture_utime) beyond +-2^53 us (285 years) is: the app turns them
 * into ns (x 1000) and latencies (utime - capture_utime), which overflowed
 * int64 for times near its range (found by fuzz/fw_lcm.c). */
#include "lcm_transport.h"

#include <lcm/lcm.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lcm_channel_filter.h"

#include "exemplar_box_state_t.h"
#include "exemplar_fw_command_t.h"
#include "exemplar_fw_status_t.h"
#include "exemplar_joint_command_t.h"
#include "exemplar_joint_state_t.h"
#include "exemplar_plan_ack_t.h"
#include "exemplar_plan_chunk_t.h"
#include "exemplar_telemetry_t.h"

static lcm_t *g_lcm;
static app_t *g_app;
/* The four subscriptions: lcm-gen's wrappers malloc each one, and only their
 * _unsubscribe frees it (lcm_destroy does not), so close() hands them back. */
static exemplar_joint_state_t_subscription_t *g_sub_joint_state;
static exemplar_box_state_t_subscription_t *g_sub_box_state;
static exemplar_fw_command_t_subscription_t *g_sub_command;
static exemplar_plan_chunk_t_subscription_t *g_sub_chunk;

/* 2^53 us: x 1000 stays below INT64_MAX (9.007e18 < 9.223e18), and wall-clock
 * stamps (real time: 1.8e15 us since 1970, past 2^50 = 1.1e15 in 2005) fit. */
#define MAX_ABS_UTIME_US ((int64_t)1 << 53)

static int time_ok(int64_t us) { return us >= -MAX_ABS_UTIME_US && us <= MAX_ABS_UTIME_US; }

static void on_joint_state(const lcm_recv_buf_t *rb, const char *ch, const exemplar_joint_state_t *m, void *u)
{
    fw_joint_state_t js;
    int j;
    (void)rb; (void)ch; (void)u;
    if (m->num_joints < 0 || m->num_joints > FW_MAX_JOINTS || !time_ok(m->utime)) {
        fw_report_rx_error(&g_app->fw);
        return;
    }
    js.step = m->step;
    js.num_joints = m->num_joints;
    for (j = 0; j < FW_MAX_JOINTS; ++j) {
        js.q[j] = m->position[j];
        js.qd[j] = m->velocity[j];
        js.tau[j] = m->torque[j];
    }
    app_on_joint_state(g_app, &js, m->utime);
}

static void on_box_state(const lcm_recv_buf_t *rb, const char *ch, const exemplar_box_state_t *m, void *u)
{
    (void)rb; (void)ch; (void)u;
    if (!time_ok(m->utime) || !time_ok(m->capture_utime)) {
        fw_report_rx_error(&g_app->fw);
        return;
    }
    app_on_box_state(g_app, m->valid != 0, m->theta, m->utime, m->capture_utime);
}

static void on_command(const lcm_recv_buf_t *rb, const char *ch, const exemplar_fw_command_t *m, void *u)
{
    fw_command_t c;
    (void)rb; (void)ch; (void)u;
    c.sequence = m->sequence;
    c.command = m->command;
    c.box_kp = m->box_kp;
    c.box_kd = m->box_kd;
    c.joint_gain_scale = m->joint_gain_scale;
    app_on_command(g_app, &c);
}

static void on_chunk(const lcm_recv_buf_t *rb, const char *ch, const exemplar_plan_chunk_t *m, void *u)
{
    fw_chunk_t c;
    (void)rb; (void)ch; (void)u;
    c.upload_id = m->upload_id;
    c.total_size = m->total_size;
    c.plan_crc = (uint32_t)m->plan_crc;
    c.offset = m->offset;
    c.length = m->length;
    c.data = (const uint8_t *)m->data;
    app_on_chunk(g_app, &c);
}

static void send_command(void *ctx, int64_t utime_us, int64_t sequence, const fw_joint_command_t *c)
{
    exemplar_joint_command_t m;
    int j;
    (void)ctx;
    memset(&m, 0, sizeof m);
    m.utime = utime_us;
    m.step = c->step;
    m.sequence = sequence;
    m.mode = (int8_t)c->mode;
    m.num_joints = (int8_t)c->num_joints;
    for (j = 0; j < FW_MAX_JOINTS; ++j) m.torque[j] = c->torque[j];
    exemplar_joint_command_t_publish(g_lcm, "EXEMPLAR_JOINT_COMMAND", &m);
}

static void send_status(void *ctx, const app_status_t *s)
{
    exemplar_fw_status_t m;
    (void)ctx;
    memset(&m, 0, sizeof m);
    m.utime = s->utime;
    m.state = (int8_t)s->state;
    m.fault_bits = (int32_t)s->fault_bits;
    m.last_refusal = s->last_refusal;
    m.last_command_sequence = s->last_command_sequence;
    m.cycles = s->cycles;
    m.overruns = s->overruns;
    m.stale_joint_states = s->stale_joint_states;
    m.stale_box_states = s->stale_box_states;
    m.rx_errors = s->rx_errors;
    m.plan_time = s->plan_time;
    m.period_mean_us = s->period_mean_us;
    m.period_max_error_us = s->period_max_error_us;
    m.step_max_us = s->step_max_us;
    m.fault_cycle = s->fault_cycle;
    m.joint_state_step = s->joint_state_step;
    m.plan_crc = (int32_t)s->plan_crc;
    m.upload_id = s->upload_id;
    m.upload_next_offset = s->upload_next_offset;
    m.upload_status = (int8_t)s->upload_status;
    m.timing = (int8_t)s->timing;
    exemplar_fw_status_t_publish(g_lcm, "EXEMPLAR_FW_STATUS", &m);
}

static void send_telemetry(void *ctx, int64_t utime_us, int64_t cycle, int state, int num_joints, const fw_terms_t *t)
{
    exemplar_telemetry_t m;
    int j;
    (void)ctx;
    memset(&m, 0, sizeof m);
    m.utime = utime_us;
    m.cycle = cycle;
    m.state = (int8_t)state;
    m.plan_time = t->plan_time;
    m.box_theta_des = t->box_theta_des;
    m.box_theta = t->box_theta;
    m.box_thetad_des = t->box_thetad_des;
    m.box_thetad = t->box_thetad;
    m.box_tau_servo = t->box_tau_servo;
    m.force_scale = t->force_scale;
    m.num_joints = (int8_t)num_joints;
    for (j = 0; j < FW_MAX_JOINTS; ++j) {
        m.q_des[j] = t->q_des[j];
        m.q[j] = t->q[j];
        m.tau_pd[j] = t->tau_pd[j];
        m.tau_ff[j] = t->tau_ff[j];
        m.tau_cmd[j] = t->tau_cmd[j];
    }
    exemplar_telemetry_t_publish(g_lcm, "EXEMPLAR_TELEMETRY", &m);
}

static void send_ack(void *ctx, int64_t utime_us, const fw_ack_t *a)
{
    exemplar_plan_ack_t m;
    (void)ctx;
    memset(&m, 0, sizeof m);
    m.utime = utime_us;
    m.upload_id = a->upload_id;
    m.next_offset = a->next_offset;
    m.status = (int8_t)a->status;
    m.reason = a->reason;
    exemplar_plan_ack_t_publish(g_lcm, "EXEMPLAR_PLAN_ACK", &m);
}

static int get_fileno(void *ctx)
{
    (void)ctx;
    return lcm_get_fileno(g_lcm);
}

static int handle(void *ctx)
{
    (void)ctx;
    return lcm_handle(g_lcm);
}

int lcm_transport_open(const char *url, app_t *app, app_transport_t *tx)
{
    g_lcm = lcm_create(url);
    if (!g_lcm) {
        fprintf(stderr, "exemplar-fw: cannot create LCM for '%s'\n", url ? url : "(default)");
        return -1;
    }
    g_app = app;
    tx->ctx = NULL;
    tx->command = send_command;
    tx->status = send_status;
    tx->telemetry = send_telemetry;
    tx->ack = send_ack;
    tx->fileno = get_fileno;
    tx->handle = handle;
    return 0;
}

void lcm_transport_subscribe(void)
{
    g_sub_joint_state = exemplar_joint_state_t_subscribe(g_lcm, "EXEMPLAR_JOINT_STATE", on_joint_state, NULL);
    g_sub_box_state = exemplar_box_state_t_subscribe(g_lcm, "EXEMPLAR_BOX_STATE", on_box_state, NULL);
    g_sub_command = exemplar_fw_command_t_subscribe(g_lcm, "EXEMPLAR_FW_COMMAND", on_command, NULL);
    g_sub_chunk = exemplar_plan_chunk_t_subscribe(g_lcm, "EXEMPLAR_PLAN_CHUNK", on_chunk, NULL);
    /* Only these four reach this process (lcm_channel_filter.h): without the filter every
     * step also woke it for the simulator's sim_truth_t and its own joint_command_t, status
     * and telemetry looped back. EXEMPLAR_LCM_FILTER=0 leaves it off (for A/B timing). */
    {
        static const char *const wanted[] = {"EXEMPLAR_JOINT_STATE", "EXEMPLAR_BOX_STATE", "EXEMPLAR_FW_COMMAND",
                                             "EXEMPLAR_PLAN_CHUNK"};
        const char *off = getenv("EXEMPLAR_LCM_FILTER");
        (void)lcm_get_fileno(g_lcm); /* the receive socket exists from here */
        if (!(off && strcmp(off, "0") == 0) && lcm_channel_filter_attach(wanted, 4) < 0)
            fprintf(stderr, "exemplar-fw: could not filter LCM channels (receiving all of them)\n");
    }
}

void lcm_transport_close(void)
{
    if (g_lcm) {
        if (g_sub_joint_state) exemplar_joint_state_t_unsubscribe(g_lcm, g_sub_joint_state);
        if (g_sub_box_state) exemplar_box_state_t_unsubscribe(g_lcm, g_sub_box_state);
        if (g_sub_command) exemplar_fw_command_t_unsubscribe(g_lcm, g_sub_command);
        if (g_sub_chunk) exemplar_plan_chunk_t_unsubscribe(g_lcm, g_sub_chunk);
        lcm_destroy(g_lcm);
    }
    g_sub_joint_state = NULL;
    g_sub_box_state = NULL;
    g_sub_command = NULL;
    g_sub_chunk = NULL;
    g_lcm = NULL;
}
