/* Chunked plan upload with acknowledgements and resume (rules in upload.h). */
#include "exemplar_fw/upload.h"

#include <string.h>

#include "exemplar_fw/plan_crc.h"

void fw_upload_init(fw_upload_t *u, uint8_t *buf, uint32_t capacity)
{
    memset(u, 0, sizeof *u);
    u->buf = buf;
    u->capacity = capacity;
    u->status = FW_UPLOAD_NONE;
}

static fw_ack_t ack(const fw_upload_t *u, int status, int malformed)
{
    fw_ack_t a;
    a.upload_id = u->upload_id;
    a.next_offset = (int32_t)u->next;
    a.status = status;
    a.reason = status == FW_UPLOAD_REFUSED ? u->reason : 0;
    a.malformed = malformed;
    return a;
}

static fw_ack_t start(fw_upload_t *u, const fw_chunk_t *c)
{
    u->upload_id = c->upload_id;
    u->total_size = (uint32_t)c->total_size;
    u->plan_crc = c->plan_crc;
    u->next = 0;
    u->crc = PLAN_CRC32_INIT;
    memset(&u->plan, 0, sizeof u->plan);
    if (c->total_size < 96 || (uint32_t)c->total_size > u->capacity || c->total_size % 4 != 0) {
        /* The document's order (rows 1-4): a table shorter than its fixed header
         * is size_mismatch whatever it holds; otherwise the magic and version in
         * the first chunk are judged before the size. */
        const fw_plan_reason_t first =
            c->total_size < 96 ? FW_PLAN_OK : fw_plan_check_start(c->data, (uint32_t)c->length);
        u->status = FW_UPLOAD_REFUSED;
        u->reason = (int)(first != FW_PLAN_OK ? first : FW_PLAN_SIZE_MISMATCH);
        return ack(u, FW_UPLOAD_REFUSED, 0);
    }
    u->status = FW_UPLOAD_OK;
    u->reason = 0;
    return ack(u, FW_UPLOAD_OK, 0);
}

static void finish(fw_upload_t *u, const fw_robot_t *robot)
{
    const uint32_t prefix = plan_crc32_final(u->crc);
    int r = fw_plan_parse(&u->plan, u->buf, u->total_size, robot, &prefix);
    if (r == FW_PLAN_OK && u->plan.crc != u->plan_crc) r = FW_PLAN_CRC_MISMATCH;
    if (r != FW_PLAN_OK) memset(&u->plan, 0, sizeof u->plan);
    u->status = r == FW_PLAN_OK ? FW_UPLOAD_COMPLETE : FW_UPLOAD_REFUSED;
    u->reason = r;
}

fw_ack_t fw_upload_chunk(fw_upload_t *u, const fw_chunk_t *c, const fw_robot_t *robot)
{
    uint32_t end, from, crc_end;
    const int same = u->status != FW_UPLOAD_NONE && c->upload_id == u->upload_id &&
                     (uint32_t)c->total_size == u->total_size && c->plan_crc == u->plan_crc;
    if (c->length < 0 || c->length > FW_UPLOAD_CHUNK_MAX || c->offset < 0 || c->total_size < 0 ||
        (c->length > 0 && c->data == 0)) {
        fw_ack_t a = ack(u, FW_UPLOAD_RESEND, 1);
        if (!same) a.next_offset = 0;
        return a;
    }
    if (same && u->status == FW_UPLOAD_REFUSED && c->offset == 0 && c->length > 0) {
        fw_ack_t a = start(u, c); /* a refused upload sent again from its start: try again */
        if (a.status == FW_UPLOAD_REFUSED) return a;
    } else if (!same) {
        fw_ack_t a;
        if (c->offset != 0) { /* not the start of a new upload: ask for it */
            a = ack(u, FW_UPLOAD_RESEND, 0);
            a.upload_id = c->upload_id;
            a.next_offset = 0;
            return a;
        }
        a = start(u, c);
        if (a.status == FW_UPLOAD_REFUSED || c->length == 0) return a;
    }
    if (u->status == FW_UPLOAD_COMPLETE || u->status == FW_UPLOAD_REFUSED) return ack(u, u->status, 0);
    if ((uint32_t)c->offset > u->next) return ack(u, FW_UPLOAD_RESEND, 0); /* a chunk was lost */
    end = (uint32_t)c->offset + (uint32_t)c->length;
    if (end > u->total_size) return ack(u, FW_UPLOAD_RESEND, 1);
    if (end <= u->next) return ack(u, FW_UPLOAD_OK, 0); /* duplicate or probe */
    from = u->next;
    memcpy(u->buf + from, c->data + (from - (uint32_t)c->offset), end - from);
    crc_end = end < u->total_size - 4u ? end : u->total_size - 4u;
    if (crc_end > from) u->crc = plan_crc32_update(u->crc, u->buf + from, crc_end - from);
    u->next = end;
    if (u->next == u->total_size) finish(u, robot);
    return ack(u, u->status, 0);
}
