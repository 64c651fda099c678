/* Fuzz harness: the firmware core's plan upload (fw_upload, chunk by chunk),
 * its plan-table validation (fw_plan_parse) and CMD_LOAD.
 *
 * Input: a plan table file (corpus: real tables, cut to a few rows). Each input
 * is tried twice: as it is, and repaired (length rounded down to 4, total_size
 * set to it, CRC recomputed) so that mutations reach the checks behind the CRC.
 * Each try uploads the bytes in chunks whose lengths and order (probes,
 * duplicates, a chunk past a gap, malformed chunks, an interrupting upload)
 * follow from the bytes, and checks:
 *   - every ack: next_offset is what was received contiguously, a gap asks
 *     for a resend from it, a malformed chunk counts one rx error;
 *   - the upload's verdict is fw_plan_parse's on the same bytes (COMPLETE iff
 *     parse says ok, REFUSED with parse's reason otherwise); a size refused at
 *     the first chunk follows the document's order (magic and version in that
 *     chunk first: fw_plan_check_start);
 *   - CMD_LOAD is accepted iff the upload is COMPLETE, and then the plan in
 *     use has the table's CRC, samples and period;
 *   - a loaded plan samples (fw_plan_sample) to finite values at any time. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "exemplar_fw/fw.h"
#include "exemplar_fw/plan_crc.h"
#include "fuzz_fw.h"

#define CAP 16384u /* plan buffers (the port's are 256 KiB; the limit is checked the same way) */

static uint8_t g_a[CAP], g_b[CAP];
static uint8_t g_plan[CAP + 64];
static uint8_t g_other[FW_UPLOAD_CHUNK_MAX];

static uint32_t rng(uint32_t *s)
{
    uint32_t x = *s;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    return *s = x ? x : 0x9E3779B9u;
}

static void put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static fw_ack_t send(fw_t *fw, int32_t id, uint32_t total, uint32_t crc, int32_t off, int32_t len, const uint8_t *d)
{
    fw_chunk_t c;
    c.upload_id = id;
    c.total_size = (int32_t)total;
    c.plan_crc = crc;
    c.offset = off;
    c.length = len;
    c.data = d;
    return fw_upload(fw, &c);
}

static void check_sample(const fw_plan_t *p, int64_t t)
{
    fw_setpoint_t sp;
    int j;
    fw_plan_sample(p, t, &sp);
    for (j = 0; j < (int)p->joint_count; ++j) {
        FZ_CHECK(isfinite(sp.q[j]) && isfinite(sp.qd[j]) && isfinite(sp.tau_id[j]) && isfinite(sp.tau_contact[j]));
        /* validated rows lie within the joint limits (with the quantisation tolerance) */
        FZ_CHECK(sp.q[j] >= p->joint[j].lower - 2.0f * p->slot[FW_SLOT_Q(j)].scale - 1e-3f);
        FZ_CHECK(sp.q[j] <= p->joint[j].upper + 2.0f * p->slot[FW_SLOT_Q(j)].scale + 1e-3f);
    }
    FZ_CHECK(isfinite(sp.box_theta) && isfinite(sp.box_thetad) && isfinite(sp.box_torque));
    for (j = 0; j < FW_HANDS; ++j) FZ_CHECK(sp.contact_active[j] >= 0.0f && sp.contact_active[j] <= 1.0f);
}

static void run(const uint8_t *plan, uint32_t n, uint32_t seed)
{
    const fw_robot_t robot = fz_robot();
    fw_config_t cfg;
    fw_t fw;
    fw_plan_t ref;
    fw_ack_t a;
    fw_command_t load;
    fw_snapshot_t s;
    const int32_t id = (int32_t)(1u + (seed & 0xFFFFu));
    const uint32_t crc = n >= 4u ? fw_rd_u32(plan + n - 4u) : 0u;
    const int expected = fw_plan_parse(&ref, plan, n, &robot, NULL);
    uint32_t off = 0, prev_off = 0, prev_len = 0, iter = 0, st = seed | 1u;
    int64_t rx = 0;
    int status = FW_UPLOAD_NONE, reason = 0;

    if (n == 0u) return; /* nothing to send */
    fw_config_default(&cfg, &robot);
    fw_init(&fw, &cfg, g_a, g_b, CAP);
    FZ_CHECK(expected != FW_PLAN_OK || ref.bytes == plan);

    while (off < n && iter++ < 4096u) {
        const uint32_t r = rng(&st);
        const uint32_t len = (r & 0x100u) ? FW_UPLOAD_CHUNK_MAX : 1u + (r >> 16) % FW_UPLOAD_CHUNK_MAX;
        const uint32_t take = len < n - off ? len : n - off;
        switch ((r >> 9) & 15u) {
        case 0: /* probe: how far did it get? */
            a = send(&fw, id, n, crc, 0, 0, NULL);
            if (a.status == FW_UPLOAD_OK) FZ_CHECK(a.next_offset == (int32_t)off);
            break;
        case 1: /* the previous chunk again */
            if (prev_len == 0u) break;
            a = send(&fw, id, n, crc, (int32_t)prev_off, (int32_t)prev_len, plan + prev_off);
            FZ_CHECK(a.status == FW_UPLOAD_OK && a.next_offset == (int32_t)off && !a.malformed);
            break;
        case 2: /* a chunk lost: the next one is past a gap */
            if (off == 0u || off + take >= n) break;
            a = send(&fw, id, n, crc, (int32_t)(off + 1u), (int32_t)(take - 1u), plan + off + 1u);
            FZ_CHECK(a.status == FW_UPLOAD_RESEND && a.next_offset == (int32_t)off && !a.malformed);
            break;
        case 3: /* malformed: a length out of range */
            a = send(&fw, id, n, crc, (int32_t)off, (r & 1u) ? -1 : (int32_t)FW_UPLOAD_CHUNK_MAX + 1, plan + off);
            FZ_CHECK(a.status == FW_UPLOAD_RESEND && a.malformed);
            ++rx;
            break;
        case 4: /* another upload begins (and the first one starts over) */
            if ((r >> 24) != 0u) break;
            memset(g_other, 0x5A, sizeof g_other);
            a = send(&fw, id + 1, 4096u, 0u, 0, 16, g_other);
            FZ_CHECK(a.upload_id == id + 1 && a.status == FW_UPLOAD_OK && a.next_offset == 16);
            off = 0;
            prev_len = 0;
            break;
        default:
            a = send(&fw, id, n, crc, (int32_t)off, (int32_t)take, plan + off);
            FZ_CHECK(!a.malformed && a.upload_id == id);
            if (a.status == FW_UPLOAD_REFUSED && a.next_offset == 0) { /* refused at its start: the size */
                /* in the document's order: magic and version in this first chunk
                 * before the size, unless the table is shorter than its header */
                const int first = n < 96u ? FW_PLAN_OK : fw_plan_check_start(plan, take);
                FZ_CHECK(off == 0u);
                FZ_CHECK(n < 96u || n % 4u != 0u || n > CAP);
                FZ_CHECK(a.reason == (first != FW_PLAN_OK ? first : FW_PLAN_SIZE_MISMATCH));
                /* where the parser sees the whole table, it has the same reason */
                if (n <= CAP && (n < 96u || take >= 6u)) FZ_CHECK(a.reason == expected);
                status = a.status;
                reason = a.reason;
                off = n;
                break;
            }
            FZ_CHECK(a.next_offset == (int32_t)(off + take));
            prev_off = off;
            prev_len = take;
            off += take;
            status = a.status;
            reason = a.reason;
            FZ_CHECK(off == n ? (status == FW_UPLOAD_COMPLETE || status == FW_UPLOAD_REFUSED) : status == FW_UPLOAD_OK);
            break;
        }
        fw_get_snapshot(&fw, &s);
        FZ_CHECK(s.rx_errors == rx && s.state == FW_STATE_IDLE);
    }
    if (off < n) return; /* the iteration bound: not finished */

    /* the verdict, as the parser has it (size refusals at the start are the upload's own) */
    if (n >= 96u && n % 4u == 0u && n <= CAP) {
        FZ_CHECK((status == FW_UPLOAD_COMPLETE) == (expected == FW_PLAN_OK));
        if (status == FW_UPLOAD_REFUSED) FZ_CHECK(reason == expected);
    } else if (n < 96u) {
        FZ_CHECK(status == FW_UPLOAD_REFUSED && reason == FW_PLAN_SIZE_MISMATCH && expected == FW_PLAN_SIZE_MISMATCH);
    }

    memset(&load, 0, sizeof load);
    load.command = FW_CMD_LOAD;
    load.sequence = 7;
    {
        const int r = fw_command(&fw, &load);
        fw_get_snapshot(&fw, &s);
        FZ_CHECK(s.last_command_sequence == 7 && s.last_refusal == r);
        if (status == FW_UPLOAD_COMPLETE) {
            FZ_CHECK(r == 0 && s.state == FW_STATE_LOADED && s.have_plan);
            FZ_CHECK(s.plan_crc == ref.crc && s.plan_samples == ref.sample_count && s.plan_period_us == ref.period_us);
            FZ_CHECK(fw.plan.bytes != NULL && memcmp(fw.plan.bytes, plan, n) == 0);
            {
                const int64_t end = fw_plan_duration_ns(&fw.plan), period = (int64_t)fw.plan.period_us * 1000;
                check_sample(&fw.plan, -1);
                check_sample(&fw.plan, 0);
                check_sample(&fw.plan, period / 3);
                check_sample(&fw.plan, end / 2 + 1);
                check_sample(&fw.plan, end - 1);
                check_sample(&fw.plan, end);
                check_sample(&fw.plan, end + period + 12345);
            }
        } else {
            FZ_CHECK(r == reason && r != 0 && s.state == FW_STATE_IDLE && !s.have_plan);
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const uint32_t seed = plan_crc32(data, size);
    uint32_t n = (uint32_t)size;
    if (size > CAP + 32u) return 0;
    memcpy(g_plan, data, size);
    run(g_plan, n, seed);
    /* repaired: a whole number of words, its own length in total_size, a fresh CRC */
    n &= ~3u;
    if (n < 96u) return 0;
    memcpy(g_plan, data, n);
    put_u32(g_plan + 8, n);
    put_u32(g_plan + n - 4u, plan_crc32(g_plan, n - 4u));
    run(g_plan, n, seed ^ 0xA5A5A5A5u);
    return 0;
}
