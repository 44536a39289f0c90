/* stroke_model.c — the designed stick-tip stroke; see stroke_model.h.
 *
 * In: the stroke's conditions and style. Out: its sized phases, and the tip's
 * height, rate and position at any instant. Section 2 of the paper (the
 * variations of the typology), sized by server/doc/sources.md.
 */
#include "stroke_model.h"

#include <math.h>

#include "skeleton.h"

/* Legato mf at the reference tempo: tip vertical range = P + aim depth =
 * 434 mm French, 179 mm German (Bouenard ENACTIVE 2008). */
static const double legato_preparation_m[TP_GRIP_COUNT] = {
    [TP_GERMAN] = 0.179 - TP_STROKE_AIM_DEPTH_M,
    [TP_FRENCH] = 0.434 - TP_STROKE_AIM_DEPTH_M,
};

/* Preparation shrinks with tempo as (reference / tempo)^0.6: 1.4x at 50 bpm,
 * 0.84x at 120 bpm, so that the mean of the two grips' bead travel is about
 * 0.38 m at 50 bpm (estimate: 0.35-0.4 m at 50 bpm, much less at 120). */
#define TEMPO_EXPONENT 0.6
/* Preparation grows with striking speed as (V / V_mf)^0.6 (Dahl 2000, 2004:
 * preparatory height and striking velocity both rise with the dynamic). */
#define DYNAMIC_EXPONENT 0.6
/* The German player holds the top of the preparation for this fraction of a
 * beat; the French preparation turns over without a pause (Bouenard ENACTIVE 2008). */
#define GERMAN_TOP_HOLD_BEATS 0.06
/* The shortest rise, and the shortest return (which also brings the tip
 * back from the beating spot to its ready position), fractions of a beat. */
#define MIN_PHASE_BEATS 0.08
#define MIN_RETURN_BEATS 0.2

struct variation_rule {
    double height_factor;    /* P relative to legato */
    double speed_factor;     /* V relative to the dynamic's speed */
    double steepness;        /* downstroke time = steepness * P / V (>= 1/3); at
                             * 1.5 the tip meets the head at constant speed,
                             * above it accelerating into the head */
    double rebound_factor;   /* rebound speed / V */
    double lift_fraction;    /* lift height: ready + fraction * (P - ready) ... */
    double lift_near_head_m; /* ... or, when > 0, this height near the head */
    double dwell_beats;      /* time held at the lift height */
    double arc_factor;       /* horizontal arc relative to the grip's */
};

/* Accents: prepared higher with about 2x the striking speed (Dahl 2000,
 * 2004); the vertical accent descends steeply and straight; staccato lifts
 * fast and high; tenuto stays near the head (section 2 typology). A roll
 * stroke is small and wrist-driven: half a legato preparation, a short arc,
 * and a quick lift off the head so that the stick leaves it at once and
 * does not fall back on it before the other hand's stroke (estimates). */
static const struct variation_rule rules[TP_VARIATION_COUNT] = {
    [TP_LEGATO] = {1.00, 1.00, 1.5, 0.45, 0.30, 0.0, 0.0, 1.0},
    [TP_TENUTO] = {0.85, 0.85, 1.55, 0.25, 0.00, 0.015, 0.20, 1.0},
    [TP_ACCENT] = {1.30, 2.00, 1.5, 0.40, 0.25, 0.0, 0.0, 1.0},
    [TP_VERTICAL_ACCENT] = {1.40, 2.10, 1.5, 0.35, 0.25, 0.0, 0.0, 0.2},
    [TP_STACCATO] = {0.90, 1.05, 1.5, 0.75, 0.60, 0.0, 0.0, 1.0},
    [TP_ROLL] = {0.50, 1.00, 1.5, 0.80, 0.60, 0.0, 0.0, 0.5},
};

/* +x drift per m of height: the German stick turns about the wrist (larger
 * arc), the French with the forearm lifting towards upright (estimates). */
static const double grip_arc_per_m[TP_GRIP_COUNT] = {[TP_GERMAN] = 0.25, [TP_FRENCH] = 0.15};

/* Striking speeds above SPEED_KNEE_MPS approach SPEED_CEILING_MPS: an
 * accent at f or ff is not twice a legato stroke's 6-9 m/s (Dahl 2000,
 * 2004: ff legato 7-10 m/s), but what an arm can drive a mallet at
 * (estimate). */
#define SPEED_KNEE_MPS 9.0
#define SPEED_CEILING_MPS 12.0
/* Preparation heights above PREPARATION_KNEE_M approach
 * PREPARATION_CEILING_M (preparatory heights 0-600 mm, Dahl 2004, "Playing the Accent"). */
#define PREPARATION_KNEE_M 0.45
#define PREPARATION_CEILING_M 0.60

static const struct variation_rule *rule_of(enum tp_variation variation)
{
    return &rules[variation >= 0 && variation < TP_VARIATION_COUNT ? variation : TP_LEGATO];
}

/* x up to the knee, then towards the ceiling smoothly (C1, a tanh knee). */
static double soft_ceiling(double x, double knee, double ceiling)
{
    if (x <= knee)
        return x;
    double band = ceiling - knee;
    return knee + band * tanh((x - knee) / band);
}

double tp_stroke_striking_speed_mps(enum tp_variation variation, enum tp_dynamic dynamic)
{
    return tp_stroke_striking_speed_step_mps(variation, dynamic, 0.0);
}

double tp_stroke_striking_speed_step_mps(enum tp_variation variation, enum tp_dynamic dynamic,
                                         double step)
{
    return soft_ceiling(rule_of(variation)->speed_factor *
                            tp_dynamic_speed_step_mps(dynamic, step),
                        SPEED_KNEE_MPS, SPEED_CEILING_MPS);
}

double tp_stroke_min_preparation_m(double speed_mps)
{
    /* The downstroke's cubic from rest at P to -V at the head over 1.5 P / V
     * (size_before_impact) has its largest acceleration, 4 V^2 / (3 P), at
     * its top. The limits are estimates: the accents of the database (mf,
     * 8 m/s from 0.2 m at 90 bpm) reach the acceleration; a shorter
     * downstroke than TP_STROKE_MIN_DOWNSTROKE_S is faster than the
     * simulated arm's servos follow. */
    double accelerating_m =
        4.0 * speed_mps * speed_mps / (3.0 * TP_STROKE_MAX_ACCELERATION_MPS2);
    double lasting_m = TP_STROKE_MIN_DOWNSTROKE_S * speed_mps / 1.5;
    return accelerating_m > lasting_m ? accelerating_m : lasting_m;
}

double tp_stroke_preparation_height_m(enum tp_grip grip, enum tp_variation variation,
                                      enum tp_dynamic dynamic, double tempo_bpm)
{
    return tp_stroke_preparation_height_step_m(grip, variation, dynamic, 0.0, tempo_bpm);
}

double tp_stroke_preparation_height_step_m(enum tp_grip grip, enum tp_variation variation,
                                           enum tp_dynamic dynamic, double step,
                                           double tempo_bpm)
{
    double tempo = tempo_bpm < 20 ? 20 : tempo_bpm > 300 ? 300 : tempo_bpm;
    double base = legato_preparation_m[grip == TP_FRENCH ? TP_FRENCH : TP_GERMAN];
    double dynamic_ratio =
        tp_dynamic_speed_step_mps(dynamic, step) / tp_dynamic_speed_mps(TP_MF);
    double height = base * rule_of(variation)->height_factor *
                    pow(TP_STROKE_REFERENCE_TEMPO_BPM / tempo, TEMPO_EXPONENT) *
                    pow(dynamic_ratio, DYNAMIC_EXPONENT);
    return soft_ceiling(height, PREPARATION_KNEE_M, PREPARATION_CEILING_M);
}

static double clamp(double x, double lo, double hi)
{
    return x < lo ? lo : x > hi ? hi : x;
}

static void size_before_impact(struct tp_stroke_shape *s, enum tp_grip grip,
                               const struct tp_stroke_style *style, double steepness)
{
    double hold = grip == TP_GERMAN ? GERMAN_TOP_HOLD_BEATS * s->beat_s : 0.0;
    double min_phase = MIN_PHASE_BEATS * s->beat_s;
    s->contact_s = -1.5 * s->aim_depth_m / s->striking_speed_mps;
    s->down_start_s =
        s->contact_s - steepness * s->preparation_height_m / s->striking_speed_mps;
    s->rise_end_s = s->down_start_s - hold;
    double skew = clamp(style->timing_skew, 0.0, 0.3) * s->beat_s;
    s->rise_start_s = clamp(s->start_s + skew, s->start_s, s->rise_end_s - min_phase);
    if (s->rise_start_s < s->start_s)
        s->rise_start_s = s->start_s;
}

static void size_after_impact(struct tp_stroke_shape *s, const struct variation_rule *rule)
{
    double min_phase = MIN_RETURN_BEATS * s->beat_s;
    s->rebound_speed_mps = rule->rebound_factor * s->striking_speed_mps;
    double lift =
        s->ready_height_m + rule->lift_fraction * (s->preparation_height_m - s->ready_height_m);
    s->lift_height_m = rule->lift_near_head_m > 0 ? rule->lift_near_head_m : lift;
    s->rebound_end_s = 2.0 * s->aim_depth_m / s->rebound_speed_mps;
    s->lift_end_s = s->rebound_end_s + 1.5 * s->lift_height_m / s->rebound_speed_mps;
    s->return_start_s = s->lift_end_s + rule->dwell_beats * s->beat_s;
    if (s->return_start_s > s->end_s - min_phase)
        s->return_start_s = s->end_s - min_phase;
    if (s->return_start_s < s->lift_end_s)
        s->return_start_s = s->lift_end_s;
}

void tp_stroke_shape_make(struct tp_stroke_shape *shape, enum tp_grip grip,
                          enum tp_variation variation, enum tp_dynamic dynamic,
                          double tempo_bpm, const struct tp_stroke_style *style, double start_s,
                          double end_s, double ready_height_m, const double ready_xy_m[2],
                          const double spot_xy_m[2])
{
    const struct variation_rule *rule = rule_of(variation);
    struct tp_stroke_shape *s = shape;
    s->beat_s = 60.0 / (tempo_bpm > 1 ? tempo_bpm : 1);
    s->start_s = start_s;
    s->end_s = end_s;
    s->ready_height_m = ready_height_m;
    double top = style->preparation_scale *
                 tp_stroke_preparation_height_m(grip, variation, dynamic, tempo_bpm);
    s->preparation_height_m = top > ready_height_m + 0.01 ? top : ready_height_m + 0.01;
    s->striking_speed_mps = tp_stroke_striking_speed_mps(variation, dynamic);
    s->aim_depth_m =
        fmax(TP_STROKE_AIM_DEPTH_M, TP_STROKE_CONTACT_LEAD_S * s->striking_speed_mps / 1.5);
    size_before_impact(s, grip, style, rule->steepness);
    size_after_impact(s, rule);
    for (int k = 0; k < 2; k++) {
        s->ready_xy_m[k] = ready_xy_m[k];
        s->spot_xy_m[k] = spot_xy_m[k];
    }
    s->ready_arc_per_m = grip_arc_per_m[grip == TP_FRENCH ? TP_FRENCH : TP_GERMAN];
    s->stroke_arc_per_m = s->ready_arc_per_m * rule->arc_factor;
}

/* Cubic Hermite from (p0, v0) at t0 to (p1, v1) at t1, evaluated at t. */
static void hermite(double p0, double v0, double p1, double v1, double t0, double t1, double t,
                    double *p, double *v)
{
    double span = t1 - t0;
    if (span <= 0) {
        *p = p1;
        *v = v1;
        return;
    }
    double s = clamp((t - t0) / span, 0.0, 1.0);
    double s2 = s * s, s3 = s2 * s;
    *p = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * span * v0 + (-2 * s3 + 3 * s2) * p1 +
         (s3 - s2) * span * v1;
    *v = ((6 * s2 - 6 * s) * p0 + (3 * s2 - 4 * s + 1) * span * v0 + (-6 * s2 + 6 * s) * p1 +
          (3 * s2 - 2 * s) * span * v1) /
         span;
}

void tp_stroke_height(const struct tp_stroke_shape *s, double t_s, double *height_m,
                      double *rate_mps)
{
    double t = clamp(t_s, s->start_s, s->end_s);
    double depth = s->aim_depth_m;
    double ready = s->ready_height_m, top = s->preparation_height_m;
    double lift = s->lift_height_m;
    if (t < s->rise_start_s) {
        *height_m = ready;
        *rate_mps = 0;
    } else if (t < s->down_start_s) {
        hermite(ready, 0, top, 0, s->rise_start_s, s->rise_end_s, t, height_m, rate_mps);
    } else if (t < s->contact_s) {
        hermite(top, 0, 0, -s->striking_speed_mps, s->down_start_s, s->contact_s, t, height_m,
                rate_mps);
    } else if (t < 0) {
        /* on from -V at the head with the downstroke's zero acceleration,
         * braking to rest at -depth (a cubic over 1.5 depth / V) */
        hermite(0, -s->striking_speed_mps, -depth, 0, s->contact_s, 0, t, height_m, rate_mps);
    } else if (t < s->rebound_end_s) {
        double a = s->rebound_speed_mps / s->rebound_end_s;
        *height_m = -depth + 0.5 * a * t * t;
        *rate_mps = a * t;
    } else if (t < s->return_start_s) {
        hermite(0, s->rebound_speed_mps, lift, 0, s->rebound_end_s, s->lift_end_s, t, height_m,
                rate_mps);
    } else {
        hermite(lift, 0, ready, 0, s->return_start_s, s->end_s, t, height_m, rate_mps);
    }
}

/* 0 -> 1 with zero rate at both ends (cubic smoothstep). */
static double smoothstep(double t0, double t1, double t)
{
    if (t1 <= t0)
        return t < t0 ? 0.0 : 1.0;
    double s = clamp((t - t0) / (t1 - t0), 0.0, 1.0);
    return s * s * (3 - 2 * s);
}

double tp_stroke_engagement(const struct tp_stroke_shape *s, double t_s)
{
    return smoothstep(s->start_s, s->down_start_s, t_s) -
           smoothstep(s->return_start_s, s->end_s, t_s);
}

void tp_stroke_tip(const struct tp_stroke_shape *s, double t_s, double tip_m[3])
{
    double h, rate;
    tp_stroke_height(s, t_s, &h, &rate);
    double towards_spot = tp_stroke_engagement(s, t_s);
    for (int k = 0; k < 2; k++)
        tip_m[k] = s->ready_xy_m[k] + towards_spot * (s->spot_xy_m[k] - s->ready_xy_m[k]);
    tip_m[0] +=
        (s->ready_arc_per_m + towards_spot * (s->stroke_arc_per_m - s->ready_arc_per_m)) * h;
    tip_m[2] = h + TP_MALLET_RADIUS_M;
}

void tp_stroke_spot(enum tp_location location, enum tp_hand hand, double head_radius_m,
                    double spot_xy_m[2])
{
    double angle_rad = hand == TP_RIGHT ? 0.2 : -0.2;
    double r_m = tp_location_radius(location) * head_radius_m;
    spot_xy_m[0] = r_m * cos(angle_rad);
    spot_xy_m[1] = r_m * sin(angle_rad);
}
