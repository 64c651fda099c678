/* Lets the kernel drop the LCM messages a process does not subscribe to, before
 * they wake it (issue 12 item 7). LCM's udpm provider delivers every message on a
 * URL to every process on it, its own included: each one wakes LCM's receive
 * thread, crosses its notify pipe and wakes the caller's poll(). In the closed loop
 * about four messages go out per simulated millisecond, so exemplar-fw and
 * exemplar-sim each woke about four times per step for one message they wanted.
 * lcm_channel_filter_attach() puts a classic BPF filter (SO_ATTACH_FILTER) on the
 * process's LCM receive socket (the UDP socket bound to a multicast group) that
 * passes only the named channels and LCM's fragments (LC03, no channel name in
 * every piece); a process without such a socket (memq://, CAN) is left as it is.
 * The same filter, in Python, serves the host: python/exemplar/procs/lcm_filter.py. */
#ifndef EXEMPLAR_LCM_CHANNEL_FILTER_H
#define EXEMPLAR_LCM_CHANNEL_FILTER_H

#ifdef __cplusplus
extern "C" {
#endif

/* channels: n names. Returns how many sockets got the filter (0: none found), -1 on error. */
int lcm_channel_filter_attach(const char *const *channels, int n);

#ifdef __cplusplus
}
#endif

#endif
