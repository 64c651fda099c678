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
 * buffers: 256 KiB holds the standard 17-joint layout up to 1607 samples
 * (16.1 s at 100 Hz). 128 KiB (797 samples) was too small once plans got
 * the 1.5 s lead-in from the robot's posture: the 0.8 s pre-roll, the lead-in
 * and a demonstration slowed 2x reach 8.3 s. The core takes any size it is
 * given. */
#ifndef FW_PLAN_BUFFER_BYTES
#define FW_PLAN_BUFFER_BYTES (256u * 1024u)
#endif
/* Largest data of one upload chunk (plan_chunk_t.data). */
#define FW_UPLOAD_CHUNK_MAX 1024

#endif
