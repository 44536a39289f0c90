/* score.h — the gesture score (the paper's Figure 2: a score edited at the
 * gesture level), in the text format of server/doc/score-format.md.
 *
 * In: UTF-8 text. Out: the notes with their onsets in seconds, computed by the
 * contract's timing rule (tempo, ramp, rests, fractional beats), or an error
 * with file, line and column.
 */
#ifndef TP_SCORE_H
#define TP_SCORE_H

#include "drum_set.h"
#include "error.h"
#include "typology.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TP_PERFORMER_NAME_MAX 32

/* Who chose a note's hand: the score (L, R), the sticking pass for an
 * `auto` note (sticking.h: TP_STICK_AUTO until it has, TP_STICK_CHOSEN
 * after), or a `both` (a double stop: one entry per hand, same index). */
enum tp_sticking { TP_STICK_WRITTEN, TP_STICK_AUTO, TP_STICK_CHOSEN, TP_STICK_BOTH };

struct tp_score_note {
    int index;         /* 0-based note number in file order (rests not counted) */
    int line;          /* the line of the score that wrote it */
    int col;           /* the column of its first word (the hand) */
    double onset_s;    /* when the impact is due, s */
    double beats;      /* the note's length, beats */
    double duration_s; /* the note's length, s (until the next event) */
    double tempo_bpm;  /* the tempo in force at the onset */
    enum tp_hand hand;
    enum tp_sticking sticking;
    enum tp_grip grip;
    enum tp_variation variation;
    enum tp_location location;
    enum tp_dynamic dynamic;
    int performer;   /* index into the performer list given to the parser */
    int drum;        /* the drum it plays: 0-based place in the score's set */
    double pitch_hz; /* that drum's tuning at the onset, Hz */
    /* A roll (variation TP_ROLL) is one entry per stroke, all with the
     * roll's index: */
    int stroke;          /* the stroke's number within its note: 0, or 0.. */
    double dynamic_step; /* a hairpin's stroke: 0..1 of the way from dynamic to
                            the next louder one */
    double rate_hz;      /* a roll's strokes per second; 0 for a single stroke */
};

/* A `tune` line: the pedal retunes a drum from the onset of the event after
 * the line (start_s); the drum sounds at its new pitch from ready_s on. */
struct tp_score_tuning {
    int line, col;   /* where the `tune` line is */
    int drum;        /* 0-based place in the set */
    double from_hz;  /* its tuning before */
    double pitch_hz; /* and after */
    double start_s;  /* when the pedal starts to move */
    double ready_s;  /* start_s + tp_pedal_time_s(from_hz, pitch_hz) */
};

struct tp_score {
    struct tp_score_note *notes;
    int note_count;
    int rest_count;
    struct tp_drum_set set;          /* the `drums` and `setup` lines, or the default set */
    int set_line;                    /* the line of the `drums` line, 0 when there is none */
    struct tp_score_tuning *tunings; /* the `tune` lines in file order */
    int tuning_count;
    double start_s; /* onset of the first event */
    double end_s;   /* when the last event ends */
};

/* The performers a score may name (from the gesture database). The first is
 * the default. With count 0 any name is refused except none at all. */
struct tp_performer_names {
    const char *const *names;
    int count;
};

/* Parses a score from text. filename is used in error messages only.
 * On success fills *score (free with tp_score_free) and returns 0; on error
 * returns -1 with err set to the first malformed line, and *score is empty. */
int tp_score_parse(const char *text, const char *filename,
                   const struct tp_performer_names *performers, struct tp_score *score,
                   struct tp_error *err);

/* Parses a score from the bytes of a file (bytes of them, NUL-terminated
 * after them): as tp_score_parse, and a NUL byte among them is an error at
 * its line and column. */
int tp_score_parse_bytes(const char *text, size_t bytes, const char *filename,
                         const struct tp_performer_names *performers, struct tp_score *score,
                         struct tp_error *err);

/* Reads and parses a score file. */
int tp_score_load(const char *path, const struct tp_performer_names *performers,
                  struct tp_score *score, struct tp_error *err);

void tp_score_free(struct tp_score *score);

/* A roll's strokes per second: `rate N` within this range, else by default
 * from its drum's pitch (tp_roll_rate_hz). */
#define TP_ROLL_RATE_MIN_HZ 3.0
#define TP_ROLL_RATE_MAX_HZ 16.0

/* The default rate of a roll on a drum tuned to pitch_hz, strokes/s: slower
 * on low drums, faster on high ones so that the head sustains without
 * choking, 7 at D2 and 10.5 at D3, within 6..12 (estimate: 6-8 strokes/s on
 * a 32-inch drum, 9-12 on a 23-inch). */
double tp_roll_rate_hz(double pitch_hz);

/* Moves every onset by a normally distributed amount of standard deviation
 * spread_s (at most 3 spreads, and at most a quarter of the gap to the same
 * hand's neighbouring notes), drawn from a generator seeded with seed: the
 * same score, spread and seed give the same onsets everywhere. The
 * timing spread of a player (leading hand about 2 ms, the other about
 * 10 ms at 60-120 bpm: Fujii et al. 2011, "Synchronization error of drum
 * kit playing with a metronome at different tempi by professional
 * drummers", Music Perception 28). Does nothing for spread_s <= 0. */
void tp_score_humanize(struct tp_score *score, double spread_s, unsigned seed);

#ifdef __cplusplus
}
#endif

#endif
