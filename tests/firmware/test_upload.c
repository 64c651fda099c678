/* Plan upload: in order, lost chunks (RESEND), duplicates, probe and resume,
 * new uploads, size and CRC refusals (a size refusal in the document's order),
 * malformed chunks; the real plan in
 * several chunk sizes; an upload while RUNNING leaves the running plan alone. */
#include <string.h>

#include "fw_test_util.h"

static fw_t fw;

static void fresh_fw(uint32_t identity, int joints)
{
    fw_config_t cfg;
    tu_config(&cfg, identity, joints);
    tu_init(&fw, &cfg);
}

static fw_ack_t chunk(int32_t id, uint32_t offset, uint32_t length)
{
    fw_chunk_t c;
    memset(&c, 0, sizeof c);
    c.upload_id = id;
    c.total_size = (int32_t)tu_plan_len;
    c.plan_crc = fw_rd_u32(tu_plan + tu_plan_len - 4);
    c.offset = (int32_t)offset;
    c.length = (int32_t)length;
    c.data = tu_plan + offset;
    return fw_upload(&fw, &c);
}

static void test_in_order_lost_duplicate(void **state)
{
    fw_ack_t a;
    uint32_t n;
    (void)state;
    fresh_fw(TU_ID, TU_J);
    n = tu_build(NULL, 40, NULL); /* 2232 bytes: chunks 0-1000, 1000-2000, 2000-end */
    assert_int_equal(fw.upload.status, FW_UPLOAD_NONE);
    a = chunk(11, 0, 1000);
    assert_int_equal(a.status, FW_UPLOAD_OK);
    assert_int_equal(a.next_offset, 1000);
    assert_int_equal(a.upload_id, 11);
    a = chunk(11, 2000, n - 2000); /* 1000-2000 was lost */
    assert_int_equal(a.status, FW_UPLOAD_RESEND);
    assert_int_equal(a.next_offset, 1000);
    a = chunk(11, 0, 1000); /* a duplicate */
    assert_int_equal(a.status, FW_UPLOAD_OK);
    assert_int_equal(a.next_offset, 1000);
    a = chunk(11, 500, 1000); /* overlapping: the new half is taken */
    assert_int_equal(a.status, FW_UPLOAD_OK);
    assert_int_equal(a.next_offset, 1500);
    a = chunk(11, 1500, 500);
    assert_int_equal(a.next_offset, 2000);
    assert_int_equal(tu_cmd(&fw, FW_CMD_LOAD), FW_REFUSE_UPLOAD_INCOMPLETE);
    a = chunk(11, 2000, n - 2000);
    assert_int_equal(a.status, FW_UPLOAD_COMPLETE);
    assert_int_equal(a.next_offset, (int32_t)n);
    a = chunk(11, 2000, n - 2000); /* re-sent after completion */
    assert_int_equal(a.status, FW_UPLOAD_COMPLETE);
    assert_int_equal(fw.rx_errors, 0);
    assert_int_equal(tu_cmd(&fw, FW_CMD_LOAD), 0);
    assert_int_equal(fw.plan.sample_count, 40);
    assert_int_equal(fw.upload.status, FW_UPLOAD_NONE); /* the upload was taken */
}

static void test_probe_and_resume(void **state)
{
    fw_ack_t a;
    uint32_t n, off;
    (void)state;
    fresh_fw(TU_ID, TU_J);
    n = tu_build(NULL, 40, NULL);
    for (off = 0; off < n / 2; off += 256) chunk(21, off, 256); /* the uploader dies half way */
    a = chunk(21, 0, 0); /* a new uploader probes with the same id */
    assert_int_equal(a.status, FW_UPLOAD_OK);
    assert_int_equal(a.next_offset, (int32_t)off);
    for (off = (uint32_t)a.next_offset; off < n; off += 256) a = chunk(21, off, off + 256 > n ? n - off : 256);
    assert_int_equal(a.status, FW_UPLOAD_COMPLETE);
    a = chunk(21, 0, 0); /* a probe of a complete upload */
    assert_int_equal(a.status, FW_UPLOAD_COMPLETE);
    /* a probe with another id starts a new upload */
    a = chunk(22, 0, 0);
    assert_int_equal(a.status, FW_UPLOAD_OK);
    assert_int_equal(a.next_offset, 0);
    assert_int_equal(a.upload_id, 22);
}

static void test_new_upload_and_strangers(void **state)
{
    fw_ack_t a;
    uint32_t n;
    (void)state;
    fresh_fw(TU_ID, TU_J);
    n = tu_build(NULL, 40, NULL);
    chunk(31, 0, 1000);
    a = chunk(32, 1000, 1000); /* another id, not at its start: ask it for 0, keep ours */
    assert_int_equal(a.status, FW_UPLOAD_RESEND);
    assert_int_equal(a.upload_id, 32);
    assert_int_equal(a.next_offset, 0);
    assert_int_equal(fw.upload.upload_id, 31);
    assert_int_equal(fw.upload.next, 1000);
    a = chunk(32, 0, 1000); /* another id at its start: it replaces ours */
    assert_int_equal(a.status, FW_UPLOAD_OK);
    assert_int_equal(fw.upload.upload_id, 32);
    assert_int_equal(chunk(32, 1000, 1000).status, FW_UPLOAD_OK);
    a = chunk(32, 2000, n - 2000);
    assert_int_equal(a.status, FW_UPLOAD_COMPLETE);
}

static void test_refusals(void **state)
{
    fw_chunk_t c;
    fw_ack_t a;
    uint32_t n;
    (void)state;
    fresh_fw(TU_ID, TU_J);
    n = tu_build(NULL, 40, NULL);
    memset(&c, 0, sizeof c);
    c.upload_id = 41; c.data = tu_plan; c.length = 100;
    c.total_size = FW_PLAN_BUFFER_BYTES + 4; /* bigger than the buffer */
    a = fw_upload(&fw, &c);
    assert_int_equal(a.status, FW_UPLOAD_REFUSED);
    assert_int_equal(a.reason, FW_PLAN_SIZE_MISMATCH);
    assert_int_equal(fw.last_refusal, FW_PLAN_SIZE_MISMATCH);
    c.upload_id = 42; c.total_size = 1002; /* not a multiple of 4 */
    assert_int_equal(fw_upload(&fw, &c).status, FW_UPLOAD_REFUSED);
    c.upload_id = 43; c.total_size = 64; /* shorter than the header */
    assert_int_equal(fw_upload(&fw, &c).status, FW_UPLOAD_REFUSED);
    assert_int_equal(tu_cmd(&fw, FW_CMD_LOAD), FW_PLAN_SIZE_MISMATCH);
    /* a size refused at the first chunk names the defect the document's order
     * reaches first: the magic, then the version (a table of 64 bytes is too
     * short for either: size_mismatch whatever it holds) */
    {
        uint8_t head[100];
        memcpy(head, tu_plan, sizeof head);
        head[1] ^= 0x04u;
        c.data = head;
        c.upload_id = 141; c.total_size = 1002;
        assert_int_equal(fw_upload(&fw, &c).reason, FW_PLAN_BAD_MAGIC);
        c.upload_id = 142; c.total_size = FW_PLAN_BUFFER_BYTES + 4;
        assert_int_equal(fw_upload(&fw, &c).reason, FW_PLAN_BAD_MAGIC);
        c.upload_id = 143; c.total_size = 64;
        assert_int_equal(fw_upload(&fw, &c).reason, FW_PLAN_SIZE_MISMATCH);
        head[1] ^= 0x04u;
        head[4] = 2u;
        c.upload_id = 144; c.total_size = 1002;
        assert_int_equal(fw_upload(&fw, &c).reason, FW_PLAN_UNSUPPORTED_VERSION);
        c.length = 5; /* too little to see the version: the size decides */
        c.upload_id = 145;
        assert_int_equal(fw_upload(&fw, &c).reason, FW_PLAN_SIZE_MISMATCH);
        c.data = tu_plan; c.length = 100;
    }
    /* malformed chunks: RESEND, counted as rx errors */
    c.upload_id = 44; c.total_size = (int32_t)n; c.length = 1025;
    a = fw_upload(&fw, &c);
    assert_int_equal(a.status, FW_UPLOAD_RESEND);
    c.length = -1;
    assert_int_equal(fw_upload(&fw, &c).status, FW_UPLOAD_RESEND);
    c.length = 100; c.offset = -5;
    assert_int_equal(fw_upload(&fw, &c).status, FW_UPLOAD_RESEND);
    assert_int_equal(fw.rx_errors, 3);
    chunk(45, 0, 1000);
    a = chunk(45, 1000, n); /* past the end */
    assert_int_equal(a.status, FW_UPLOAD_RESEND);
    assert_int_equal(a.next_offset, 1000);
    assert_int_equal(fw.rx_errors, 4);
    /* a flipped byte: refused with crc_mismatch, never loadable */
    tu_plan[1234] ^= 0x20u;
    a = tu_upload(&fw, tu_plan, n, 46, 1024);
    assert_int_equal(a.status, FW_UPLOAD_REFUSED);
    assert_int_equal(a.reason, FW_PLAN_CRC_MISMATCH);
    assert_int_equal(tu_cmd(&fw, FW_CMD_LOAD), FW_PLAN_CRC_MISMATCH);
    tu_plan[1234] ^= 0x20u;
    assert_int_equal(chunk(46, 0, 0).status, FW_UPLOAD_REFUSED); /* a probe: still refused */
    a = tu_upload(&fw, tu_plan, n, 46, 1024); /* the same id from its start again: a new try */
    assert_int_equal(a.status, FW_UPLOAD_COMPLETE);
    /* consistent bytes, but the chunks announce another CRC */
    memset(&c, 0, sizeof c);
    c.upload_id = 47; c.total_size = (int32_t)n; c.plan_crc = fw_rd_u32(tu_plan + n - 4) ^ 1u;
    for (c.offset = 0; c.offset < (int32_t)n; c.offset += 1024) {
        c.length = (int32_t)n - c.offset < 1024 ? (int32_t)n - c.offset : 1024;
        c.data = tu_plan + c.offset;
        a = fw_upload(&fw, &c);
    }
    assert_int_equal(a.status, FW_UPLOAD_REFUSED);
    assert_int_equal(a.reason, FW_PLAN_CRC_MISMATCH);
    /* a valid table for another robot: robot_mismatch */
    fresh_fw(TU_ID + 1, TU_J);
    a = tu_upload(&fw, tu_plan, n, 48, 1024);
    assert_int_equal(a.status, FW_UPLOAD_REFUSED);
    assert_int_equal(a.reason, FW_PLAN_ROBOT_MISMATCH);
    assert_int_equal(fw.state, FW_STATE_IDLE);
}

static void test_real_plan_in_any_chunk_size(void **state)
{
    static const int sizes[] = {1024, 1000, 333, 7, 4};
    fw_plan_t direct;
    fw_robot_t r;
    size_t i;
    (void)state;
    tu_read_real_plan();
    r.identity = tu_real_identity();
    r.joints = 17;
    assert_int_equal(fw_plan_parse(&direct, tu_plan, tu_plan_len, &r, NULL), FW_PLAN_OK);
    for (i = 0; i < sizeof sizes / sizeof sizes[0]; ++i) {
        fw_ack_t a;
        fresh_fw(r.identity, 17);
        a = tu_upload(&fw, tu_plan, tu_plan_len, (int32_t)(100 + i), sizes[i]);
        assert_int_equal(a.status, FW_UPLOAD_COMPLETE);
        assert_int_equal(fw.upload.plan.crc, direct.crc);
        assert_int_equal(tu_cmd(&fw, FW_CMD_LOAD), 0);
        assert_memory_equal(fw.plan.bytes, tu_plan, tu_plan_len);
        assert_memory_equal(fw.plan.slot, direct.slot, sizeof direct.slot);
        assert_memory_equal(fw.plan.joint, direct.joint, sizeof direct.joint);
    }
}

static void test_upload_while_running(void **state)
{
    fw_joint_state_t js;
    fw_box_sample_t box;
    fw_outputs_t out;
    const uint8_t *running_bytes;
    uint8_t copy[4096];
    int64_t now = 0;
    (void)state;
    tu_to_running(&fw, &now, &js, &box);
    running_bytes = fw.plan.bytes;
    memcpy(copy, running_bytes, tu_plan_len);
    tu_build(NULL, 30, NULL); /* another plan, into the other buffer */
    assert_int_equal(tu_upload(&fw, tu_plan, tu_plan_len, 77, 512).status, FW_UPLOAD_COMPLETE);
    assert_ptr_equal(fw.plan.bytes, running_bytes);
    assert_memory_equal(fw.plan.bytes, copy, fw.plan.total_size);
    assert_int_equal(fw.plan.sample_count, 11);
    tu_step(&fw, now, &js, NULL, &out);
    assert_int_equal(fw.state, FW_STATE_RUNNING);
    assert_int_equal(tu_cmd(&fw, FW_CMD_LOAD), FW_REFUSE_WRONG_STATE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_in_order_lost_duplicate),
        cmocka_unit_test(test_probe_and_resume),
        cmocka_unit_test(test_new_upload_and_strangers),
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_real_plan_in_any_chunk_size),
        cmocka_unit_test(test_upload_while_running),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
