/* render_csv.c — the renderer's CSV files: the events (one row per
 * stick-head contact, in time order) and the trajectory (the stick tips). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "format.h"
#include "render.h"

int tp_contact_log_add(struct tp_contact_log *log, const struct tp_event *event)
{
    const struct tp_impact *impact = &event->impact;
    int hand = impact->hand == TP_LEFT ? TP_LEFT : TP_RIGHT;
    if (event->kind == TP_EVENT_CONTACT_END && log->open[hand] >= 0) {
        struct tp_impact *row = &log->rows[log->open[hand]];
        row->contact_ms = impact->contact_ms;
        row->impulse_ns = impact->impulse_ns;
        row->force_n = fmax(row->force_n, impact->force_n);
        log->open[hand] = -1;
        return 0;
    }
    if (log->count == log->capacity) {
        int capacity = log->capacity ? 2 * log->capacity : 256;
        struct tp_impact *rows = realloc(log->rows, capacity * sizeof *rows);
        if (!rows)
            return -1;
        log->rows = rows;
        log->capacity = capacity;
    }
    log->rows[log->count] = *impact;
    log->open[hand] = event->kind == TP_EVENT_IMPACT ? log->count : -1;
    log->count++;
    return 0;
}

/* Time order; at the same onset the left hand first, then by note and
 * primary first: a total order, so the file does not depend on the sort. */
static int by_onset(const void *a, const void *b)
{
    const struct tp_impact *x = a, *y = b;
    if (x->time_s != y->time_s)
        return x->time_s < y->time_s ? -1 : 1;
    if (x->hand != y->hand)
        return (int)x->hand - (int)y->hand;
    if (x->note != y->note)
        return x->note - y->note;
    return y->primary - x->primary;
}

int tp_contact_log_merge(const struct tp_contact_log logs[TP_HAND_COUNT],
                         struct tp_contact_log *out)
{
    memset(out, 0, sizeof *out);
    out->count = logs[TP_LEFT].count + logs[TP_RIGHT].count;
    out->rows = malloc((out->count + 1) * sizeof *out->rows);
    if (!out->rows)
        return -1;
    int n = 0;
    for (int h = 0; h < TP_HAND_COUNT; h++)
        for (int i = 0; i < logs[h].count; i++)
            out->rows[n++] = logs[h].rows[i];
    qsort(out->rows, out->count, sizeof *out->rows, by_onset);
    return 0;
}

int tp_render_write_events(const struct tp_contact_log *log, const char *path)
{
    FILE *file = tp_render_open_output(path);
    if (!file)
        return 1;
    fputs("time,hand,note,primary,x,y,r,theta,velocity,force,contact_ms,impulse,drum,pitch_hz,"
          "stroke\n",
          file);
    for (int i = 0; i < log->count; i++) {
        const struct tp_impact *c = &log->rows[i];
        fprintf(file, "%.4f,%s,%d,%d,%.5f,%.5f,%.4f,%.4f,%.4f,%.3f,%.2f,%.6f,%d,%.3f,%d\n",
                c->time_s, tp_hand_name(c->hand), c->note, c->primary, c->x_m, c->y_m, c->r,
                c->theta_rad, c->velocity_mps, c->force_n, c->contact_ms, c->impulse_ns,
                c->drum, c->pitch_hz, c->stroke);
    }
    return tp_render_close_output(file, path);
}

void tp_render_trajectory_header(FILE *file)
{
    fputs("time,left_x,left_y,left_z,right_x,right_y,right_z\n", file);
}

void tp_render_trajectory_row(FILE *file, double t_s, const double left_m[3],
                              const double right_m[3])
{
    char row[8 * 34];
    int length = tp_format_fixed(row, t_s, 4);
    for (int k = 0; k < 6; k++) {
        row[length++] = ',';
        length += tp_format_fixed(row + length, k < 3 ? left_m[k] : right_m[k - 3], 6);
    }
    row[length++] = '\n';
    fwrite(row, 1, length, file);
}
