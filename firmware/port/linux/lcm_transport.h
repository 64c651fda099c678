/* The LCM transport: subscribes to the firmware's input channels, converts
 * the messages into the core's structs for the app, and publishes the app's
 * outputs (channels and types: lcmtypes/README.md). */
#ifndef EXEMPLAR_FW_LCM_TRANSPORT_H
#define EXEMPLAR_FW_LCM_TRANSPORT_H

#include "app.h"

/* Creates the LCM instance (url NULL: LCM's default) and fills *tx; 0 on success. */
int lcm_transport_open(const char *url, app_t *app, app_transport_t *tx);
/* Subscribes (after app_init, so that handlers find the app ready). */
void lcm_transport_subscribe(void);
void lcm_transport_close(void);

#endif
