/* shells.h — the commands of timpanistd, each a thin shell around the engine:
 * main.c parses the command word and the options common to all, render.c
 * writes files (the offline renderer), osc.c serves OSC (the daemon).
 */
#ifndef TP_SHELLS_H
#define TP_SHELLS_H

#ifdef __cplusplus
extern "C" {
#endif

struct tp_cli {
    const char *program;     /* argv[0] */
    char data_dir[4096];     /* the data directory (gesture database, scores, samples) */
    int verbose;             /* 0 quiet, 1 --verbose, 2 -vv */
};

/* `timpanistd render ...`: argv[0] is "render". Returns the exit code. */
int tp_render_command(int argc, char **argv, struct tp_cli *cli);

/* `timpanistd [serve] ...`: argv[0] is "serve". Returns the exit code. */
int tp_serve_command(int argc, char **argv, struct tp_cli *cli);

#ifdef __cplusplus
}
#endif

#endif
