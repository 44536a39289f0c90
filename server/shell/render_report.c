/* render_report.c — what the rendered performance did not play as scored,
 * said on stderr: a scored stroke that never struck the head, and roll
 * strokes whose stick came back onto the head within TP_RENDER_BUZZ_S of
 * their impact (a second contact: a buzz, heard as a double stroke; a
 * single stroke's rebounds are its own sound). One line per
 * score note, with its line and column; nothing for a note played cleanly.
 * The files are written all the same: this is what the simulated player
 * did. */
#include <stdio.h>
#include <stdlib.h>

#include "render.h"

/* A contact of the same hand this soon after a roll stroke's impact is
 * heard with it, as a buzz (the roll's evenness requires none within 30 ms). */
#define TP_RENDER_BUZZ_S 0.030 /* said as "30 ms" below */

struct note_tally {
    int strokes, struck, buzzed;
};

/* The score entry of stroke (note, stroke, hand), or -1. Score entries are
 * in note order, a roll's strokes one entry each. */
static int entry_of(const struct tp_score *score, int note, int stroke, enum tp_hand hand)
{
    for (int i = 0; i < score->note_count; i++) {
        const struct tp_score_note *n = &score->notes[i];
        if (n->index == note && n->stroke == stroke && n->hand == hand)
            return i;
    }
    return -1;
}

static void tally(const struct tp_contact_log *contacts, const struct tp_score *score,
                  struct note_tally *notes, char *struck)
{
    double last_primary_s[TP_HAND_COUNT] = {-1e9, -1e9};
    int last_entry[TP_HAND_COUNT] = {-1, -1};
    char *buzzed = struck + score->note_count;
    for (int c = 0; c < contacts->count; c++) {
        const struct tp_impact *i = &contacts->rows[c];
        int h = i->hand;
        if (i->primary && i->note >= 0) {
            int e = entry_of(score, i->note, i->stroke, i->hand);
            if (e >= 0)
                struck[e] = 1;
            last_primary_s[h] = i->time_s;
            last_entry[h] = e;
        } else if (last_entry[h] >= 0 && score->notes[last_entry[h]].variation == TP_ROLL &&
                   i->time_s - last_primary_s[h] < TP_RENDER_BUZZ_S) {
            buzzed[last_entry[h]] = 1;
        }
    }
    for (int e = 0; e < score->note_count; e++) {
        struct note_tally *t = &notes[score->notes[e].index];
        t->strokes++;
        t->struck += struck[e];
        t->buzzed += buzzed[e];
    }
}

int tp_render_report_playing(const struct tp_contact_log *contacts,
                             const struct tp_score *score)
{
    if (score->note_count <= 0)
        return 0;
    int note_count = score->notes[score->note_count - 1].index + 1;
    struct note_tally *notes = calloc((size_t)note_count, sizeof *notes);
    char *flags = calloc(2 * (size_t)score->note_count, 1);
    if (!notes || !flags) {
        free(notes);
        free(flags);
        fprintf(stderr, "timpanistd render: out of memory checking the strokes\n");
        return -1;
    }
    tally(contacts, score, notes, flags);
    int warnings = 0;
    for (int e = 0; e < score->note_count; e++) {
        const struct tp_score_note *n = &score->notes[e];
        struct note_tally *t = &notes[n->index];
        if (t->strokes == 0 || (t->struck == t->strokes && t->buzzed == 0))
            continue;
        fprintf(stderr, "timpanistd render: warning: line %d, column %d: note %d:", n->line,
                n->col, n->index);
        if (t->strokes == 1)
            fprintf(stderr, " its stroke never struck the head");
        if (t->strokes > 1 && t->struck < t->strokes)
            fprintf(stderr, " %d of its %d strokes never struck the head%s",
                    t->strokes - t->struck, t->strokes, t->buzzed ? ";" : "");
        if (t->strokes > 1 && t->buzzed > 0)
            fprintf(stderr,
                    " %d of its %d strokes met the head again within 30 ms of their impact (a "
                    "buzz)",
                    t->buzzed, t->strokes);
        fputc('\n', stderr);
        warnings++;
        t->strokes = 0; /* said once per note */
    }
    free(notes);
    free(flags);
    return warnings;
}
