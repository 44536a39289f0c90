/* midi_tremolo.h — tremolos in a part: runs of fast repeated notes of one
 * pitch, which a timpanist plays as a roll.
 *
 * In: the notes' keys and onsets. Out: the runs (first note, length), which
 * the import writes as `roll` notes (midi_import.c; server/doc/
 * score-format.md, "MIDI files").
 */
#ifndef TP_MIDI_TREMOLO_H
#define TP_MIDI_TREMOLO_H

#ifdef __cplusplus
extern "C" {
#endif

#define TP_TREMOLO_MIN_NOTES 4     /* a run this long, at least ... */
#define TP_TREMOLO_MAX_GAP_S 0.150 /* ... each note this close to the one before */

struct tp_tremolo {
    int first; /* the index of its first note */
    int count; /* its notes */
};

/* Finds the runs of keys[0..count) at onsets_s; fills runs (at most count/
 * TP_TREMOLO_MIN_NOTES of them) and returns how many. */
int tp_tremolo_find(const int *keys, const double *onsets_s, int count,
                    struct tp_tremolo *runs);

#ifdef __cplusplus
}
#endif

#endif
