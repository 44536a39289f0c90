/* shells.h — the commands of timpanistd, each a thin shell around the engine
 * (server/engine/) or the daemon (server/daemon/): main.c parses the command
 * word and the options common to all, check.c validates a score, render.c
 * writes files (the offline renderer), import.c turns a MIDI file into a score, serve.c runs the live daemon.
 */
#ifndef TP_SHELLS_H
#define TP_SHELLS_H

#ifdef __cplusplus
extern "C" {
#endif

struct tp_cli {
    const char *program; /* argv[0] */
    char data_dir[4096]; /* the data directory (gesture database, scores, samples) */
    int verbose;         /* 0 quiet, 1 --verbose, 2 -vv */
};

/* The exit codes of every command. */
enum { EXIT_OK = 0, EXIT_RUNTIME = 1, EXIT_USAGE = 2 };

/* "timpanistd: error: WHAT 'WORD' (see timpanistd --help)" on stderr (word
 * may be NULL); returns EXIT_USAGE. */
int tp_usage_error(const char *what, const char *word);

/* `timpanistd check ...`: argv[0] is "check". Returns the exit code. */
int tp_check_command(int argc, char **argv, struct tp_cli *cli);

/* `timpanistd render ...`: argv[0] is "render". Returns the exit code. */
int tp_render_command(int argc, char **argv, struct tp_cli *cli);

/* `timpanistd import ...`: argv[0] is "import". Returns the exit code. */
int tp_import_command(int argc, char **argv, struct tp_cli *cli);

/* `timpanistd [serve] ...`: argv[0] is "serve". Returns the exit code. */
int tp_serve_command(int argc, char **argv, struct tp_cli *cli);

#ifdef __cplusplus
}
#endif

#endif
