/* render_report.c — what the rendered performance did not play as scored,
 * said on stderr: a scored stroke that never struck the head, roll
 * strokes whose stick came back onto the head within TP_BUZZ_S of
 * their impact (a second contact: a buzz, heard as a double stroke; a
 * single stroke's rebounds are its own sound), and a roll whose strokes
 * struck softer than single strokes of their dynamic. One line per
 * score note, with its line and column; nothing for a note played cleanly.
 * The files are written all the same: this is what the simulated player
 * did. */
#include <stdio.h>
#include <stdlib.h>

#include "render.h"

struct note_tally {
    const struct tp_score_note *first; /* its first entry: line and column */
    int strokes, struck, buzzed;
    double force_n, target_n; /* summed over its struck strokes with a target */
};

/* What each score entry (a stroke) did. */
struct entry_flags {
    char struck, buzzed;
    double force_n; /* its primary contact's */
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
                  const double *target_n, struct note_tally *notes, struct entry_flags *flags)
{
    double last_primary_s[TP_HAND_COUNT] = {-1e9, -1e9};
    int last_entry[TP_HAND_COUNT] = {-1, -1};
    for (int c = 0; c < contacts->count; c++) {
        const struct tp_impact *i = &contacts->rows[c];
        int h = i->hand;
        if (i->primary && i->note >= 0) {
            int e = entry_of(score, i->note, i->stroke, i->hand);
            if (e >= 0) {
                flags[e].struck = 1;
                flags[e].force_n = i->force_n;
            }
            last_primary_s[h] = i->time_s;
            last_entry[h] = e;
        } else if (last_entry[h] >= 0 && score->notes[last_entry[h]].variation == TP_ROLL &&
                   i->time_s - last_primary_s[h] < TP_BUZZ_S) {
            flags[last_entry[h]].buzzed = 1;
        }
    }
    for (int e = 0; e < score->note_count; e++) {
        struct note_tally *t = &notes[score->notes[e].index];
        if (!t->first)
            t->first = &score->notes[e];
        t->strokes++;
        t->struck += flags[e].struck;
        t->buzzed += flags[e].buzzed;
        if (target_n && target_n[e] > 0 && flags[e].struck) {
            t->force_n += flags[e].force_n;
            t->target_n += target_n[e];
        }
    }
}

/* Whether a roll's strokes struck softer than single strokes of their
 * dynamic by more than TP_RENDER_ROLL_SHORT. */
static int short_of(const struct note_tally *t)
{
    return t->target_n > 0 && t->force_n < (1.0 - TP_RENDER_ROLL_SHORT) * t->target_n;
}

/* The warning of one note that did not play as scored. */
static void warn_note(const struct note_tally *t)
{
    fprintf(stderr, "timpanistd render: warning: line %d, column %d: note %d:", t->first->line,
            t->first->col, t->first->index);
    const double buzz_ms = TP_BUZZ_S * 1e3;
    if (t->strokes == 1) {
        if (!t->struck)
            fprintf(stderr, " its stroke never struck the head");
        else if (t->buzzed > 0)
            fprintf(stderr,
                    " its stroke met the head again within %.0f ms of its impact (a buzz)",
                    buzz_ms);
    } else {
        if (t->struck < t->strokes)
            fprintf(stderr, " %d of its %d strokes never struck the head%s",
                    t->strokes - t->struck, t->strokes, t->buzzed ? ";" : "");
        if (t->buzzed > 0)
            fprintf(stderr,
                    " %d of its %d strokes met the head again within %.0f ms of their impact "
                    "(a buzz)",
                    t->buzzed, t->strokes, buzz_ms);
    }
    if (short_of(t))
        fprintf(stderr,
                "%s its strokes struck %.0f %% softer on average than single strokes of "
                "their dynamic (struck harder, they buzzed, missed or went uneven)",
                t->struck < t->strokes || t->buzzed > 0 ? ";" : "",
                100.0 * (1.0 - t->force_n / t->target_n));
    fputc('\n', stderr);
}

int tp_render_report_playing(const struct tp_contact_log *contacts,
                             const struct tp_score *score, const double *target_n)
{
    if (score->note_count <= 0)
        return 0;
    int note_count = score->notes[score->note_count - 1].index + 1;
    struct note_tally *notes = calloc((size_t)note_count, sizeof *notes);
    struct entry_flags *flags = calloc((size_t)score->note_count, sizeof *flags);
    if (!notes || !flags) {
        free(notes);
        free(flags);
        fprintf(stderr, "timpanistd render: out of memory checking the strokes\n");
        return -1;
    }
    tally(contacts, score, target_n, notes, flags);
    int warnings = 0;
    for (int n = 0; n < note_count; n++) {
        const struct note_tally *t = &notes[n];
        if (t->strokes > 0 && (t->struck < t->strokes || t->buzzed > 0 || short_of(t))) {
            warn_note(t);
            warnings++;
        }
    }
    free(notes);
    free(flags);
    return warnings;
}
