/* Compile-time maxima of the core (no heap: every array has its size here). */
#ifndef EXEMPLAR_FW_LIMITS_H
#define EXEMPLAR_FW_LIMITS_H

/* Joints the firmware can drive: the fixed arrays of the LCM messages (24). */
#define FW_MAX_JOINTS 24
/* Hands of the plan table (0 right, 1 left). */
#define FW_HANDS 2
/* Plan table channel and joint limits of docs/plan-format.md. */
#define FW_PLAN_MAX_TABLE_JOINTS 64
#define FW_PLAN_MAX_CHANNELS 512
/* Default plan buffer size (bytes) the Linux port gives each of its two plan
 * buffers: 128 KiB holds the standard 17-joint layout up to 804 samples
 * (8.0 s at 100 Hz). The core takes any size it is given. */
#ifndef FW_PLAN_BUFFER_BYTES
#define FW_PLAN_BUFFER_BYTES (128u * 1024u)
#endif
/* Largest data of one upload chunk (plan_chunk_t.data). */
#define FW_UPLOAD_CHUNK_MAX 1024

#endif
