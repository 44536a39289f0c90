/* midi_import.h — a Standard MIDI File as a gesture score.
 *
 * In: the bytes of a .mid, the tracks and channels to take. Out: the text
 * of a score (server/doc/score-format.md, "MIDI files"): the tempo map as
 * tempo lines, a set of drums chosen for the part with its tune lines, each
 * note-on a note at its pitch, velocities as dynamics, hands alternating.
 * The stages: midi_read.c (the file), midi_tremolo.c (fast repeated notes),
 * midi_drums.c (drums and tunings), and here the timeline and the text.
 */
#ifndef TP_MIDI_IMPORT_H
#define TP_MIDI_IMPORT_H

#include <stddef.h>

#include "error.h"
#include "midi_read.h"
#include "score.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The score's first note sounds this long after its start (the score's
 * default start): time for the first preparation. */
#define TP_MIDI_START_S 1.0

/* Imports the file's bytes; *text is the score (free it). Returns 0 or -1
 * with err ("FILE: error: ..."; the bar and beat of the MIDI file where
 * the part cannot be played). */
int tp_midi_import(const unsigned char *bytes, size_t size, const char *path,
                   const struct tp_midi_select *select, char **text, struct tp_error *err);

/* Reads a whole input file (at most TP_INPUT_MAX_BYTES), NUL-terminated. */
#define TP_INPUT_MAX_BYTES (64u << 20)
int tp_input_read(const char *path, unsigned char **bytes, size_t *size, struct tp_error *err);

/* Loads the input of `check` and `render`: a MIDI file (by its MThd
 * header), imported with every track and channel but the drums', or a
 * score. As tp_score_load. */
int tp_input_load(const char *path, const struct tp_performer_names *performers,
                  struct tp_score *score, struct tp_error *err);

#ifdef __cplusplus
}
#endif

#endif
