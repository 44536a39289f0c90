/* midi_read.h — a Standard MIDI File's notes, tempo map and meters.
 *
 * In: the bytes of a file (format 0 or 1, metrical division), the tracks
 * and channels to take. Out: the note-ons in time order with their pulse,
 * key, velocity, channel and track; the tempo map; the time signatures.
 * The chunks are checked here (byte offsets in the errors); the events are
 * read by libsmf (server/doc/score-format.md, "MIDI files").
 */
#ifndef TP_MIDI_READ_H
#define TP_MIDI_READ_H

#include <stddef.h>

#include "error.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TP_MIDI_DRUM_CHANNEL 10 /* General MIDI's percussion channel (1-based) */

/* What to take: track 1.., channel 1..16, 0 for every one (by default every
 * channel but TP_MIDI_DRUM_CHANNEL). */
struct tp_midi_select {
    int track;
    int channel;
};

struct tp_midi_note {
    long pulse;     /* the note-on, pulses from the file's start */
    long end_pulse; /* its note-off (the next note-on of that key when none) */
    int key;        /* MIDI note number, 60 = C4 */
    int velocity;   /* 1..127 */
    int channel;    /* 1..16 */
    int track;      /* 1.. */
};

struct tp_midi_tempo {
    long pulse;
    double bpm; /* quarter notes per minute */
};

struct tp_midi_meter {
    long pulse;
    int numerator, denominator;
};

struct tp_midi_part {
    int format, track_count, ppqn;
    struct tp_midi_note *notes; /* by pulse, then key */
    int note_count;
    struct tp_midi_tempo *tempos; /* by pulse; the first at pulse 0 */
    int tempo_count;
    struct tp_midi_meter *meters; /* by pulse; the first at pulse 0 */
    int meter_count;
};

/* 1 when the bytes begin as a Standard MIDI File does ("MThd"). */
int tp_midi_looks_like(const unsigned char *bytes, size_t size);

/* Reads the part. Returns 0, or -1 with err "FILE: error: ..." naming the
 * byte offset or the track where the file is wrong. */
int tp_midi_read(const unsigned char *bytes, size_t size, const char *path,
                 const struct tp_midi_select *select, struct tp_midi_part *part,
                 struct tp_error *err);

void tp_midi_part_free(struct tp_midi_part *part);

/* The bar (1..) and beat (1.., of the meter's beat unit) of a pulse. */
void tp_midi_bar_beat(const struct tp_midi_part *part, long pulse, int *bar, double *beat);

#ifdef __cplusplus
}
#endif

#endif
