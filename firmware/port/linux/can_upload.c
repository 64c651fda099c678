/* CAN transport, plan upload over CAN (can/README.md): UPLOAD_BEGIN and
 * UPLOAD_DATA frames become the core's fw_chunk_t (EXEMPLAR_CAN_UPLOAD_FRAME_BYTES
 * plan bytes a frame, taken from the frame as they are), and UPLOAD_ACK goes
 * out by the README's rules: every BEGIN; of the data frames, a block
 * completed, the first frame after a gap (RESEND), the end (COMPLETE/REFUSED). */
#include <string.h>

#include "can_ctx.h"

void can_upload_on_begin(const can_bus_frame_t *f)
{
    struct exemplar_can_upload_begin_t m;
    fw_chunk_t c;
    if (f->len != EXEMPLAR_CAN_UPLOAD_BEGIN_LENGTH || exemplar_can_upload_begin_unpack(&m, f->data, f->len) != 0) {
        fw_report_rx_error(&g_can.app->fw);
        return;
    }
    g_can.have_begin = 1;
    g_can.up_id = m.upload_id;
    g_can.up_size = m.total_size > 0x7FFFFFFFu ? -1 : (int32_t)m.total_size;
    g_can.up_crc = m.plan_crc;
    memset(&c, 0, sizeof c); /* a probe chunk: offset 0, length 0 */
    c.upload_id = g_can.up_id;
    c.total_size = g_can.up_size;
    c.plan_crc = g_can.up_crc;
    g_can.ack_mode = CAN_ACK_ALWAYS;
    app_on_chunk(g_can.app, &c);
}

void can_upload_on_data(const can_bus_frame_t *f)
{
    struct exemplar_can_upload_data_t m;
    fw_chunk_t c;
    int32_t offset;
    if (f->len != EXEMPLAR_CAN_UPLOAD_DATA_LENGTH || exemplar_can_upload_data_unpack(&m, f->data, f->len) != 0) {
        fw_report_rx_error(&g_can.app->fw);
        return;
    }
    if (!g_can.have_begin || m.upload_id != g_can.up_id || g_can.up_size < 0) { /* of no upload we know */
        g_can.stray_upload++;
        return;
    }
    offset = (int32_t)m.frame_index * (int32_t)EXEMPLAR_CAN_UPLOAD_FRAME_BYTES;
    if (offset >= g_can.up_size) {
        fw_report_rx_error(&g_can.app->fw);
        return;
    }
    memset(&c, 0, sizeof c);
    c.upload_id = g_can.up_id;
    c.total_size = g_can.up_size;
    c.plan_crc = g_can.up_crc;
    c.offset = offset;
    c.length = g_can.up_size - offset < (int32_t)EXEMPLAR_CAN_UPLOAD_FRAME_BYTES
                   ? g_can.up_size - offset
                   : (int32_t)EXEMPLAR_CAN_UPLOAD_FRAME_BYTES;
    c.data = f->data + EXEMPLAR_CAN_UPLOAD_DATA_OFFSET; /* data_00.. as they are (checked at open) */
    g_can.ack_mode = CAN_ACK_DATA;
    app_on_chunk(g_can.app, &c);
}

void can_upload_send_ack(void *ctx, int64_t utime_us, const fw_ack_t *a)
{
    struct exemplar_can_upload_ack_t m;
    uint8_t d[EXEMPLAR_CAN_UPLOAD_ACK_LENGTH];
    int send = 0;
    (void)ctx; (void)utime_us;
    if (g_can.ack_mode == CAN_ACK_ALWAYS) {
        send = 1;
        g_can.gap_reported = 0;
    } else if (a->status == FW_UPLOAD_OK) {
        send = a->next_offset > g_can.prev_next &&
               a->next_offset % (int32_t)(EXEMPLAR_CAN_UPLOAD_FRAME_BYTES * EXEMPLAR_CAN_UPLOAD_BLOCK_FRAMES) == 0;
    } else if (a->status == FW_UPLOAD_RESEND) {
        send = !g_can.gap_reported;
        g_can.gap_reported = 1;
    } else {
        send = g_can.prev_status != a->status || a->next_offset != g_can.prev_next;
    }
    if (a->next_offset > g_can.prev_next) g_can.gap_reported = 0;
    g_can.prev_next = a->next_offset;
    g_can.prev_status = a->status;
    if (!send) return;
    m.upload_id = (uint16_t)((uint32_t)a->upload_id & EXEMPLAR_CAN_UPLOAD_ID_MASK);
    m.status = (uint8_t)a->status;
    m.next_offset = a->next_offset < 0 ? 0u : (uint32_t)a->next_offset;
    m.reason = a->status == FW_UPLOAD_REFUSED ? a->reason : 0;
    if (exemplar_can_upload_ack_pack(d, &m, sizeof d) > 0)
        (void)can_bus_send(&g_can.bus, EXEMPLAR_CAN_BUS_TORSO, EXEMPLAR_CAN_UPLOAD_ACK_FRAME_ID, d, sizeof d);
}

/* UPLOAD_DATA's plan bytes are taken from the frame as they are: check once that
 * the generated packer puts data_00 at byte EXEMPLAR_CAN_UPLOAD_DATA_OFFSET and
 * the last data byte (data_59, a generated field name) at the frame's end. */
int can_upload_layout_ok(void)
{
    struct exemplar_can_upload_data_t m;
    uint8_t d[EXEMPLAR_CAN_UPLOAD_DATA_LENGTH];
    memset(&m, 0, sizeof m);
    m.data_00 = 0xA5;
    m.data_59 = 0x5A;
    return exemplar_can_upload_data_pack(d, &m, sizeof d) == (int)sizeof d &&
           sizeof d == EXEMPLAR_CAN_UPLOAD_DATA_OFFSET + EXEMPLAR_CAN_UPLOAD_FRAME_BYTES &&
           d[EXEMPLAR_CAN_UPLOAD_DATA_OFFSET] == 0xA5 && d[sizeof d - 1u] == 0x5A;
}
