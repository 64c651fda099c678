/* The CAN FD transport of exemplar-fw (--transport can, issue 7): the
 * app_transport_t of app.h over the five buses of can/exemplar.dbc. */
#ifndef EXEMPLAR_FW_CAN_TRANSPORT_H
#define EXEMPLAR_FW_CAN_TRANSPORT_H

#include "app.h"

/* ifnames: comma-separated, in the DBC's bus order. lockstep: steps are driven
 * by complete sets of FEEDBACK frames; step_timeout_s: a lockstep step whose
 * feedback is incomplete this long (wall time) runs without a joint state.
 * 0, or -1 after saying why. */
int can_transport_open(const char *ifnames, app_t *app, app_transport_t *tx, int lockstep, double step_timeout_s);
/* Counters and the per-cycle CAN handling times, on stderr. */
void can_transport_report(void);
void can_transport_close(void);

#endif
