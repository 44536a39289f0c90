/* drum_set.h — a set of tuned timpani: the drums' sizes, head radii, ranges
 * and tunings, pitch names, and the pedal's time.
 *
 * In: sizes in inches, pitches as note names or Hz. Out: the numbers the score
 * (score.c), the physics (drum.c) and the sound need about each drum. The
 * sizes and ranges are a timpanist's (Papastefan, "Timpani Sizes and Ranges",
 * Percussive Notes; server/doc/sources.md).
 */
#ifndef TP_DRUM_SET_H
#define TP_DRUM_SET_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define TP_DRUM_SET_MAX 5        /* the professional four and a 20-inch drum on top */
#define TP_DRUM_SIZE_MIN_IN 20.0 /* the smallest and largest timpani made */
#define TP_DRUM_SIZE_MAX_IN 34.0
#define TP_DEFAULT_DRUM_SIZE_IN 26.0   /* the paper's drum */
#define TP_DEFAULT_DRUM_RADIUS_M 0.33  /* its head radius */
#define TP_DEFAULT_DRUM_PITCH_HZ 150.0 /* its (1,1) mode, the synthesis' default */

/* Where the low drum stands: on the player's left (american, also called
 * international) or on the right (german). */
enum tp_setup { TP_SETUP_AMERICAN, TP_SETUP_GERMAN };

struct tp_set_drum {
    double size_in;  /* the head's diameter, inches */
    double radius_m; /* the head's radius, m (tp_drum_radius_m) */
    double pitch_hz; /* its tuning when the piece begins, Hz */
};

/* The drums in the order of a `drums` line (place 1 first). */
struct tp_drum_set {
    int count;
    enum tp_setup setup;
    struct tp_set_drum drums[TP_DRUM_SET_MAX];
};

/* Where a head stands: its centre in the world frame of skeleton.h (the
 * head's plane z = 0, +x towards the player, +y to the player's right) and
 * the unit vector in that plane from its centre towards the player. */
struct tp_drum_place {
    double x_m, y_m;
    double towards_player[2];
};

/* Between neighbouring heads' edges, m: the kettles' bowls and counterhoops
 * nearly touch (an estimate). */
#define TP_DRUM_SET_GAP_M 0.05

/* The set of a score without a `drums` line: the paper's one 26-inch drum
 * (head radius 0.33 m) tuned to 150 Hz, american setup. */
void tp_drum_set_default(struct tp_drum_set *set);

/* The drum in front of the player, at the origin (where the paper's one drum
 * stands): the middle one of an odd number of drums (0-based place), -1 for
 * an even number (the player stands between the middle two). */
int tp_drum_set_front(const struct tp_drum_set *set);

/* Places the set around the player's turning axis at (axis_x_m, 0) (the
 * spine, skeleton.h), the player facing -x: every head's centre at
 * s + 0.667 a from the axis (a its radius, 0.667 the r/a of the usual
 * beating spot, s that spot's distance on the paper's drum at the origin),
 * so that a stroke at one third on any drum is the paper's drum's stroke
 * turned about the axis; each neighbour's centre the two heads' radii and
 * TP_DRUM_SET_GAP_M apart (a chord); place 1 on the player's left in the
 * american setup and on the right in the german; the middle drum straight
 * ahead (at the origin when it is the paper's 26-inch size), or the middle
 * two on either side of straight ahead. towards_player is the unit vector
 * from the head's centre to the axis. Fills out[0..count). */
void tp_drum_set_place(const struct tp_drum_set *set, double axis_x_m,
                       struct tp_drum_place out[TP_DRUM_SET_MAX]);

/* The head radius of a drum of size_in inches: the paper's 0.33 m scaled by
 * size / 26 (0.33 m is a 26-inch head to 0.1 %). */
double tp_drum_radius_m(double size_in);

/* The usable range of a drum of size_in inches (20..34), Hz: a minor sixth,
 * the perfect fifth from 32" D2, 29" F2, 26" Bb2, 23" D3, 20" F3 and the
 * semitone below it (32" C#2..A2, 26" A2..F3); between those sizes
 * interpolated by semitones, beyond 32" one semitone lower per inch. */
void tp_drum_range_hz(double size_in, double *low_hz, double *high_hz);

/* 1 when pitch_hz is within the range of a drum of size_in inches (to a
 * cent at either end). */
int tp_drum_in_range(double size_in, double pitch_hz);

/* Parses a pitch: a note name with octave, equal-tempered with A4 = 440 Hz
 * (C4 = middle C = 261.63 Hz), a letter A..G, one sharp `#` or flat `b`,
 * an octave 0..9 (`F2`, `C#3`, `Bb2`), or a frequency in Hz (`110Hz`,
 * `146.8Hz`). Returns 0 and sets *hz, or -1 when the word is no pitch. */
int tp_pitch_parse(const char *word, double *hz);

/* 1 when the word is meant as a pitch (a letter A..G first, or a number
 * followed by `Hz`), so that a malformed one is reported as a pitch. */
int tp_pitch_looks_like(const char *word);

/* The nearest note's name of pitch_hz ("F#2"), with the cents beside it when
 * it is more than one cent away ("D3+25c"). Returns buf. */
const char *tp_pitch_name(double pitch_hz, char *buf, size_t size);

/* 1 when two pitches are the same for choosing a drum: within 10 cents. */
int tp_pitch_same(double a_hz, double b_hz);

/* The time a timpanist needs to retune a drum from from_hz to to_hz with the
 * pedal, checking the new pitch by ear, s: 0 for no change, else
 * 0.5 s + 0.1 s per semitone (1 s for a fourth). An estimate. */
double tp_pedal_time_s(double from_hz, double to_hz);

#ifdef __cplusplus
}
#endif

#endif
