/* midi_drums.h — the drums and tunings that play a part of pitched notes.
 *
 * In: the notes' keys and onsets, and when the event after each note begins
 * (when a pedal may start to move after it). Out: a set of drums (sizes
 * from the standard 32, 29, 26, 23 inches and a 20-inch), their first
 * tunings, each note's drum, and the retunings, with the fewest retunings
 * (server/doc/score-format.md, "MIDI files").
 */
#ifndef TP_MIDI_DRUMS_H
#define TP_MIDI_DRUMS_H

#include "drum_set.h"

#ifdef __cplusplus
extern "C" {
#endif

struct tp_drums_note {
    int key;             /* MIDI note number */
    double onset_s;      /* when it sounds */
    double next_onset_s; /* when the event after it begins: a pedal may move from then */
};

/* A retuning: after note `after` the pedal moves drum `drum` to `key`. */
struct tp_drums_retune {
    int after;
    int drum; /* 0-based place */
    int key;
};

struct tp_drums_plan {
    int count; /* drums, place 1 first, largest first */
    double size_in[TP_DRUM_SET_MAX];
    int first_key[TP_DRUM_SET_MAX];
    int *drum_of;                    /* [note] the 0-based place it plays */
    struct tp_drums_retune *retunes; /* in the order of `after` */
    int retune_count;
};

/* Why no set plays the part: the note that none could play in time. */
struct tp_drums_failure {
    int note;         /* its index */
    int out_of_range; /* 1 when no drum's range holds the key at all */
};

/* Chooses the plan. Returns 0, or -1 with *failure set (the plan empty). */
int tp_drums_choose(const struct tp_drums_note *notes, int count, struct tp_drums_plan *plan,
                    struct tp_drums_failure *failure);

void tp_drums_plan_free(struct tp_drums_plan *plan);

/* The equal-tempered pitch of a MIDI key, Hz (A4 = key 69 = 440 Hz). */
double tp_key_hz(int key);

#ifdef __cplusplus
}
#endif

#endif
