/* Fuzz harness: the firmware's LCM receive path, the lcm-gen C decoders of the
 * four messages exemplar-fw receives (joint_state_t, box_state_t,
 * fw_command_t, plan_chunk_t) and firmware/port/linux/lcm_transport.c's
 * handlers (included below, so its static handlers are called as LCM's
 * generated handler stubs call them: decode, handler, cleanup) with the real
 * app and core behind them; publishing goes to this file's counting stubs.
 *
 * Input: byte 0 picks lockstep or real time; then records
 *   [channel % 4][length u16][length bytes of an encoded message]
 * (an encoded LCM message: the 8-byte type hash, then the fields; corpus:
 * messages as the simulator and the host send them).
 * Invariants: a message that decodes re-encodes to the same bytes and
 * decodes again to the same struct; the core stays consistent (FAULT iff
 * fault bits); rx_errors never go back. */
#include "../firmware/port/linux/lcm_transport.c"

#include <math.h>

#include "clock.h"
#include "fuzz_fw.h"
#include "fuzz_input.h"

static uint64_t g_published;
static uint8_t g_msg[65536], g_again[65536];

static void pub_command(void *ctx, int64_t utime_us, int64_t sequence, const fw_joint_command_t *c)
{
    int j;
    (void)ctx; (void)utime_us; (void)sequence;
#ifdef FZ_TRACE
    for (j = 0; j < FW_MAX_JOINTS; ++j)
        if (!isfinite(c->torque[j]))
            fprintf(stderr, "mode %d joint %d torque %g state %d q %g qd %g\n", c->mode, j, (double)c->torque[j],
                    (int)g_app->fw.state, (double)g_app->fw.joint.q[j], (double)g_app->fw.joint.qd[j]);
#endif
    for (j = 0; j < FW_MAX_JOINTS; ++j) FZ_CHECK(isfinite(c->torque[j]));
    g_published++;
}
static void pub_status(void *ctx, const app_status_t *s) { (void)ctx; (void)s; g_published++; }
static void pub_telemetry(void *ctx, int64_t u, int64_t cycle, int state, int nj, const fw_terms_t *t)
{
    (void)ctx; (void)u; (void)cycle; (void)state; (void)nj; (void)t;
    g_published++;
}
static void pub_ack(void *ctx, int64_t utime_us, const fw_ack_t *a) { (void)ctx; (void)utime_us; (void)a; g_published++; }

/* decode -> (re-encode, decode: the same) -> the transport's handler -> cleanup */
#define DELIVER(T, handler)                                                                   \
    do {                                                                                      \
        T m, m2;                                                                              \
        int n, n2;                                                                            \
        memset(&m, 0, sizeof m);                                                              \
        memset(&m2, 0, sizeof m2);                                                            \
        n = T##_decode(g_msg, 0, (int)len, &m);                                               \
        if (n < 0) break;                                                                     \
        FZ_CHECK(n <= (int)len && T##_encoded_size(&m) == n);                                 \
        FZ_CHECK(T##_encode(g_again, 0, (int)sizeof g_again, &m) == n);                       \
        FZ_CHECK(memcmp(g_again, g_msg, (size_t)n) == 0);                                     \
        n2 = T##_decode(g_again, 0, n, &m2);                                                  \
        FZ_CHECK(n2 == n && memcmp(&m, &m2, sizeof m) == 0);                                  \
        T##_decode_cleanup(&m2);                                                              \
        handler(NULL, "fuzz", &m, NULL);                                                      \
        T##_decode_cleanup(&m);                                                               \
    } while (0)

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static app_t app;
    const fw_robot_t robot = fz_robot();
    fw_config_t cfg;
    app_transport_t tx;
    fz_in_t in;
    int64_t rx = 0;
    int lockstep, messages = 0;
    in.p = data;
    in.n = size;
    lockstep = (fz_u8(&in) & 1u) != 0u;
    fw_config_default(&cfg, &robot);
    memset(&tx, 0, sizeof tx);
    tx.command = pub_command;
    tx.status = pub_status;
    tx.telemetry = pub_telemetry;
    tx.ack = pub_ack;
    app_init(&app, &cfg, &tx, lockstep ? APP_TIMING_LOCKSTEP : APP_TIMING_TIMER, 1000.0);
    app.quiet = 1;
    g_app = &app;
    while (fz_left(&in) && messages++ < 256) {
        const uint8_t channel = fz_u8(&in);
        const uint16_t want = fz_u16(&in);
        const size_t len = fz_bytes(&in, g_msg, want);
        fw_snapshot_t s;
        switch (channel % 4u) {
        case 0: DELIVER(exemplar_joint_state_t, on_joint_state); break;
        case 1: DELIVER(exemplar_box_state_t, on_box_state); break;
        case 2: DELIVER(exemplar_fw_command_t, on_command); break;
        default: DELIVER(exemplar_plan_chunk_t, on_chunk); break;
        }
        if (!lockstep && (channel & 0x80u)) app_step(&app, clock_mono_ns(), clock_wall_us()); /* the timer's step */
        fw_get_snapshot(&app.fw, &s);
        FZ_CHECK(s.rx_errors >= rx);
        rx = s.rx_errors;
        FZ_CHECK((s.state == FW_STATE_FAULT) == (s.fault_bits != 0u));
    }
    return 0;
}
