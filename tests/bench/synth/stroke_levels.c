/* stroke_levels.c — the peak level of every stroke of a CSV through each
 * sound feedback, as the renderer plays it (tps_render_stroke_peaks: each
 * stroke alone, on the unit at rest, at its defaults).
 *
 * In: a CSV with a header naming at least r, theta, velocity, force and
 * contact_ms (the events CSV of `timpanistd render`, or
 * tests/bench/stroke-sweep.bash's strokes.csv), on stdin; the sample set
 * directory as the one argument.
 * Out: the same CSV on stdout with four columns added: law_dbfs, the level
 * law's peak for the stroke's speed and force (tps_common.h), and
 * modal_dbfs, signal_dbfs and sample_dbfs, the stroke's peak over its first
 * 0.5 s through each unit, dBFS.
 * Used by tests/integration/levels.sh and tests/bench/bench-levels.sh.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tps_render.h"

#define WINDOW_S 0.5
#define MAX_LINE 4096

enum { COL_R, COL_THETA, COL_VELOCITY, COL_FORCE, COL_CONTACT, COLUMNS };
static const char *column_names[COLUMNS] = {"r", "theta", "velocity", "force", "contact_ms"};

struct table {
    char **lines;
    struct tps_render_event *events;
    size_t count, capacity;
};

/* The index of each needed column in the header, or -1 when one is missing. */
static int find_columns(char *header, int index[COLUMNS])
{
    for (int c = 0; c < COLUMNS; c++)
        index[c] = -1;
    int field = 0;
    for (char *save = NULL, *name = strtok_r(header, ",\n", &save); name;
         name = strtok_r(NULL, ",\n", &save), field++)
        for (int c = 0; c < COLUMNS; c++)
            if (strcmp(name, column_names[c]) == 0)
                index[c] = field;
    for (int c = 0; c < COLUMNS; c++)
        if (index[c] < 0)
            return -1;
    return 0;
}

static int parse_row(const char *line, const int index[COLUMNS], struct tps_render_event *e)
{
    double value[COLUMNS];
    int found = 0, field = 0;
    for (const char *p = line; *p && found < COLUMNS; field++) {
        for (int c = 0; c < COLUMNS; c++)
            if (index[c] == field) {
                value[c] = strtod(p, NULL);
                found++;
            }
        const char *comma = strchr(p, ',');
        if (!comma)
            break;
        p = comma + 1;
    }
    if (found < COLUMNS)
        return -1;
    *e = (struct tps_render_event){.r = value[COL_R],
                                   .theta_rad = value[COL_THETA],
                                   .velocity_mps = value[COL_VELOCITY],
                                   .force_n = value[COL_FORCE],
                                   .contact_ms = value[COL_CONTACT]};
    return 0;
}

static int add_row(struct table *t, const char *line, const struct tps_render_event *e)
{
    if (t->count == t->capacity) {
        size_t capacity = t->capacity ? 2 * t->capacity : 1024;
        char **lines = realloc(t->lines, capacity * sizeof *lines);
        if (lines)
            t->lines = lines;
        struct tps_render_event *events = realloc(t->events, capacity * sizeof *events);
        if (events)
            t->events = events;
        if (!lines || !events)
            return -1;
        t->capacity = capacity;
    }
    t->lines[t->count] = strdup(line);
    t->events[t->count] = *e;
    return t->lines[t->count++] ? 0 : -1;
}

/* Each stroke's peak through one sound, dBFS, into db[]. */
static int peaks_db(const struct table *t, enum tps_sound sound, const char *samples,
                    double *db)
{
    struct tps_render_options options;
    tps_render_options_default(&options);
    options.sound = sound;
    snprintf(options.samples_path, sizeof options.samples_path, "%s", samples);
    struct tp_error err;
    if (tps_render_stroke_peaks(t->events, t->count, &options, WINDOW_S, db, &err) != 0) {
        char text[512];
        fprintf(stderr, "stroke_levels: %s\n", tp_error_format(&err, text, sizeof text));
        return -1;
    }
    for (size_t i = 0; i < t->count; i++)
        db[i] = db[i] > 0 ? 20.0 * log10(db[i]) : -200.0;
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: stroke_levels SAMPLE_DIR <strokes.csv >levels.csv\n");
        return 2;
    }
    char line[MAX_LINE], header[MAX_LINE];
    int index[COLUMNS];
    if (!fgets(line, sizeof line, stdin)) {
        fprintf(stderr, "stroke_levels: no header on stdin\n");
        return 2;
    }
    snprintf(header, sizeof header, "%s", line);
    if (find_columns(line, index) != 0) {
        fprintf(stderr, "stroke_levels: expected the columns r, theta, velocity, force, "
                        "contact_ms in the header\n");
        return 2;
    }
    struct table t = {0};
    while (fgets(line, sizeof line, stdin)) {
        line[strcspn(line, "\n")] = '\0';
        struct tps_render_event e;
        if (parse_row(line, index, &e) == 0 && add_row(&t, line, &e) != 0) {
            fprintf(stderr, "stroke_levels: out of memory\n");
            return 1;
        }
    }
    double *db = malloc(3 * (t.count ? t.count : 1) * sizeof *db);
    const enum tps_sound sounds[3] = {TPS_SOUND_MODAL, TPS_SOUND_SIGNAL, TPS_SOUND_SAMPLE};
    for (int s = 0; s < 3; s++)
        if (!db || peaks_db(&t, sounds[s], argv[1], db + s * t.count) != 0)
            return 1;
    header[strcspn(header, "\n")] = '\0';
    printf("%s,law_dbfs,modal_dbfs,signal_dbfs,sample_dbfs\n", header);
    for (size_t i = 0; i < t.count; i++) {
        double law = tps_stroke_peak_dbfs(t.events[i].velocity_mps, t.events[i].force_n);
        printf("%s,%.2f,%.2f,%.2f,%.2f\n", t.lines[i], isfinite(law) ? law : -200.0, db[i],
               db[t.count + i], db[2 * t.count + i]);
        free(t.lines[i]);
    }
    free(t.lines);
    free(t.events);
    free(db);
    return 0;
}
