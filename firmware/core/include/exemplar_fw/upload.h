/* Plan upload: reassembles a plan table from chunks into a caller-owned
 * buffer, acknowledging each. Chunks must arrive in order; a gap (a lost
 * chunk) is answered with RESEND from the first missing byte, a duplicate with
 * OK, and a chunk of length 0 at offset 0 of the current upload_id is a probe
 * that reports how far the upload got (resume after an interruption). A
 * chunk at offset 0 with another upload_id (or size or CRC) starts a new
 * upload; one with data at offset 0 of a REFUSED upload starts it again. The CRC
 * runs along with the data, so completing costs only the value checks. A plan
 * is COMPLETE only when every byte arrived and fw_plan_parse accepted it, and
 * its CRC matches the chunks' plan_crc; otherwise REFUSED with the reason. */
#ifndef EXEMPLAR_FW_UPLOAD_H
#define EXEMPLAR_FW_UPLOAD_H

#include <stdint.h>

#include "exemplar_fw/plan_table.h"

typedef struct {
    int32_t upload_id;
    int32_t total_size;  /* bytes of the whole plan */
    uint32_t plan_crc;   /* CRC-32 of the whole plan (its last 4 bytes) */
    int32_t offset;
    int32_t length;      /* 0..FW_UPLOAD_CHUNK_MAX */
    const uint8_t *data;
} fw_chunk_t;

typedef struct {
    int32_t upload_id;
    int32_t next_offset; /* bytes received contiguously: resend from here */
    int status;          /* FW_UPLOAD_OK, _RESEND, _COMPLETE, _REFUSED */
    int reason;          /* plan reason when REFUSED */
    int malformed;       /* the chunk itself was bad (counted as an rx error) */
} fw_ack_t;

typedef struct {
    uint8_t *buf;
    uint32_t capacity;
    int status;          /* FW_UPLOAD_NONE, _OK (in progress), _COMPLETE, _REFUSED */
    int reason;
    int32_t upload_id;
    uint32_t total_size;
    uint32_t plan_crc;
    uint32_t next;       /* bytes received contiguously */
    uint32_t crc;        /* running CRC-32 state over [0, min(next, total - 4)) */
    fw_plan_t plan;      /* the parsed plan when COMPLETE */
} fw_upload_t;

void fw_upload_init(fw_upload_t *u, uint8_t *buf, uint32_t capacity);
fw_ack_t fw_upload_chunk(fw_upload_t *u, const fw_chunk_t *c, const fw_robot_t *robot);

#endif
