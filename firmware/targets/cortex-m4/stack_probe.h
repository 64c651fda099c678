/* Stack high-water mark: paint the unused stack with a pattern at start, and
 * later find how deep the pattern was overwritten (link.ld's stack). */
#ifndef EXEMPLAR_FW_STACK_PROBE_H
#define EXEMPLAR_FW_STACK_PROBE_H

#include <stdint.h>

void sp_paint(void);
uint32_t sp_used_bytes(void); /* deepest use since sp_paint, from the stack's top */

#endif
