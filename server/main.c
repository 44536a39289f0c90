/* main.c — the timpanistd command line (DESIGN.md, "The daemon's command line").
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

#include "error.h"
#include "gesture_db.h"
#include "score.h"
#include "shells.h"
#include "version.h"

#ifndef TP_DATADIR
#define TP_DATADIR "/usr/local/share/timpanist"
#endif

enum { EXIT_OK = 0, EXIT_RUNTIME = 1, EXIT_USAGE = 2 };

static const char help_text[] =
    "usage: timpanistd [serve] [--port N] [--bind ADDR] [--scores DIR] [--rate HZ]\n"
    "       timpanistd render SCORE [--events F.csv] [--trajectory F.csv] [--audio F.wav]\n"
    "                               [--sound sample|signal|modal] [--motion F.bvh]\n"
    "                               [--seed N] [--kinematic] [--rate HZ]\n"
    "                               [--gains JOINT:KS:KD]...\n"
    "       timpanistd check SCORE\n"
    "       timpanistd --help | -h | --version\n"
    "\n"
    "A virtual timpanist: two simulated arms and sticks (Open Dynamics Engine) play a\n"
    "gesture score and report every stick-head impact.\n"
    "\n"
    "commands:\n"
    "  serve      (the default) listen for OSC over UDP, play scores and live hits,\n"
    "             send impacts to subscribers\n"
    "    --port N       UDP port to listen on (default 9000; 0 picks a free one)\n"
    "    --bind ADDR    address to listen at (default 127.0.0.1: this machine only)\n"
    "    --scores DIR   the directory /score/load reads scores from\n"
    "                   (default DATA/scores)\n"
    "    --rate HZ      physics steps per second (default 1000)\n"
    "  render     simulate SCORE as fast as possible and write the files asked for;\n"
    "             the same score, seed and build give byte-identical files\n"
    "    --events F.csv      one row per stick-head contact\n"
    "    --trajectory F.csv  the stick tips at 100 Hz or more\n"
    "    --audio F.wav       the impacts as sound, 48 kHz (.wav or .flac)\n"
    "    --sound KIND        sample, signal or modal synthesis for --audio\n"
    "                        (default modal)\n"
    "    --motion F.bvh      the simulated motion as BVH\n"
    "    --seed N            the seed of every random choice (default 0)\n"
    "    --kinematic         the plan alone, without physics\n"
    "    --rate HZ           physics steps per second (default 1000)\n"
    "    --gains J:KS:KD     servo gains of joint J (N m/rad, N m s/rad), repeatable\n"
    "  check      validate SCORE (its syntax, and a gesture unit in the database\n"
    "             for every note) and print a summary (notes per hand, rests, first\n"
    "             onset, end, duration, tempo range); with --verbose one line per\n"
    "             note: index, onset (s), hand, variation, location, dynamic, beats,\n"
    "             tempo\n"
    "\n"
    "options of every command:\n"
    "  --data DIR     the data directory (gesture database, scores, samples); default\n"
    "                 $TIMPANIST_DATA, else ../data next to the binary when it holds\n"
    "                 gestures/index.tsv (a source tree), else " TP_DATADIR "\n"
    "  --verbose, -v  say more (twice or -vv: more still)\n"
    "  --help, -h     this text;  --version  the version\n"
    "\n"
    "exit status: 0 success, 1 runtime failure, 2 bad usage or bad input; errors in a\n"
    "file are reported as FILE:LINE:COL: error: MESSAGE on stderr.\n"
    "\n"
    "OSC in:  /ping /subscribe /unsubscribe /grip /variation /location /dynamic /tempo\n"
    "         /hit /score/load /score/text /score/play /score/stop /score/loop /gains\n"
    "         /gains/auto /tips /status\n"
    "OSC out: /impact (s hand, f x y r theta velocity force, i note) /contact/end /tip\n"
    "         /pose /error /pong /status\n";

static int usage_error(const char *what, const char *word)
{
    fprintf(stderr, "timpanistd: error: %s%s%s%s (see timpanistd --help)\n", what,
            word ? " '" : "", word ? word : "", word ? "'" : "");
    return EXIT_USAGE;
}

/* ---- the common options ------------------------------------------------------ */

struct command_line {
    char **args;             /* the arguments left for the command, NULL-terminated */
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
                return usage_error("--data needs a directory", NULL);
            line->data_option = argv[i];
        } else
            line->args[line->count++] = argv[i];
    }
    line->args[line->count] = NULL;
    if (line->verbose > 2)
        line->verbose = 2;
    if (line->data_option && !line->data_option[0])
        return usage_error("--data needs a directory", NULL);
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

/* ---- check ------------------------------------------------------------------- */

static void print_error(const struct tp_error *err)
{
    char text[600];
    fprintf(stderr, "%s\n", tp_error_format(err, text, sizeof text));
}

/* The closest two impacts of one hand, s (0 when no hand plays twice). */
static double closest_same_hand_s(const struct tp_score *score, int *first, int *second)
{
    double closest_s = 0.0;
    int last[TP_HAND_COUNT] = {-1, -1};
    for (int i = 0; i < score->note_count; i++) {
        const struct tp_score_note *n = &score->notes[i];
        int previous = last[n->hand];
        double gap_s = previous < 0 ? 0.0 : n->onset_s - score->notes[previous].onset_s;
        if (previous >= 0 && (closest_s == 0.0 || gap_s < closest_s)) {
            closest_s = gap_s;
            *first = previous;
            *second = i;
        }
        last[n->hand] = i;
    }
    return closest_s;
}

static void print_summary(const char *path, const struct tp_score *score)
{
    int per_hand[TP_HAND_COUNT] = {0, 0};
    double slowest_bpm = 0.0, fastest_bpm = 0.0;
    for (int i = 0; i < score->note_count; i++) {
        const struct tp_score_note *n = &score->notes[i];
        per_hand[n->hand]++;
        if (i == 0 || n->tempo_bpm < slowest_bpm)
            slowest_bpm = n->tempo_bpm;
        if (i == 0 || n->tempo_bpm > fastest_bpm)
            fastest_bpm = n->tempo_bpm;
    }
    printf("%s: ok\n", path);
    printf("  notes        %d (left %d, right %d)\n", score->note_count,
           per_hand[TP_LEFT], per_hand[TP_RIGHT]);
    printf("  rests        %d\n", score->rest_count);
    if (score->note_count > 0)
        printf("  first onset  %.4f s\n", score->notes[0].onset_s);
    printf("  end          %.4f s\n", score->end_s);
    printf("  duration     %.4f s (from start %.4f s)\n", score->end_s - score->start_s,
           score->start_s);
    if (score->note_count > 0)
        printf("  tempo        %.1f to %.1f bpm\n", slowest_bpm, fastest_bpm);
    int first = 0, second = 0;
    double closest_s = closest_same_hand_s(score, &first, &second);
    if (closest_s > 0.0)
        printf("  closest      %.4f s between two impacts of one hand (notes %d, %d)\n",
               closest_s, first, second);
}

static void print_notes(const struct tp_score *score)
{
    printf("  %5s %10s  %-5s  %-15s  %-9s  %-7s  %6s  %9s\n", "note", "onset_s", "hand",
           "variation", "location", "dynamic", "beats", "tempo_bpm");
    for (int i = 0; i < score->note_count; i++) {
        const struct tp_score_note *n = &score->notes[i];
        printf("  %5d %10.4f  %-5s  %-15s  %-9s  %-7s  %6g  %9.2f\n", n->index, n->onset_s,
               tp_hand_name(n->hand), tp_variation_name(n->variation),
               tp_location_name(n->location), tp_dynamic_name(n->dynamic), n->beats,
               n->tempo_bpm);
    }
}

/* Every note needs a unit of the database for its grip, variation, location
 * and performer (the planner's rule): the first note without one, or 0. */
static int check_units(const char *path, const struct tp_score *score,
                       const struct tp_gesture_db *db, struct tp_error *err)
{
    for (int i = 0; i < score->note_count; i++) {
        const struct tp_score_note *n = &score->notes[i];
        if (tp_gesture_db_find(db, n->grip, n->variation, n->location, n->performer))
            continue;
        const char *performer = n->performer < db->performer_count
                                    ? db->performers[n->performer].name
                                    : "any performer";
        return tp_error_set(err, path, n->line, 1,
                            "the gesture database has no unit for a %s %s %s stroke by %s",
                            tp_grip_name(n->grip), tp_variation_name(n->variation),
                            tp_location_name(n->location), performer);
    }
    return 0;
}

/* Parses the score against the database's performers and reports it. */
static int check_score(const char *path, const struct tp_gesture_db *db, int verbose)
{
    const char **names = calloc((size_t)db->performer_count + 1, sizeof *names);
    if (!names) {
        fprintf(stderr, "timpanistd: error: out of memory\n");
        return EXIT_RUNTIME;
    }
    tp_gesture_db_performer_names(db, names);
    struct tp_performer_names performers = {names, db->performer_count};
    struct tp_score score;
    struct tp_error err;
    int status = tp_score_load(path, &performers, &score, &err);
    free(names);
    if (status == 0 && check_units(path, &score, db, &err) < 0) {
        tp_score_free(&score);
        status = -1;
    }
    if (status < 0) {
        print_error(&err);
        return EXIT_USAGE;
    }
    print_summary(path, &score);
    if (verbose)
        print_notes(&score);
    tp_score_free(&score);
    return EXIT_OK;
}

static int check_command(int argc, char **argv, struct tp_cli *cli)
{
    const char *path = NULL;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            fputs(help_text, stdout);
            return EXIT_OK;
        }
        if (argv[i][0] == '-' && argv[i][1] != '\0')
            return usage_error("check: unknown option", argv[i]);
        if (path)
            return usage_error("check takes one score; unexpected", argv[i]);
        path = argv[i];
    }
    if (!path)
        return usage_error("check needs a score file", NULL);
    char gestures_dir[sizeof cli->data_dir + 16];
    snprintf(gestures_dir, sizeof gestures_dir, "%s/gestures", cli->data_dir);
    struct tp_gesture_db db;
    struct tp_error err;
    if (tp_gesture_db_load(gestures_dir, &db, &err) < 0) {
        print_error(&err);
        fprintf(stderr, "timpanistd: error: cannot load the gesture database in %s "
                        "(set it with --data DIR)\n", gestures_dir);
        return EXIT_RUNTIME;
    }
    int status = check_score(path, &db, cli->verbose);
    tp_gesture_db_free(&db);
    return status;
}

/* ---- the command word -------------------------------------------------------- */

static int run_command(struct command_line *line, struct tp_cli *cli)
{
    const char *word = line->count > 0 ? line->args[0] : NULL;
    int help = word && (strcmp(word, "--help") == 0 || strcmp(word, "-h") == 0);
    int version = word && strcmp(word, "--version") == 0;
    if (help || version) {
        if (line->count > 1)
            return usage_error("unexpected argument", line->args[1]);
        fputs(version ? "timpanistd " TP_VERSION "\n" : help_text, stdout);
        return EXIT_OK;
    }
    if (word && strcmp(word, "check") == 0)
        return check_command(line->count, line->args, cli);
    if (word && strcmp(word, "render") == 0)
        return tp_render_command(line->count, line->args, cli);
    if (word && strcmp(word, "serve") == 0)
        return tp_serve_command(line->count, line->args, cli);
    if (word && word[0] != '-')
        return usage_error("unknown command", word);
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
        status = usage_error("the data directory's path is too long", NULL);
    if (status == EXIT_OK) {
        cli.verbose = line.verbose;
        status = run_command(&line, &cli);
    }
    free(line.args);
    return status;
}
