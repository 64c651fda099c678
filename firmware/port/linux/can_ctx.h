/* Shared by the can_*.c files of the CAN transport (not public): the one
 * transport context (frames being assembled, upload, drives, counters) and
 * the functions each file gives the others. can_transport.h is the API. */
#ifndef EXEMPLAR_FW_CAN_CTX_H
#define EXEMPLAR_FW_CAN_CTX_H

#include <stdint.h>

#include "app.h"
#include "can_bus.h"
#include "exemplar_can_layout.h"

#define CAN_NJ ((int)EXEMPLAR_CAN_JOINT_COUNT)
#define CAN_HIST_US 16384 /* per-cycle handling time histogram, 1 us bins */

enum { CAN_ACK_ALWAYS, CAN_ACK_DATA };

typedef struct {
    app_t *app;
    can_bus_t bus;
    int lockstep;
    int64_t period_ns;
    int64_t step_timeout_ns;
    int timerfd;
    /* feedback of the cycle being assembled */
    int have[EXEMPLAR_CAN_JOINT_COUNT];  /* lockstep: of cur_seq; real time: since the last joint state */
    int fresh[EXEMPLAR_CAN_JOINT_COUNT]; /* a FEEDBACK came this cycle */
    float q[EXEMPLAR_CAN_JOINT_COUNT], qd[EXEMPLAR_CAN_JOINT_COUNT], tau[EXEMPLAR_CAN_JOINT_COUNT];
    int64_t missing[EXEMPLAR_CAN_JOINT_COUNT]; /* cycles since the drive's last feedback */
    int cur_valid;
    uint8_t cur_seq;
    int64_t cur_start_ns;
    int have_step;
    int64_t last_step;          /* unwrapped seq of the latest assembled step */
    uint8_t last_seq;
    uint8_t servo_seq;          /* SERVO seq of the latest cycle */
    int in_step;                /* lockstep: the step running answers cur_seq */
    /* box sample waiting for its lockstep step */
    int box_pending, box_valid;
    float box_theta;
    int64_t box_age_us;
    int have_box_seq;           /* lockstep: box_seq is the counter of the latest sample taken */
    uint8_t box_seq;
    /* upload (the latest UPLOAD_BEGIN) */
    int have_begin;
    int32_t up_id, up_size;
    uint32_t up_crc;
    int ack_mode, gap_reported, prev_status;
    int32_t prev_next;
    /* drives */
    int fault_node;
    int drive_error[EXEMPLAR_CAN_JOINT_COUNT];
    int clear_grace[EXEMPLAR_CAN_JOINT_COUNT]; /* heartbeats still forgiven after CLEAR_ERRORS */
    /* counters */
    uint8_t hb_counter, status_counter;
    int64_t last_hb_ns, cycles_since_hb;
    uint64_t ignored, late, limp_frames, stray_upload, partial_steps, repeats, box_repeats;
    /* the latest SERVO frames, sent again if the simulator repeats the step they answered */
    uint8_t servo_data[EXEMPLAR_CAN_BUS_COUNT][CANFD_MAX_DLEN];
    int servo_len[EXEMPLAR_CAN_BUS_COUNT];
    int64_t servo_sent_ns;
    /* per-cycle handling time */
    int64_t rx_ns_cycle;
    int rx_cycle_frames;        /* timer: frames read this cycle */
    uint64_t rx_deferred;       /* timer: drains cut short by the per-cycle frame budget */
    uint32_t hist_rx[CAN_HIST_US], hist_tx[CAN_HIST_US];
    int64_t max_rx_ns, max_tx_ns, hist_n;
} can_ctx_t;

extern can_ctx_t g_can;

/* can_rx.c: one received frame to its handler. */
void can_rx_dispatch(unsigned bus, const can_bus_frame_t *f);
/* can_steps.c: feedback sets -> joint states and steps. */
int can_steps_complete(void);
int64_t can_steps_unwrap(uint8_t seq);
void can_steps_run_lockstep(void);
void can_steps_deliver_realtime(void);
/* A decoded FEEDBACK of joint j: 1 if taken into the cycle, 0 if it repeats the step just run or is late. */
int can_steps_on_feedback(int j, uint8_t seq, float q, float qd, float tau);
/* can_drives.c: drive errors -> the core's drive fault; RESET clears them on the drives. */
void can_drives_report(int j, int error, const char *why);
void can_drives_on_heartbeat(int j, uint32_t error_bits, int error_state);
void can_drives_after_reset(void);
/* can_upload.c: UPLOAD_BEGIN/DATA -> chunks, and the UPLOAD_ACK rules. */
void can_upload_on_begin(const can_bus_frame_t *f);
void can_upload_on_data(const can_bus_frame_t *f);
void can_upload_send_ack(void *ctx, int64_t utime_us, const fw_ack_t *a);
int can_upload_layout_ok(void);
/* can_tx.c: SERVO, FW_HEARTBEAT, FW_STATUS. */
void can_tx_heartbeats(void);
void can_tx_command(void *ctx, int64_t utime_us, int64_t sequence, const fw_joint_command_t *c);
void can_tx_status(void *ctx, const app_status_t *s);
void can_tx_telemetry(void *ctx, int64_t utime_us, int64_t cycle, int state, int num_joints, const fw_terms_t *t);
/* can_stats.c: the per-cycle handling time histogram. */
void can_stats_add(uint32_t *h, int64_t ns, int64_t *max);
double can_stats_percentile_us(const uint32_t *h, int64_t n, double p);

#endif
