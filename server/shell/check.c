/* check.c — `timpanistd check SCORE`: validates a gesture score (the
 * paper's Figure 2) against the gesture database with the engine's one
 * validation (playable.h: what render and the daemon refuse, check refuses)
 * and summarises it, without simulating anything.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gesture_db.h"
#include "midi_import.h"
#include "playable.h"
#include "score.h"
#include "shells.h"
#include "usage.h"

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

/* The drums with their first tunings, and the tune lines. */
static void print_set(const struct tp_score *score)
{
    const struct tp_drum_set *set = &score->set;
    printf("  drums       ");
    for (int i = 0; i < set->count; i++) {
        char name[16];
        printf(" %g:%s", set->drums[i].size_in,
               tp_pitch_name(set->drums[i].pitch_hz, name, sizeof name));
    }
    printf(" (%s setup%s)\n", set->setup == TP_SETUP_GERMAN ? "german" : "american",
           score->set_line ? "" : ", the default");
    for (int i = 0; i < score->tuning_count; i++) {
        const struct tp_score_tuning *t = &score->tunings[i];
        char name[16];
        printf("  tune         drum %d to %s from %.4f s, ready at %.4f s (line %d)\n",
               t->drum + 1, tp_pitch_name(t->pitch_hz, name, sizeof name), t->start_s,
               t->ready_s, t->line);
    }
}

/* The rolls: how many, their strokes and their rates. */
static void print_rolls(const struct tp_score *score)
{
    int rolls = 0, strokes = 0;
    double slowest_hz = 0.0, fastest_hz = 0.0;
    for (int i = 0; i < score->note_count; i++) {
        const struct tp_score_note *n = &score->notes[i];
        if (n->variation != TP_ROLL)
            continue;
        rolls += n->stroke == 0;
        if (strokes++ == 0 || n->rate_hz < slowest_hz)
            slowest_hz = n->rate_hz;
        if (n->rate_hz > fastest_hz)
            fastest_hz = n->rate_hz;
    }
    if (rolls > 0)
        printf("  rolls        %d (%d strokes, %.2f to %.2f strokes/s)\n", rolls, strokes,
               slowest_hz, fastest_hz);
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
    int notes = score->note_count > 0 ? score->notes[score->note_count - 1].index + 1 : 0;
    printf("  notes        %d (left %d, right %d%s)\n", notes, per_hand[TP_LEFT],
           per_hand[TP_RIGHT], notes < score->note_count ? " strokes" : "");
    print_rolls(score);
    printf("  rests        %d\n", score->rest_count);
    if (score->note_count > 0)
        printf("  first onset  %.4f s\n", score->notes[0].onset_s);
    printf("  end          %.4f s\n", score->end_s);
    printf("  duration     %.4f s (from start %.4f s)\n", score->end_s - score->start_s,
           score->start_s);
    if (score->note_count > 0)
        printf("  tempo        %.1f to %.1f bpm\n", slowest_bpm, fastest_bpm);
    print_set(score);
    int first = 0, second = 0;
    double closest_s = closest_same_hand_s(score, &first, &second);
    if (closest_s > 0.0)
        printf("  closest      %.4f s between two impacts of one hand (notes %d, %d)\n",
               closest_s, score->notes[first].index, score->notes[second].index);
}

static void print_notes(const struct tp_score *score)
{
    static const char *const sticking[] = {"written", "auto", "auto", "both"};
    printf("  %5s %10s  %-5s  %-15s  %-9s  %-7s  %6s  %9s  %4s  %8s  %6s  %s\n", "note",
           "onset_s", "hand", "variation", "location", "dynamic", "beats", "tempo_bpm", "drum",
           "pitch_hz", "stroke", "sticking");
    for (int i = 0; i < score->note_count; i++) {
        const struct tp_score_note *n = &score->notes[i];
        printf("  %5d %10.4f  %-5s  %-15s  %-9s  %-7s  %6g  %9.2f  %4d  %8.2f  %6d  %s\n",
               n->index, n->onset_s, tp_hand_name(n->hand), tp_variation_name(n->variation),
               tp_location_name(n->location), tp_dynamic_name(n->dynamic), n->beats,
               n->tempo_bpm, n->drum + 1, n->pitch_hz, n->stroke, sticking[n->sticking]);
    }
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
    int status = tp_input_load(path, &performers, &score, &err);
    free(names);
    if (status == 0 && tp_score_validate(&score, db, path, &err) < 0) {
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

int tp_check_command(int argc, char **argv, struct tp_cli *cli)
{
    const char *path = NULL;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            printf("usage: ");
            tp_usage_check(stdout);
            printf("\n");
            tp_usage_common(stdout);
            return EXIT_OK;
        }
        if (argv[i][0] == '-' && argv[i][1] != '\0')
            return tp_usage_error("check: unknown option", argv[i]);
        if (path)
            return tp_usage_error("check takes one score; unexpected", argv[i]);
        path = argv[i];
    }
    if (!path)
        return tp_usage_error("check needs a score file", NULL);
    char gestures_dir[sizeof cli->data_dir + 16];
    snprintf(gestures_dir, sizeof gestures_dir, "%s/gestures", cli->data_dir);
    struct tp_gesture_db db;
    struct tp_error err;
    if (tp_gesture_db_load(gestures_dir, &db, &err) < 0) {
        print_error(&err);
        fprintf(stderr,
                "timpanistd: error: cannot load the gesture database in %s "
                "(set it with --data DIR)\n",
                gestures_dir);
        return EXIT_RUNTIME;
    }
    int status = check_score(path, &db, cli->verbose);
    tp_gesture_db_free(&db);
    return status;
}
