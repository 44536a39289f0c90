/* usage.h — the usage text of each command of timpanistd, written once:
 * `timpanistd CMD --help` prints its own, `timpanistd --help` all of them
 * with the options every command takes and the OSC address space (from the
 * daemon's own tables, osc_protocol.c). The manual page timpanistd.1 names
 * the same options and addresses (tests/integration/cli.sh checks it).
 */
#ifndef TP_USAGE_H
#define TP_USAGE_H

#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

void tp_usage_serve(FILE *out);
void tp_usage_render(FILE *out);
void tp_usage_check(FILE *out);

/* The options main.c takes for every command. */
void tp_usage_import(FILE *out);
void tp_usage_common(FILE *out);

/* The OSC address space the daemon takes and sends (its own tables). */
void tp_usage_osc(FILE *out);

/* `timpanistd --help`: every command, the common options, exit status and
 * the OSC address space in and out. */
void tp_usage_all(FILE *out);

#ifdef __cplusplus
}
#endif

#endif
