/* typology.h — the timpani gesture typology of the paper (section 2): hands,
 * grips, playing variations, beat locations, and the dynamics that the paper
 * names as future work. Names, parsing and the physical meaning of each value.
 * Shared by the score, the gesture database, the planner and the shells.
 */
#ifndef TP_TYPOLOGY_H
#define TP_TYPOLOGY_H

#ifdef __cplusplus
extern "C" {
#endif

enum tp_hand { TP_LEFT = 0, TP_RIGHT = 1, TP_HAND_COUNT = 2 };

enum tp_grip { TP_GERMAN = 0, TP_FRENCH = 1, TP_GRIP_COUNT = 2 };

enum tp_variation {
    TP_LEGATO = 0,
    TP_TENUTO,
    TP_ACCENT,
    TP_VERTICAL_ACCENT,
    TP_STACCATO,
    TP_ROLL, /* one stroke of a single-stroke roll: small, wrist-driven, quick lift */
    TP_VARIATION_COUNT,
    /* The variations of the paper's typology, each a single beat; a roll's
     * strokes come after them. */
    TP_SINGLE_VARIATION_COUNT = TP_ROLL
};

enum tp_location { TP_CENTRE = 0, TP_ONE_THIRD, TP_RIM, TP_LOCATION_COUNT };

enum tp_dynamic { TP_PP = 0, TP_P, TP_MP, TP_MF, TP_F, TP_FF, TP_DYNAMIC_COUNT };

/* Canonical names, as written in scores, the index file and OSC. */
const char *tp_hand_name(enum tp_hand hand);             /* "left", "right" */
const char *tp_grip_name(enum tp_grip grip);             /* "german", "french" */
const char *tp_variation_name(enum tp_variation v);      /* "vertical_accent", ... */
const char *tp_location_name(enum tp_location location); /* "one_third", ... */
const char *tp_dynamic_name(enum tp_dynamic dynamic);    /* "pp" ... "ff" */

/* Parsing: return 0 and set *out on success, -1 for an unknown word.
 * Hands accept L, R, left, right; locations accept centre and center. */
int tp_hand_parse(const char *word, enum tp_hand *out);
int tp_grip_parse(const char *word, enum tp_grip *out);
int tp_variation_parse(const char *word, enum tp_variation *out);
int tp_location_parse(const char *word, enum tp_location *out);
int tp_dynamic_parse(const char *word, enum tp_dynamic *out);

/* The tempi a score or a live player may ask for, bpm: one range for the
 * score's tempo and ramp lines and for OSC's /tempo. */
#define TP_TEMPO_MIN_BPM 30.0
#define TP_TEMPO_MAX_BPM 300.0

/* The beat location as a normalised distance r/a from the head's centre
 * (server/doc/score-format.md): centre 0, one_third 0.667, rim 0.9. */
double tp_location_radius(enum tp_location location);

/* A dynamic's nominal striking speed of the stick tip, m/s, from the
 * estimates of server/doc/sources.md (Dahl 2000, 2004): pp 1.5, p 2.3, mp 3.1, mf 4.0,
 * f 5.8, ff 8.5. Geometric steps so that each of pp -> mf -> ff is >= 1.3x. */
double tp_dynamic_speed_mps(enum tp_dynamic dynamic);

/* The speed of a dynamic step of the way (0..1) to the next louder one, on
 * the same geometric scale: a hairpin's strokes between its two dynamics.
 * step 0 gives tp_dynamic_speed_mps; ff stays ff. */
double tp_dynamic_speed_step_mps(enum tp_dynamic dynamic, double step);

#ifdef __cplusplus
}
#endif

#endif
