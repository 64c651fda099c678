/* The firmware's LCM transport gives back every block it allocates: open, subscribe
 * and close on an in-process LCM (memq://) leave no heap block of the port or of the
 * lcm-gen code outstanding. The subscriptions leaked before close() unsubscribed them
 * (LeakSanitizer found it in make test-sanitize, docs/hardening.md). The link wraps
 * malloc/calloc/realloc/free (-Wl,--wrap) of the objects linked statically here, the
 * transport and the generated C types; liblcm's own blocks are liblcm's business. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "lcm_transport.h"

void *__real_malloc(size_t n);
void *__real_calloc(size_t k, size_t n);
void *__real_realloc(void *p, size_t n);
void __real_free(void *p);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t k, size_t n);
void *__wrap_realloc(void *p, size_t n);
void __wrap_free(void *p);

static long g_outstanding; /* blocks allocated through the wrappers, not yet freed */

void *__wrap_malloc(size_t n)
{
    void *p = __real_malloc(n);
    if (p) ++g_outstanding;
    return p;
}

void *__wrap_calloc(size_t k, size_t n)
{
    void *p = __real_calloc(k, n);
    if (p) ++g_outstanding;
    return p;
}

void *__wrap_realloc(void *p, size_t n)
{
    void *q = __real_realloc(p, n);
    if (!p && q) ++g_outstanding;
    return q;
}

void __wrap_free(void *p)
{
    if (p) --g_outstanding;
    __real_free(p);
}

static void close_frees_the_subscriptions(void **state)
{
    static app_t app; /* never run: the transport only keeps its address */
    app_transport_t tx;
    (void)state;
    memset(&tx, 0, sizeof tx);
    g_outstanding = 0;
    assert_int_equal(lcm_transport_open("memq://", &app, &tx), 0);
    lcm_transport_subscribe();
    assert_true(g_outstanding >= 4); /* the four subscriptions are live (and counted) */
    lcm_transport_close();
    assert_int_equal(g_outstanding, 0);
}

static void a_second_open_and_close_also_frees_everything(void **state)
{
    static app_t app;
    app_transport_t tx;
    (void)state;
    g_outstanding = 0;
    assert_int_equal(lcm_transport_open("memq://", &app, &tx), 0);
    lcm_transport_subscribe();
    lcm_transport_close();
    lcm_transport_close(); /* twice: a no-op */
    assert_int_equal(g_outstanding, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(close_frees_the_subscriptions),
        cmocka_unit_test(a_second_open_and_close_also_frees_everything),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
