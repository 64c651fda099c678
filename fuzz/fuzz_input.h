/* The harnesses' reader of a fuzz input: bytes, integers and floats taken from
 * the front, zeros once it is used up (so every input is a valid program of
 * the harness). C99 and C++, header only. */
#ifndef EXEMPLAR_FUZZ_INPUT_H
#define EXEMPLAR_FUZZ_INPUT_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

typedef struct {
    const uint8_t *p;
    size_t n;
} fz_in_t;

static inline int fz_left(const fz_in_t *in) { return in->n > 0; }

static inline uint8_t fz_u8(fz_in_t *in)
{
    uint8_t v = 0;
    if (in->n) {
        v = in->p[0];
        in->p++;
        in->n--;
    }
    return v;
}

static inline uint16_t fz_u16(fz_in_t *in) { return (uint16_t)(fz_u8(in) | (fz_u8(in) << 8)); }

static inline uint32_t fz_u32(fz_in_t *in)
{
    uint32_t v = fz_u16(in);
    return v | ((uint32_t)fz_u16(in) << 16);
}

static inline float fz_f32(fz_in_t *in)
{
    const uint32_t u = fz_u32(in);
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

/* Copies up to n bytes (the rest zero); returns how many came from the input. */
static inline size_t fz_bytes(fz_in_t *in, uint8_t *out, size_t n)
{
    const size_t k = n < in->n ? n : in->n;
    if (k) memcpy(out, in->p, k);
    if (n > k) memset(out + k, 0, n - k);
    in->p += k;
    in->n -= k;
    return k;
}

#endif
