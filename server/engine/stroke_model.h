/* stroke_model.h — the designed path of the stick tip in one single-beat
 * stroke, and the rules that size it: preparation height and striking speed
 * by grip, variation, dynamic and tempo (the paper's section 2 typology, with
 * the biomechanics of server/doc/sources.md).
 *
 * In: grip, variation, dynamic, tempo, the performer's style, the tip's ready
 * position and the beating spot. Out: the tip's position and velocity at any
 * time of the stroke (t = 0 at the impact). The gesture-database generator
 * (data/tools) solves this path into joint angles; the planner uses the same
 * rules to rescale a unit captured at one tempo and dynamic to another.
 *
 * Stroke shape, as the height h of the bottom of the mallet's felt ball above
 * the head's plane (tip height minus TP_MALLET_RADIUS_M), in phases that join
 * with continuous height and velocity:
 *   wait      at the ready height, for the performer's timing skew
 *   rise      ready -> preparation height P (zero velocity at both ends); the
 *             German grip then holds the top briefly, the French grip goes on
 *             into the downstroke at once (its continuous, oscillating
 *             preparation: Bouenard ENACTIVE 2008)
 *   down      P -> 0 (the head), arriving at the striking speed V at
 *             constant speed (no braking before the head); lasts about
 *             1.5 P / V
 *   impact    0 -> -aim depth, the lowest point at t = 0: the
 *             path is aimed below the head so that the physics makes contact
 *             at speed V; it goes on at V (zero acceleration at the head, as
 *             the downstroke arrives) and brakes to rest at the lowest point,
 *             so that a contact a few mm late still meets the head at
 *             nearly V
 *   rebound   back up to the head at the rebound speed (a fraction of V)
 *   lift      head -> lift height with zero final velocity (staccato lifts
 *             high and fast; tenuto stays a little above the head)
 *   dwell     at the lift height (tenuto dwells near the head)
 *   return    lift height -> ready height, arriving at the unit's end.
 * Horizontally the tip moves from its ready position to the beating spot
 * during the wait and rise, strikes there, and goes back during the return;
 * a raised tip is also drawn towards the player (+x) by arc_per_m of its
 * height, the arc of a stick turning about the hand (the grip's arc at the
 * ready pose, the variation's in the stroke: the vertical accent descends
 * nearly straight down, the steep descent of its name).
 */
#ifndef TP_STROKE_MODEL_H
#define TP_STROKE_MODEL_H

#include "typology.h"

#ifdef __cplusplus
extern "C" {
#endif

/* How far below the head the impact is aimed, m (1-3 cm: contact at speed):
 * TP_STROKE_AIM_DEPTH_M, or deeper for a fast stroke, so that its contact
 * comes TP_STROKE_CONTACT_LEAD_S or more before the lowest point (more than
 * one frame of a 240 Hz unit: the frames then hold the speed at the head).
 * A deeper aim holds the stick down on the head for longer. */
#define TP_STROKE_AIM_DEPTH_M 0.02
#define TP_STROKE_CONTACT_LEAD_S 0.005
/* The tempo the preparation heights are given at, bpm. */
#define TP_STROKE_REFERENCE_TEMPO_BPM 90.0
/* The head the synthetic database was captured on (the paper's), m. */
#define TP_STROKE_HEAD_RADIUS_M 0.33

/* Preparation height P, m: the bottom of the felt ball above the head at the
 * top of the preparation. Grows with the dynamic, shrinks with the tempo
 * (estimate: bead travel 0.35-0.4 m at 50 bpm, much less at 120 bpm; accents
 * prepared higher, Dahl 2000/2004), is set so that a legato mf stroke at
 * 90 bpm has the measured tip vertical range, French 434 mm and German
 * 179 mm (Bouenard ENACTIVE 2008), and approaches 0.6 m at most. */
double tp_stroke_preparation_height_m(enum tp_grip grip, enum tp_variation variation,
                                      enum tp_dynamic dynamic, double tempo_bpm);
/* The same a step of the way (0..1) to the next louder dynamic. */
double tp_stroke_preparation_height_step_m(enum tp_grip grip, enum tp_variation variation,
                                           enum tp_dynamic dynamic, double step,
                                           double tempo_bpm);

/* Striking speed V of the tip at the head, m/s: tp_dynamic_speed_mps scaled by
 * the variation (accents about 2x, Dahl 2000/2004), approaching 12 m/s at
 * most (a loud accent). The same at every tempo: a faster tempo lowers the
 * preparation, not the speed. */
double tp_stroke_striking_speed_mps(enum tp_variation variation, enum tp_dynamic dynamic);

/* The same a step of the way (0..1) from the dynamic to the next louder one
 * (tp_dynamic_speed_step_mps): a hairpin's strokes; step 0 is the above. */
double tp_stroke_striking_speed_step_mps(enum tp_variation variation, enum tp_dynamic dynamic,
                                         double step);

/* The lowest preparation height from which the downstroke reaches speed V
 * with at most TP_STROKE_MAX_ACCELERATION_MPS2 (its peak acceleration, at
 * the top, is 4 V^2 / (3 P)) and lasts at least TP_STROKE_MIN_DOWNSTROKE_S
 * (1.5 P / V), m: a fast tempo lowers a preparation no further. */
#define TP_STROKE_MAX_ACCELERATION_MPS2 450.0
#define TP_STROKE_MIN_DOWNSTROKE_S 0.04
double tp_stroke_min_preparation_m(double speed_mps);

/* A performer's style. */
struct tp_stroke_style {
    double preparation_scale; /* multiplies P */
    double timing_skew;       /* wait before the rise, fraction of a beat (0..0.3) */
};

/* A fully sized stroke: times in s relative to the impact, heights in m. */
struct tp_stroke_shape {
    double beat_s;
    double start_s, end_s;       /* the unit's first and last instants */
    double ready_height_m;       /* h at start and end */
    double preparation_height_m; /* P */
    double striking_speed_mps;   /* V, downwards, at h = 0 */
    double aim_depth_m;          /* the lowest point's depth below the head */
    double rebound_speed_mps;    /* upwards, at h = 0 after the impact */
    double lift_height_m;
    double rise_start_s, rise_end_s, down_start_s, contact_s;
    double rebound_end_s, lift_end_s, return_start_s;
    double ready_xy_m[2];    /* the tip's ready position, world x, y */
    double spot_xy_m[2];     /* the beating spot */
    double ready_arc_per_m;  /* +x drift of the tip per m of height, at rest */
    double stroke_arc_per_m; /* ... and in the stroke (engagement 1) */
};

/* Sizes a stroke. start_s < 0 < end_s are the unit's bounds (about one beat
 * before and half a beat after the impact); ready_height_m is h at rest. */
void tp_stroke_shape_make(struct tp_stroke_shape *shape, enum tp_grip grip,
                          enum tp_variation variation, enum tp_dynamic dynamic,
                          double tempo_bpm, const struct tp_stroke_style *style, double start_s,
                          double end_s, double ready_height_m, const double ready_xy_m[2],
                          const double spot_xy_m[2]);

/* Height h (m) and its rate (m/s) at time t_s (clamped to the unit). */
void tp_stroke_height(const struct tp_stroke_shape *shape, double t_s, double *height_m,
                      double *rate_mps);

/* How far the stroke has left the ready position at t_s: 0 at the unit's
 * start and end, 1 from the downstroke to the return, smooth in between
 * (the horizontal move to the beating spot follows it). */
double tp_stroke_engagement(const struct tp_stroke_shape *shape, double t_s);

/* The centre of the felt ball in world coordinates (skeleton.h) at t_s. */
void tp_stroke_tip(const struct tp_stroke_shape *shape, double t_s, double tip_m[3]);

/* The beating spot of a location for a hand, world x, y, m: radius r/a from
 * tp_location_radius on the player's side (+x), 0.2 rad towards the hand's
 * side. */
void tp_stroke_spot(enum tp_location location, enum tp_hand hand, double head_radius_m,
                    double spot_xy_m[2]);

#ifdef __cplusplus
}
#endif

#endif
