/* The firmware application on Linux: one core instance (fw_t) with its two
 * static plan buffers, the mailbox of the latest sensor messages, and what is
 * published when (commands every step, telemetry decimated to 100 Hz, status
 * at 10 Hz and at once on a command, an upload result, a state or fault
 * change). The transport (LCM, or CAN: can_transport.c) sits behind app_transport_t.
 * The port reads the core only through fw_get_snapshot() and reports to it
 * only through its API (fw_command, fw_upload, fw_step, fw_report_*). */
#ifndef EXEMPLAR_FW_APP_H
#define EXEMPLAR_FW_APP_H

#include <signal.h>
#include <stdint.h>

#include "exemplar_fw/fw.h"
#include "loop_stats.h"

#define APP_TIMING_TIMER 0
#define APP_TIMING_TIMER_FIFO 1
#define APP_TIMING_LOCKSTEP 2

typedef struct {
    int64_t utime;
    int state;
    uint32_t fault_bits;
    int last_refusal;
    int32_t last_command_sequence;
    int64_t cycles, overruns, stale_joint_states, stale_box_states, rx_errors;
    float plan_time, period_mean_us, period_max_error_us, step_max_us;
    int64_t fault_cycle, joint_state_step;
    uint32_t plan_crc;
    int32_t upload_id, upload_next_offset;
    int upload_status;
    int timing;
} app_status_t;

typedef struct {
    void *ctx;
    void (*command)(void *ctx, int64_t utime_us, int64_t sequence, const fw_joint_command_t *c);
    void (*status)(void *ctx, const app_status_t *s);
    void (*telemetry)(void *ctx, int64_t utime_us, int64_t cycle, int state, int num_joints, const fw_terms_t *t);
    void (*ack)(void *ctx, int64_t utime_us, const fw_ack_t *a);
    int (*fileno)(void *ctx);   /* readable when a message waits */
    int (*handle)(void *ctx);   /* handle one waiting message; < 0 on error */
} app_transport_t;

typedef struct {
    fw_t fw;
    app_transport_t tx;
    int timing;                 /* APP_TIMING_* */
    int quiet;
    int64_t telemetry_every;    /* cycles between telemetry messages (100 Hz) */
    int64_t period_ns;          /* the core's control period (its configuration) */
    /* mailbox */
    fw_joint_state_t joint;
    int joint_new;
    fw_box_sample_t box;
    int box_new;
    int64_t last_joint_rx_ns;   /* monotonic time of the latest joint state */
    int64_t stamp_us;           /* utime of the latest step's messages */
    /* publishing */
    loop_stats_t stats;
    int64_t command_sequence;
    /* lockstep: the step last run and its command, sent again (not run again) when the
     * same joint state comes twice (the simulator repeats state 0 until it is answered) */
    int64_t stepped_step;
    fw_joint_command_t last_command;
    int64_t last_status_ns;     /* monotonic */
    int last_state;
    uint32_t last_faults;
    volatile sig_atomic_t *stop;
} app_t;

void app_init(app_t *a, const fw_config_t *cfg, const app_transport_t *tx, int timing, double rate_hz);
/* Incoming messages (from the transport). In lockstep a joint state runs the step at once. */
void app_on_joint_state(app_t *a, const fw_joint_state_t *js, int64_t utime_us);
void app_on_box_state(app_t *a, int valid, float theta, int64_t utime_us, int64_t capture_utime_us);
void app_on_command(app_t *a, const fw_command_t *c);
void app_on_chunk(app_t *a, const fw_chunk_t *c);
/* One control cycle on the mailbox; now_ns on the core's clock, stamp_us for the messages. */
void app_step(app_t *a, int64_t now_ns, int64_t stamp_us);
void app_publish_status(app_t *a);
/* Loads a plan file as if uploaded, then CMD_LOAD; 0 ok, else prints why and returns 1. */
int app_preload(app_t *a, const char *path);

/* The two ways of running the loop (run_realtime.c, run_lockstep.c). */
int run_realtime(app_t *a, double rate_hz);
int run_lockstep(app_t *a, double rate_hz, double timeout_s);

#endif
