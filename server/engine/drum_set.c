/* drum_set.c — timpani sizes, ranges, pitch names and the pedal; see
 * drum_set.h.
 *
 * Sizes and ranges: a professional set is four drums of 32, 29, 26 and 23
 * inches, a 20-inch one added for the top, each with a usable range of about
 * a perfect fifth, together D2 to A3 and C4 (Papastefan, "Timpani Sizes and
 * Ranges", Percussive Notes; the Vienna Symphonic Library's instrument notes
 * give each drum about a sixth). A drum's range here is its fifth and the
 * semitone below. The pedal: about 1 s for a change of a
 * fourth, the player's check by ear included (an estimate,
 * server/doc/sources.md).
 */
#include "drum_set.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define A4_HZ 440.0
#define A4_MIDI 69
/* Papastefan's fifth and a semitone below it: a minor sixth, as VSL's
 * notes give each drum, which holds the standard tuning D2 F2 A2 D3. */
#define RANGE_BELOW_SEMITONES 1.0
#define RANGE_SEMITONES 8.0
#define SAME_PITCH_CENTS 10.0
#define RANGE_SLACK_CENTS 1.0
#define PEDAL_BASE_S 0.5         /* estimate: finding the pitch by ear */
#define PEDAL_PER_SEMITONE_S 0.1 /* estimate: with the base, 1 s a fourth */
#define NO_CHANGE_SEMITONES 0.01

void tp_drum_set_default(struct tp_drum_set *set)
{
    memset(set, 0, sizeof *set);
    set->count = 1;
    set->setup = TP_SETUP_AMERICAN;
    set->drums[0] = (struct tp_set_drum){TP_DEFAULT_DRUM_SIZE_IN, TP_DEFAULT_DRUM_RADIUS_M,
                                         TP_DEFAULT_DRUM_PITCH_HZ};
}

/* The slot of each place: its position counted from the player's left. */
static void slots_of(const struct tp_drum_set *set, int place_of_slot[TP_DRUM_SET_MAX])
{
    for (int slot = 0; slot < set->count; slot++)
        place_of_slot[slot] = set->setup == TP_SETUP_GERMAN ? set->count - 1 - slot : slot;
}

int tp_drum_set_front(const struct tp_drum_set *set)
{
    if (set->count % 2 == 0)
        return -1;
    int place_of_slot[TP_DRUM_SET_MAX];
    slots_of(set, place_of_slot);
    return place_of_slot[set->count / 2];
}

/* The beating spot of the placement: r/a of the usual spot, one third in
 * from the rim (typology.c's one_third). */
#define BEATING_SPOT_R 0.667

/* A drum's centre's distance from the turning axis: its beating spot, on
 * the side facing the player, at the paper's drum's spot's distance. */
static double centre_distance_m(const struct tp_set_drum *drum, double spot_m)
{
    return spot_m + BEATING_SPOT_R * drum->radius_m;
}

/* The angle about the turning axis between two neighbouring heads' centres
 * that puts them TP_DRUM_SET_GAP_M apart at their edges (the triangle of the
 * axis and the two centres), rad. */
static double neighbour_angle_rad(const struct tp_set_drum *a, const struct tp_set_drum *b,
                                  double spot_m)
{
    double da = centre_distance_m(a, spot_m), db = centre_distance_m(b, spot_m);
    double chord_m = a->radius_m + b->radius_m + TP_DRUM_SET_GAP_M;
    double c = (da * da + db * db - chord_m * chord_m) / (2.0 * da * db);
    return acos(fmax(-1.0, fmin(c, 1.0)));
}

/* The angles of the slots from the first, rad. */
static void slot_angles(const struct tp_drum_set *set, const int place_of_slot[], double spot_m,
                        double angle_rad[TP_DRUM_SET_MAX])
{
    angle_rad[0] = 0.0;
    for (int slot = 1; slot < set->count; slot++)
        angle_rad[slot] =
            angle_rad[slot - 1] + neighbour_angle_rad(&set->drums[place_of_slot[slot - 1]],
                                                      &set->drums[place_of_slot[slot]], spot_m);
}

/* The angle of straight ahead from the first slot: the middle slot's, or
 * half way between the middle two. */
static double ahead_rad(int n, const double angle_rad[])
{
    return n % 2 ? angle_rad[n / 2] : 0.5 * (angle_rad[n / 2 - 1] + angle_rad[n / 2]);
}

void tp_drum_set_place(const struct tp_drum_set *set, double axis_x_m,
                       struct tp_drum_place out[TP_DRUM_SET_MAX])
{
    int n = set->count, place_of_slot[TP_DRUM_SET_MAX];
    slots_of(set, place_of_slot);
    double spot_m = axis_x_m - BEATING_SPOT_R * TP_DEFAULT_DRUM_RADIUS_M;
    double angle_rad[TP_DRUM_SET_MAX];
    slot_angles(set, place_of_slot, spot_m, angle_rad);
    double ahead = ahead_rad(n, angle_rad);
    for (int slot = 0; slot < n; slot++) {
        int place = place_of_slot[slot];
        double a = angle_rad[slot] - ahead;
        double d = centre_distance_m(&set->drums[place], spot_m);
        /* axis_x_m - d cos(a), written so that a drum of the paper's size
         * straight ahead stands exactly where the paper's drum does */
        double x = BEATING_SPOT_R * (TP_DEFAULT_DRUM_RADIUS_M - set->drums[place].radius_m) +
                   d * (1.0 - cos(a));
        double y = d * sin(a);
        out[place] = (struct tp_drum_place){x, y, {cos(a), -sin(a)}};
    }
}

double tp_drum_radius_m(double size_in)
{
    return TP_DEFAULT_DRUM_RADIUS_M * (size_in / TP_DEFAULT_DRUM_SIZE_IN);
}

static double midi_to_hz(double midi)
{
    return A4_HZ * pow(2.0, (midi - A4_MIDI) / 12.0);
}

static double hz_to_midi(double hz)
{
    return A4_MIDI + 12.0 * log2(hz / A4_HZ);
}

/* The lowest note of a drum's fifth, as a MIDI number (fractional between
 * sizes). */
static double lowest_midi(double size_in)
{
    /* Papastefan: 20" F3, 23" D3, 26" Bb2, 29" F2, 32" D2 */
    static const double size[] = {20.0, 23.0, 26.0, 29.0, 32.0};
    static const double low[] = {53.0, 50.0, 46.0, 41.0, 38.0};
    const int n = (int)(sizeof size / sizeof size[0]);
    if (size_in >= size[n - 1])
        return low[n - 1] - (size_in - size[n - 1]);
    int i = 0;
    while (i < n - 2 && size_in > size[i + 1])
        i++;
    double t = (size_in - size[i]) / (size[i + 1] - size[i]);
    return low[i] + t * (low[i + 1] - low[i]);
}

void tp_drum_range_hz(double size_in, double *low_hz, double *high_hz)
{
    double low = lowest_midi(size_in) - RANGE_BELOW_SEMITONES;
    *low_hz = midi_to_hz(low);
    *high_hz = midi_to_hz(low + RANGE_SEMITONES);
}

int tp_drum_in_range(double size_in, double pitch_hz)
{
    double low = lowest_midi(size_in) - RANGE_BELOW_SEMITONES, midi = hz_to_midi(pitch_hz);
    double slack = RANGE_SLACK_CENTS / 100.0;
    return midi >= low - slack && midi <= low + RANGE_SEMITONES + slack;
}

/* The semitone of a letter above C. */
static int letter_semitone(char letter)
{
    static const int semitone[] = {9, 11, 0, 2, 4, 5, 7}; /* A B C D E F G */
    return semitone[letter - 'A'];
}

static int parse_note_name(const char *word, double *hz)
{
    if (word[0] < 'A' || word[0] > 'G')
        return -1;
    int midi = letter_semitone(word[0]);
    const char *s = word + 1;
    if (*s == '#' || *s == 'b')
        midi += *s++ == '#' ? 1 : -1;
    if (s[0] < '0' || s[0] > '9' || s[1] != '\0')
        return -1;
    midi += 12 * (s[0] - '0' + 1);
    *hz = midi_to_hz(midi);
    return 0;
}

/* A plain decimal (digits with an optional fraction) then "Hz". */
static int parse_frequency(const char *word, double *hz)
{
    const char *s = word;
    int digits = 0;
    for (; *s >= '0' && *s <= '9'; s++)
        digits++;
    if (*s == '.')
        for (s++; *s >= '0' && *s <= '9'; s++)
            digits++;
    if (digits == 0 || strcmp(s, "Hz") != 0)
        return -1;
    *hz = strtod(word, NULL);
    return isfinite(*hz) && *hz > 0.0 ? 0 : -1;
}

int tp_pitch_parse(const char *word, double *hz)
{
    if (parse_note_name(word, hz) == 0 || parse_frequency(word, hz) == 0)
        return 0;
    return -1;
}

int tp_pitch_looks_like(const char *word)
{
    size_t n = strlen(word);
    if (word[0] >= 'A' && word[0] <= 'G')
        return 1;
    return n > 2 && strcmp(word + n - 2, "Hz") == 0;
}

const char *tp_pitch_name(double pitch_hz, char *buf, size_t size)
{
    static const char *const names[] = {"C",  "C#", "D",  "Eb", "E",  "F",
                                        "F#", "G",  "Ab", "A",  "Bb", "B"};
    double midi = hz_to_midi(pitch_hz);
    int nearest = (int)lround(midi);
    int cents = (int)lround(100.0 * (midi - nearest));
    int octave = (int)floor(nearest / 12.0) - 1;
    const char *name = names[((nearest % 12) + 12) % 12];
    if (abs(cents) <= 1)
        snprintf(buf, size, "%s%d", name, octave);
    else
        snprintf(buf, size, "%s%d%+dc", name, octave, cents);
    return buf;
}

int tp_pitch_same(double a_hz, double b_hz)
{
    return fabs(1200.0 * log2(a_hz / b_hz)) <= SAME_PITCH_CENTS;
}

double tp_pedal_time_s(double from_hz, double to_hz)
{
    double semitones = fabs(hz_to_midi(to_hz) - hz_to_midi(from_hz));
    if (semitones < NO_CHANGE_SEMITONES)
        return 0.0;
    return PEDAL_BASE_S + PEDAL_PER_SEMITONE_S * semitones;
}
