/* main.c — the timpanistd command line (timpanistd(1), server/doc/architecture.md).
 *
 * In: argv and the environment. Out: one of the commands of shells.h run with
 * its own arguments, or `check` (validate a gesture score, the paper's
 * Figure 2, and summarise it), `--help`, `--version`; the exit code
 * 0 success, 1 runtime failure, 2 bad usage or bad input.
 *
 * main.c owns the options common to every command and removes them before a
 * command sees its arguments: `--data DIR` (also `--data=DIR`) fills
 * tp_cli.data_dir, `--verbose`/`-v` (twice or `-vv` for more) tp_cli.verbose.
 * They may stand before or after the command word. The data directory is
 * --data, else $TIMPANIST_DATA, else the source tree's data/ next to the
 * binary (when it holds gestures/index.tsv), else TP_DATADIR.
 */
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "shells.h"
#include "usage.h"
#include "version.h"

#ifndef TP_DATADIR
#define TP_DATADIR "/usr/local/share/timpanist"
#endif

int tp_usage_error(const char *what, const char *word)
{
    fprintf(stderr, "timpanistd: error: %s%s%s%s (see timpanistd --help)\n", what,
            word ? " '" : "", word ? word : "", word ? "'" : "");
    return EXIT_USAGE;
}

/* ---- the common options ------------------------------------------------------ */

struct command_line {
    char **args; /* the arguments left for the command, NULL-terminated */
    int count;
    const char *data_option; /* --data DIR, or NULL */
    int verbose;
};

/* Moves every argument but the common options into line->args. */
static int take_common_options(int argc, char **argv, struct command_line *line)
{
    int passing_through = 0;
    for (int i = 1; i < argc; i++) {
        const char *arg = argv[i];
        if (passing_through || strcmp(arg, "--") == 0) {
            passing_through = 1;
            line->args[line->count++] = argv[i];
        } else if (strcmp(arg, "--verbose") == 0 || strcmp(arg, "-v") == 0)
            line->verbose++;
        else if (strcmp(arg, "-vv") == 0)
            line->verbose += 2;
        else if (strncmp(arg, "--data=", 7) == 0)
            line->data_option = arg + 7;
        else if (strcmp(arg, "--data") == 0) {
            if (++i == argc)
                return tp_usage_error("--data needs a directory", NULL);
            line->data_option = argv[i];
        } else
            line->args[line->count++] = argv[i];
    }
    line->args[line->count] = NULL;
    if (line->verbose > 2)
        line->verbose = 2;
    if (line->data_option && !line->data_option[0])
        return tp_usage_error("--data needs a directory", NULL);
    return EXIT_OK;
}

/* ---- the data directory ------------------------------------------------------ */

static int copy_path(char *out, size_t size, const char *path)
{
    return snprintf(out, size, "%s", path) < (int)size ? 0 : -1;
}

/* The source tree's data/ when the binary runs from server/ of a tree. */
static int data_dir_next_to_binary(char *out, size_t size)
{
    char exe[PATH_MAX], candidate[PATH_MAX + 32], index[PATH_MAX + 64];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0)
        return -1;
    exe[n] = '\0';
    char *slash = strrchr(exe, '/');
    if (!slash)
        return -1;
    *slash = '\0';
    snprintf(candidate, sizeof candidate, "%s/../data", exe);
    snprintf(index, sizeof index, "%s/gestures/index.tsv", candidate);
    if (access(index, R_OK) != 0)
        return -1;
    char resolved[PATH_MAX];
    return copy_path(out, size, realpath(candidate, resolved) ? resolved : candidate);
}

static int resolve_data_dir(const char *data_option, char *out, size_t size)
{
    const char *env = getenv("TIMPANIST_DATA");
    if (data_option)
        return copy_path(out, size, data_option);
    if (env && env[0])
        return copy_path(out, size, env);
    if (data_dir_next_to_binary(out, size) == 0)
        return 0;
    return copy_path(out, size, TP_DATADIR);
}

/* ---- the command word -------------------------------------------------------- */

static int run_command(struct command_line *line, struct tp_cli *cli)
{
    const char *word = line->count > 0 ? line->args[0] : NULL;
    int help = word && (strcmp(word, "--help") == 0 || strcmp(word, "-h") == 0);
    int version = word && strcmp(word, "--version") == 0;
    if (help || version) {
        if (line->count > 1)
            return tp_usage_error("unexpected argument", line->args[1]);
        if (version)
            fputs("timpanistd " TP_VERSION "\n", stdout);
        else
            tp_usage_all(stdout);
        return EXIT_OK;
    }
    if (word && strcmp(word, "check") == 0)
        return tp_check_command(line->count, line->args, cli);
    if (word && strcmp(word, "render") == 0)
        return tp_render_command(line->count, line->args, cli);
    if (word && strcmp(word, "import") == 0)
        return tp_import_command(line->count, line->args, cli);
    if (word && strcmp(word, "serve") == 0)
        return tp_serve_command(line->count, line->args, cli);
    if (word && word[0] != '-')
        return tp_usage_error("unknown command", word);
    /* no command word: serve, with every argument as its option */
    char serve_word[] = "serve";
    memmove(line->args + 1, line->args, (size_t)(line->count + 1) * sizeof *line->args);
    line->args[0] = serve_word;
    line->count++;
    return tp_serve_command(line->count, line->args, cli);
}

int main(int argc, char **argv)
{
    struct tp_cli cli = {.program = argv[0]};
    struct command_line line = {.args = calloc((size_t)argc + 2, sizeof(char *))};
    if (!line.args) {
        fprintf(stderr, "timpanistd: error: out of memory\n");
        return EXIT_RUNTIME;
    }
    int status = take_common_options(argc, argv, &line);
    if (status == EXIT_OK &&
        resolve_data_dir(line.data_option, cli.data_dir, sizeof cli.data_dir) < 0)
        status = tp_usage_error("the data directory's path is too long", NULL);
    if (status == EXIT_OK) {
        cli.verbose = line.verbose;
        status = run_command(&line, &cli);
    }
    free(line.args);
    return status;
}
