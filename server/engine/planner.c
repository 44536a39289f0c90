/* planner.c — from strokes to joint targets (the paper's section 3.2: the
 * gesture score "derived into angular motion trajectories at the articulation
 * level", the input of the controller of section 3.3).
 *
 * In: strokes (a right-hand unit of the gesture database, the hand, the
 * impact time, lead, tempo, dynamic and aimed radius). Out: per hand and per
 * instant, the target angle and desired velocity of each joint DOF.
 *
 * Each stroke k is a re-timed, re-sized copy of its unit, in phases found on
 * the unit itself (its tip height on the captured performer's skeleton):
 *   preparation  the start to the top of the preparation (the last highest
 *                point before the ball meets the head)
 *   downstroke   the top to the contact (the ball touching the head)
 *   strike       contact, the impact frame (the lowest point) and the
 *                rebound back to the head
 *   lift         the rebound up to the top of the lift after it (the first
 *                highest point; the unit's end when it rises to the end)
 *   return       the lift to the unit's end.
 * The strike and the lift are played as captured in space and sped up or
 * slowed down in time by V / V0, the stroke's striking speed (stroke_model.h,
 * by variation and dynamic) over the unit's own: the stick meets the head at
 * the dynamic's speed whatever the tempo, with the unit's aim below the head
 * and its rebound. The downstroke is scaled about the contact pose by s, the
 * preparation-height ratio of the stroke model (dynamic and tempo), and
 * played s times as long as the strike's pace would: its shape is kept and
 * its speed at the head is V (the scale changes at the contact, where the
 * pose is the pivot itself, so angles and velocities stay continuous). The
 * preparation, scaled alike, and the return, scaled about the top of the
 * lift (where the tip is at rest), follow the tempo: unit time runs at the
 * tempo over the unit's. A stroke close after the previous one of its hand
 * has its preparation played faster, and its downstroke lowered when it
 * would not fit after the previous rebound; never its striking speed
 * raised, and never lower than its speed needs (stroke_model.h). Plan time
 * t maps to unit time u by t = P_k + integral of warp(u) du from the impact
 * frame, P_k = impact_s - lead_s, warp (plan seconds per unit second)
 * constant in each phase and ramping linearly where the preparation turns
 * into the downstroke and the lift into the return.
 *
 * A joint offset solved by inverse kinematics at the impact frame (faded in
 * and out) puts the tip on the aimed point. A louder or slower stroke than
 * the captured one can scale the excursion past a joint's limit: each angle
 * is saturated smoothly (C1, a tanh knee) in a band below the limit, which
 * the stroke never crosses; the band starts above the angles of the strike
 * itself, so the impact pose and the striking speed are kept and only the
 * top of the preparation is flattened. Units are interpolated by C1 cubic
 * Hermite splines, so angles and velocities are continuous; consecutive
 * strokes of a hand are cross-faded with a C1 weight over a window between
 * their impacts, and the hand rests in its ready pose before the first and
 * after the last.
 */
#include "planner.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "drum_set.h"
#include "stroke_model.h"

/* Bounds of the preparation's time warp (plan seconds per unit second). */
#define WARP_MIN 0.3
#define WARP_MAX 3.0
/* Bounds of the preparation scale (excursion from the strike's poses). */
#define SCALE_MIN 0.15
#define SCALE_MAX 3.0
/* The next stroke's preparation may fill at most this share of the time
 * since the previous impact of the same hand (preparation is shortened,
 * never the onset moved). */
#define PREPARATION_SHARE_OF_GAP 1.0
/* The warp ramps from one phase's to the next over this share of the
 * shorter of the two phases either side of the turn. */
#define WARP_RAMP_SHARE 0.3
/* Cross-fades keep clear of both impacts by this share of their gap, and
 * last at least MIN_BLEND_SHARE of it. */
#define IMPACT_GUARD_SHARE 0.08
#define MIN_BLEND_SHARE 0.3
/* From and back to the ready pose before the first and after the last
 * stroke of a hand, s. */
#define READY_BLEND_S 0.3
#define MIN_READY_BLEND_S 0.05
/* Aimed point: on the player's side, this angle off the x axis per hand
 * (right +, left -), rad. */
#define AIM_ANGLE_RAD 0.2
#define AIM_IK_ITERATIONS 60
/* The torso's fastest turn between two strokes: the peak rate of its
 * minimum-jerk turn, rad/s, and its peak angular acceleration, rad/s^2
 * (about 570 deg/s and 5700 deg/s^2: estimates, a quick twist of the
 * trunk, about half the upper trunk's peak axial rotation in pitching,
 * 1100-1200 deg/s: Fleisig et al. 1999, "Kinematic and kinetic comparison
 * of baseball pitching among various levels of development", J. Biomech.
 * 32). A minimum-jerk turn of D rad in T s peaks at 1.875 D / T in rate and
 * at 5.774 D / T^2 in acceleration. */
#define TORSO_TURN_PEAK_RPS 10.0
#define TORSO_TURN_PEAK_RPS2 100.0
#define MIN_JERK_PEAK_FACTOR 1.875
#define MIN_JERK_ACCELERATION_FACTOR 5.774
/* Each hand's natural spot: as far from the turning axis as the paper's
 * drum's beating spot, straight in front of its shoulder (this fraction of
 * the shoulder's distance from the middle, sideways; an estimate of how far
 * the arm reaches sideways from the unit's stroke with small offsets: about
 * 21 deg from straight ahead for a 1.78 m player). */
#define HAND_SHARE_OF_SHOULDER 1.0
#define BEATING_SPOT_R 0.667
/* A drum this close to straight ahead is the drum in front. */
#define FRONT_YAW_RAD 1e-9
/* The saturation band below each joint limit, rad: 10 deg, narrowed (down to
 * 1 deg) where the strike itself comes closer to the limit. */
#define LIMIT_BAND_RAD (10.0 * M_PI / 180.0)
#define LIMIT_BAND_MIN_RAD (1.0 * M_PI / 180.0)
/* The knots of a stroke's time map: the start, the two ends of each ramp,
 * the contact twice (the warp changes there), the end. */
#define TIME_KNOTS 8

/* What the planner needs of a unit, found once from its frames (unit
 * seconds from its first frame; heights on the captured performer). */
struct unit_profile {
    int ready;                    /* 1 once found */
    double top_u_s;               /* the top of the preparation */
    double contact_u_s;           /* the ball first meets the head */
    double impact_u_s;            /* the impact frame */
    double rebound_u_s;           /* the ball back at the head after it */
    double lift_u_s;              /* the top of the lift after the rebound */
    double end_u_s;               /* the last frame */
    double contact_q[TP_ARM_DOF]; /* the poses at contact, rebound and lift */
    double rebound_q[TP_ARM_DOF];
    double lift_q[TP_ARM_DOF];
    double speed_mps;    /* the tip's speed into the head at contact,
                                       m per unit second */
    double top_height_m; /* the ball's height at the top */
    double limit_scale;  /* the largest scale that keeps the downstroke
                                       out of the joints' saturation bands */
    int quick_lift;      /* a roll stroke: lifts off the head at its captured
                            pace whatever the dynamic (lift_warp) */
};

/* Plan time of unit time u: t_s[k] at u_s[k], warp linear in u between knots. */
struct time_map {
    double u_s[TIME_KNOTS], t_s[TIME_KNOTS], warp[TIME_KNOTS];
};

struct planned_stroke {
    struct tp_stroke stroke;
    struct unit_profile profile;
    double plan_impact_s;    /* P: when the unit's impact frame is played */
    double warp_preparation; /* plan s per unit s: preparation and return */
    double warp_strike;      /* ... in the strike: V0 / V */
    double scale;            /* preparation scale s about the strike's poses */
    struct time_map map;
    double start_s, end_s;       /* the warped unit's first and last frame */
    double from_s, until_s;      /* when it is played from and until: start_s
                                    and end_s, or for a from_top stroke the top
                                    of its preparation and of its lift */
    double offset_q[TP_ARM_DOF]; /* location correction at impact (right arm) */
    double limit_min_rad[TP_ARM_DOF], limit_max_rad[TP_ARM_DOF]; /* joint limits */
    double knee_min_rad[TP_ARM_DOF], knee_max_rad[TP_ARM_DOF];   /* saturation starts */
    double blend_from_s, blend_to_s; /* cross-fade towards what follows */
    int via_ready;                   /* the next stroke starts after the cross-fade to ready */
    double yaw_rad;                  /* the torso's yaw from its downstroke to its rebound */
    int stop_drum;                   /* in a double stop, the other hand's drum; else -1 */
    /* the arm's turn about its shoulder at impact (right arm's convention):
     * on a set, its reach to the drum's spot */
    double swing_rad;
    /* aimed by the location offset alone (the ready stance, which no drum
     * of a set is known for) */
    int unswung;
};

struct stroke_list {
    struct planned_stroke *items;
    int count, capacity;
};

struct tp_planner {
    const struct tp_gesture_db *db;
    int performer;
    enum tp_grip grip;
    double head_radius_m;
    struct tp_skeleton skeleton;
    double ready_q[TP_HAND_COUNT][TP_ARM_DOF];
    double rest_q[TP_HAND_COUNT][TP_ARM_DOF]; /* the ready pose or the stance's,
                                                 right arm's convention */
    struct unit_profile *profiles;            /* by unit of the database, found on demand */
    struct stroke_list hand[TP_HAND_COUNT];
    /* The drums aimed at: centre in the world's head plane, head radius, and
     * the torso's yaw that faces it (its shoulders' midpoint towards it). */
    struct aim_drum {
        double centre_m[2], radius_m, yaw_rad;
    } drums[TP_DRUM_SET_MAX];
    int drum_count;
    double seat_m[2]; /* the torso's vertical axis in the head plane */
    int turns;        /* 1 when a planned stroke's yaw is not facing front */
    /* the yaw of each hand's natural spot, seen from the axis (right -,
     * left +): the hand's share of a turn */
    double share_rad[TP_HAND_COUNT];
    double needed_peak_rps; /* the fastest turn the plan's strokes ask for */
};

/* ---- interpolation of a unit ------------------------------------------- */

/* Cubic Hermite (Catmull-Rom) of the unit's angles at unit time u_s: angles
 * and their derivative per unit second. The tangent is zero at both ends
 * (the unit starts and ends at rest) and at the impact frame, the lowest
 * point of the stroke where the stick stops and turns (stroke_model.h), so
 * that the interpolated stroke turns exactly there. */
static void unit_eval(const struct tp_gesture_unit *unit, double u_s, double q[TP_ARM_DOF],
                      double dq[TP_ARM_DOF])
{
    int last = unit->frame_count - 1;
    double f = u_s * unit->frame_rate_hz;
    if (last <= 0 || f <= 0 || f >= last) {
        int frame = last <= 0 || f <= 0 ? 0 : last;
        memcpy(q, unit->angles_rad + frame * TP_ARM_DOF, sizeof(double) * TP_ARM_DOF);
        memset(dq, 0, sizeof(double) * TP_ARM_DOF);
        return;
    }
    int i = (int)f, turn = unit->impact_frame;
    double x = f - i, x2 = x * x, x3 = x2 * x;
    double h00 = 2 * x3 - 3 * x2 + 1, h10 = x3 - 2 * x2 + x;
    double h01 = -2 * x3 + 3 * x2, h11 = x3 - x2;
    double d00 = 6 * x2 - 6 * x, d10 = 3 * x2 - 4 * x + 1;
    double d01 = -6 * x2 + 6 * x, d11 = 3 * x2 - 2 * x;
    const double *a = unit->angles_rad;
    for (int j = 0; j < TP_ARM_DOF; j++) {
        double p1 = a[i * TP_ARM_DOF + j], p2 = a[(i + 1) * TP_ARM_DOF + j];
        double m1 = i == 0 || i == turn ? 0 : 0.5 * (p2 - a[(i - 1) * TP_ARM_DOF + j]);
        double m2 =
            i + 1 == last || i + 1 == turn ? 0 : 0.5 * (a[(i + 2) * TP_ARM_DOF + j] - p1);
        q[j] = h00 * p1 + h10 * m1 + h01 * p2 + h11 * m2;
        dq[j] = (d00 * p1 + d10 * m1 + d01 * p2 + d11 * m2) * unit->frame_rate_hz;
    }
}

/* C1 step from 0 at x = 0 to 1 at x = 1, and its slope. */
static double smooth_step(double x, double *slope)
{
    if (x <= 0 || x >= 1) {
        *slope = 0;
        return x <= 0 ? 0 : 1;
    }
    *slope = 6 * x * (1 - x);
    return x * x * (3 - 2 * x);
}

static double clamp(double x, double lo, double hi)
{
    return x < lo ? lo : x > hi ? hi : x;
}

/* ---- a unit's phases ----------------------------------------------------- */

/* The height of the bottom of the felt ball above the head at unit time u_s
 * (interpolated), and the pose there. */
static double ball_height_m(const struct tp_skeleton *sk, const struct tp_gesture_unit *unit,
                            double u_s, double q[TP_ARM_DOF])
{
    double dq[TP_ARM_DOF];
    struct tp_arm_pose pose;
    unit_eval(unit, u_s, q, dq);
    tp_arm_fk(sk, TP_RIGHT, q, &pose);
    return pose.tip_m[2] - TP_MALLET_RADIUS_M;
}

/* Where the ball's height crosses the head between unit times a_s and b_s
 * (one above, one at or below it), by bisection; q gets the pose there. */
static double head_crossing_s(const struct tp_skeleton *sk, const struct tp_gesture_unit *unit,
                              double a_s, double b_s, double q[TP_ARM_DOF])
{
    double above_s = a_s, below_s = b_s;
    if (ball_height_m(sk, unit, a_s, q) <= 0) {
        above_s = b_s;
        below_s = a_s;
    }
    for (int i = 0; i < 40; i++) {
        double middle_s = 0.5 * (above_s + below_s);
        if (ball_height_m(sk, unit, middle_s, q) > 0)
            above_s = middle_s;
        else
            below_s = middle_s;
    }
    ball_height_m(sk, unit, below_s, q);
    return below_s;
}

/* The contact before the impact frame and the rebound after it: the frames
 * around the head's crossings, refined; the impact frame itself when the
 * unit never rises above the head on that side. */
static void find_strike(const struct tp_skeleton *sk, const struct tp_gesture_unit *unit,
                        struct unit_profile *p)
{
    const double frame_s = 1.0 / unit->frame_rate_hz;
    double q[TP_ARM_DOF];
    int impact = unit->impact_frame, f;
    p->contact_u_s = p->rebound_u_s = p->impact_u_s;
    ball_height_m(sk, unit, p->impact_u_s, p->contact_q);
    memcpy(p->rebound_q, p->contact_q, sizeof q);
    for (f = impact; f > 0 && ball_height_m(sk, unit, (f - 1) * frame_s, q) <= 0; f--)
        ;
    if (f > 0 && f < impact + 1 && ball_height_m(sk, unit, f * frame_s, q) <= 0)
        p->contact_u_s =
            head_crossing_s(sk, unit, (f - 1) * frame_s, f * frame_s, p->contact_q);
    for (f = impact;
         f < unit->frame_count - 1 && ball_height_m(sk, unit, (f + 1) * frame_s, q) <= 0; f++)
        ;
    if (f < unit->frame_count - 1 && ball_height_m(sk, unit, f * frame_s, q) <= 0)
        p->rebound_u_s =
            head_crossing_s(sk, unit, f * frame_s, (f + 1) * frame_s, p->rebound_q);
}

/* The tip's downward speed as the ball meets the head (unit seconds): at
 * the contact, or over the frame before the impact when the unit meets the
 * head only there (where it turns with zero velocity). */
static double contact_speed_mps(const struct tp_skeleton *sk,
                                const struct tp_gesture_unit *unit,
                                const struct unit_profile *p)
{
    double q[TP_ARM_DOF], frame_s = 1.0 / unit->frame_rate_hz, speed;
    if (p->contact_u_s < p->impact_u_s - 0.1 * frame_s) {
        double delta_s = 0.1 * frame_s;
        speed = (ball_height_m(sk, unit, p->contact_u_s - delta_s, q) -
                 ball_height_m(sk, unit, p->contact_u_s + delta_s, q)) /
                (2 * delta_s);
    } else {
        speed = (ball_height_m(sk, unit, p->impact_u_s - frame_s, q) -
                 ball_height_m(sk, unit, p->impact_u_s, q)) /
                frame_s;
    }
    return speed > 1e-3 ? speed : 1e-3;
}

/* The top of the preparation (the last frame within 0.1 mm of the highest
 * before the contact) and the top of the lift (the first frame after the
 * rebound from which the ball goes down again; the end when it never does). */
static void find_tops(const struct tp_skeleton *sk, const struct tp_gesture_unit *unit,
                      struct unit_profile *p)
{
    const double frame_s = 1.0 / unit->frame_rate_hz;
    double q[TP_ARM_DOF], highest = -INFINITY;
    int contact_frame = (int)floor(p->contact_u_s / frame_s), top = 0;
    for (int f = 0; f <= contact_frame; f++) {
        double h = ball_height_m(sk, unit, f * frame_s, q);
        if (h > highest - 1e-4) {
            top = f;
            highest = fmax(highest, h);
        }
    }
    p->top_u_s = top * frame_s;
    p->top_height_m = fmax(highest, 1e-3);
    int f = (int)ceil(p->rebound_u_s / frame_s), last = unit->frame_count - 1;
    for (; f < last; f++)
        if (ball_height_m(sk, unit, (f + 1) * frame_s, q) <
            ball_height_m(sk, unit, f * frame_s, q) - 1e-5)
            break;
    p->lift_u_s = fmin(f * frame_s, p->end_u_s);
    ball_height_m(sk, unit, p->lift_u_s, p->lift_q);
}

/* The skeleton of the performer a unit of db was captured from. */
static void captured_skeleton(const struct tp_gesture_db *db,
                              const struct tp_gesture_unit *unit, struct tp_skeleton *sk)
{
    const struct tp_performer *who = &db->performers[unit->performer];
    tp_skeleton_build(sk, who->height_m, who->mass_kg, unit->grip);
}

/* The largest scale about the contact pose that keeps every frame of the
 * downstroke LIMIT_BAND_RAD inside the joint limits of sk (at least 1: the
 * unit as captured). */
static double downstroke_limit_scale(const struct tp_skeleton *sk,
                                     const struct tp_gesture_unit *unit,
                                     const struct unit_profile *p)
{
    double largest = SCALE_MAX;
    int first = (int)floor(p->top_u_s * unit->frame_rate_hz);
    int last = (int)floor(p->contact_u_s * unit->frame_rate_hz);
    for (int f = first; f <= last && f < unit->frame_count; f++)
        for (int j = 0; j < TP_ARM_DOF; j++) {
            double excursion = unit->angles_rad[f * TP_ARM_DOF + j] - p->contact_q[j];
            double room = excursion > 0 ? sk->dof_max[j] - LIMIT_BAND_RAD - p->contact_q[j]
                                        : sk->dof_min[j] + LIMIT_BAND_RAD - p->contact_q[j];
            if (fabs(excursion) > 1e-6)
                largest = fmin(largest, room / excursion);
        }
    return fmax(largest, 1.0);
}

/* The profile of a unit of db played by the skeleton playing (NULL: by the
 * performer it was captured from, in its grip). */
static void profile_unit(const struct tp_gesture_db *db, const struct tp_skeleton *playing,
                         const struct tp_gesture_unit *unit, struct unit_profile *p)
{
    struct tp_skeleton sk;
    captured_skeleton(db, unit, &sk);
    memset(p, 0, sizeof *p);
    p->impact_u_s = unit->impact_frame / unit->frame_rate_hz;
    p->end_u_s = (unit->frame_count - 1) / unit->frame_rate_hz;
    find_strike(&sk, unit, p);
    p->speed_mps = contact_speed_mps(&sk, unit, p);
    find_tops(&sk, unit, p);
    p->limit_scale = downstroke_limit_scale(playing ? playing : &sk, unit, p);
    p->quick_lift = unit->variation == TP_ROLL;
    p->ready = 1;
}

/* The planner's kept profile of a unit of its database, or NULL. */
static struct unit_profile *kept_profile(const struct tp_planner *planner,
                                         const struct tp_gesture_unit *unit)
{
    const struct tp_gesture_db *db = planner->db;
    if (!planner->profiles || unit < db->units || unit >= db->units + db->unit_count)
        return NULL;
    return &planner->profiles[unit - db->units];
}

/* The unit's profile: the kept one when it was found (units of the
 * planner's performer and grip are found when it is made), else found into
 * *scratch, and kept when keep is set. */
static const struct unit_profile *unit_profile_of(const struct tp_planner *planner,
                                                  const struct tp_gesture_unit *unit, int keep,
                                                  struct unit_profile *scratch)
{
    struct unit_profile *kept = kept_profile(planner, unit);
    if (kept && kept->ready)
        return kept;
    profile_unit(planner->db, &planner->skeleton, unit, keep && kept ? kept : scratch);
    return keep && kept ? kept : scratch;
}

/* ---- the time map ------------------------------------------------------ */

/* The warp of the lift after the strike: the strike's (a softer stroke
 * strikes and lifts more slowly, in proportion to its speed), but never
 * slower than as captured for a roll stroke, which must leave the head at
 * once: a slow lift at pp lets the stick fall back on the head about 25 ms
 * after the stroke, before the other hand's. The stick meets the head at the
 * downstroke's pace either way. */
static double lift_warp(const struct unit_profile *p, double strike)
{
    return p->quick_lift ? fmin(strike, 1.0) : strike;
}

/* ... and from the contact to the lowest point: a roll stroke's no slower
 * than twice as captured, which at pp (2.7 times) presses the stick on
 * the head for less long and lets it go sooner. */
static double contact_warp(const struct unit_profile *p, double strike)
{
    return p->quick_lift ? fmin(strike, 2.0) : strike;
}

/* The knots of a stroke's map from its profile and warps (t from 0 at the
 * unit's start): the preparation, the downstroke, the strike and lift, the
 * return. */
static void time_map_make(struct time_map *m, const struct unit_profile *p, double preparation,
                          double down, double strike)
{
    double top_ramp = WARP_RAMP_SHARE * fmin(p->top_u_s, p->contact_u_s - p->top_u_s);
    double lift_ramp =
        WARP_RAMP_SHARE * fmin(p->lift_u_s - p->rebound_u_s, p->end_u_s - p->lift_u_s);
    const double u[TIME_KNOTS] = {0.0,
                                  p->top_u_s - top_ramp,
                                  p->top_u_s + top_ramp,
                                  p->contact_u_s,
                                  p->contact_u_s,
                                  p->lift_u_s - lift_ramp,
                                  p->lift_u_s + lift_ramp,
                                  p->end_u_s};
    const double w[TIME_KNOTS] = {
        preparation,          preparation, down,       down, contact_warp(p, strike),
        lift_warp(p, strike), preparation, preparation};
    m->u_s[0] = u[0];
    m->t_s[0] = 0.0;
    m->warp[0] = w[0];
    for (int k = 1; k < TIME_KNOTS; k++) {
        m->u_s[k] = fmax(u[k], m->u_s[k - 1]);
        m->warp[k] = w[k];
        m->t_s[k] = m->t_s[k - 1] + 0.5 * (w[k - 1] + w[k]) * (m->u_s[k] - m->u_s[k - 1]);
    }
}

/* The plan time of unit time u_s on the map. */
static double time_map_t(const struct time_map *m, double u_s)
{
    for (int k = 1; k < TIME_KNOTS; k++)
        if (u_s <= m->u_s[k] || k == TIME_KNOTS - 1) {
            double span = m->u_s[k] - m->u_s[k - 1], x = clamp(u_s - m->u_s[k - 1], 0, span);
            double slope = span > 0 ? (m->warp[k] - m->warp[k - 1]) / span : 0.0;
            return m->t_s[k - 1] + m->warp[k - 1] * x + 0.5 * slope * x * x;
        }
    return m->t_s[TIME_KNOTS - 1];
}

/* The unit time of plan time t_s on the map, and its rate du/dt (0 outside
 * the unit). */
static double time_map_u(const struct time_map *m, double t_s, double *rate)
{
    *rate = 0.0;
    if (t_s <= m->t_s[0])
        return m->u_s[0];
    for (int k = 1; k < TIME_KNOTS; k++) {
        if (t_s > m->t_s[k])
            continue;
        double span = m->u_s[k] - m->u_s[k - 1];
        if (!(span > 0))
            continue;
        double slope = (m->warp[k] - m->warp[k - 1]) / span, w0 = m->warp[k - 1];
        double dt = t_s - m->t_s[k - 1];
        /* dt = w0 x + slope x^2 / 2, solved for x in its stable form */
        double x = 2 * dt / (w0 + sqrt(fmax(w0 * w0 + 2 * slope * dt, 0.0)));
        x = clamp(x, 0.0, span);
        *rate = 1.0 / (w0 + slope * x);
        return m->u_s[k - 1] + x;
    }
    return m->u_s[TIME_KNOTS - 1];
}

/* ---- one stroke -------------------------------------------------------- */

/* How much of the location offset is applied at t_s, and its rate (1/s):
 * 0 at the ends of the warped unit, 1 at its impact, flat there. */
static double offset_weight(const struct planned_stroke *ps, double t_s, double *rate)
{
    if (ps->stroke.from_top && t_s <= ps->plan_impact_s) {
        *rate = 0;
        return 1;
    }
    double from = t_s <= ps->plan_impact_s ? ps->start_s : ps->end_s;
    double span = ps->plan_impact_s - from;
    if (fabs(span) < 1e-9) {
        *rate = 0;
        return 1;
    }
    double slope, w = smooth_step((t_s - from) / span, &slope);
    *rate = slope / span;
    return w;
}

/* Angle x (rad) past the knee saturated towards the limit, which it never
 * reaches: x itself up to the knee, then knee + band tanh((x - knee) / band),
 * with slope 1 at the knee (C1). *slope gets d(result)/dx. */
static double saturate(double x, double knee, double limit, double *slope)
{
    double band = limit - knee;
    if (!(band > 0) || x <= knee) {
        *slope = 1;
        return x;
    }
    double t = tanh((x - knee) / band);
    *slope = 1 - t * t;
    return knee + band * t;
}

/* The excursion's scale and pivot at unit time u_s: the strike and lift as
 * captured, the rest scaled about the contact (before it) or the top of the
 * lift (after it). */
static double scale_at(const struct planned_stroke *ps, double u_s, const double **pivot)
{
    const struct unit_profile *p = &ps->profile;
    *pivot = u_s < p->contact_u_s ? p->contact_q : p->lift_q;
    return u_s >= p->contact_u_s && u_s <= p->lift_u_s ? 1.0 : ps->scale;
}

/* The targets of one planned stroke at t_s, in the right arm's convention,
 * the angles before its swing (tp_planner_sample swings them). */
static void stroke_eval(const struct planned_stroke *ps, double t_s, struct tp_arm_target *out)
{
    double q[TP_ARM_DOF], dq[TP_ARM_DOF], u_rate;
    double u = time_map_u(&ps->map, fmax(t_s, ps->from_s) - ps->start_s, &u_rate);
    unit_eval(ps->stroke.unit, u, q, dq);
    if (t_s < ps->from_s) /* held at the top of a from_top stroke */
        u_rate = 0;
    const double *pivot;
    double scale = scale_at(ps, u, &pivot);
    double rate, w = offset_weight(ps, t_s, &rate);
    out->striking = u >= ps->profile.contact_u_s && u <= ps->profile.impact_u_s;
    out->rolling =
        ps->profile.quick_lift && u >= ps->profile.contact_u_s && u <= ps->profile.lift_u_s;
    out->swing_rad = w * ps->swing_rad;
    out->swing_rps = rate * ps->swing_rad;
    for (int j = 0; j < TP_ARM_DOF; j++) {
        double angle = pivot[j] + scale * (q[j] - pivot[j]) + w * ps->offset_q[j];
        double velocity = scale * dq[j] * u_rate + rate * ps->offset_q[j];
        double slope_max, slope_min;
        angle = saturate(angle, ps->knee_max_rad[j], ps->limit_max_rad[j], &slope_max);
        angle = -saturate(-angle, -ps->knee_min_rad[j], -ps->limit_min_rad[j], &slope_min);
        out->angle_rad[j] = angle;
        out->velocity_rps[j] = slope_max * slope_min * velocity;
    }
}

/* ---- planning a stroke -------------------------------------------------- */

/* Warp of a unit's preparation at a tempo, before any shortening. */
static double tempo_warp(const struct tp_gesture_unit *unit, double tempo_bpm)
{
    if (!(tempo_bpm > 0) || !(unit->tempo_bpm > 0))
        return 1.0;
    return clamp(unit->tempo_bpm / tempo_bpm, WARP_MIN, WARP_MAX);
}

static double tip_height_m(const struct tp_skeleton *sk, const double q[TP_ARM_DOF])
{
    struct tp_arm_pose pose;
    tp_arm_fk(sk, TP_RIGHT, q, &pose);
    return pose.tip_m[2];
}

/* The drum a stroke names (0-based place; the first when out of the set). */
static const struct aim_drum *aimed_drum(const struct tp_planner *planner, int drum)
{
    return &planner->drums[drum >= 0 && drum < planner->drum_count ? drum : 0];
}

/* A drum's centre in the frame of the torso turned by yaw_rad about the
 * seat (the arms' frame, body.h). */
static void drum_in_torso(const struct tp_planner *planner, const struct aim_drum *drum,
                          double yaw_rad, double out[2])
{
    out[0] = drum->centre_m[0];
    out[1] = drum->centre_m[1];
    tp_turn_about_axis(planner->seat_m, -yaw_rad, out);
}

/* The turn about the shoulder's vertical axis that brings the tip of the
 * right arm's pose q in line with target (x, y), rad. */
static double swing_to_rad(const struct tp_skeleton *sk, const double q[TP_ARM_DOF],
                           const double target[2])
{
    struct tp_arm_pose pose;
    tp_arm_fk(sk, TP_RIGHT, q, &pose);
    const double *s = pose.shoulder_m;
    double turn = atan2(target[1] - s[1], target[0] - s[0]) -
                  atan2(pose.tip_m[1] - s[1], pose.tip_m[0] - s[0]);
    return remainder(turn, 2.0 * M_PI);
}

/* The joint offset that moves the tip of the impact pose onto the aimed
 * point (at the height it strikes at on the captured performer's skeleton),
 * for the right arm; the left plays its mirror image. */
static void solve_location_offset(const struct tp_planner *planner, struct planned_stroke *ps)
{
    /* Aiming is done by the shoulder and the elbow, with a little wrist:
     * the joints that carry the stroke itself are left to the unit. */
    static const double mobility[TP_ARM_DOF] = {1.0, 1.0, 0.0, 1.0, 0.0, 0.3, 0.3, 0.0, 0.0};
    const struct tp_gesture_unit *unit = ps->stroke.unit;
    const double *impact = unit->angles_rad + unit->impact_frame * TP_ARM_DOF;
    double q[TP_ARM_DOF];
    struct tp_skeleton sk;
    captured_skeleton(planner->db, unit, &sk);
    const struct aim_drum *drum = aimed_drum(planner, ps->stroke.drum);
    double centre[2];
    drum_in_torso(planner, drum, ps->yaw_rad, centre);
    if (ps->stroke.hand == TP_LEFT)
        centre[1] = -centre[1]; /* the left arm plays the right's mirror image */
    double r_m = ps->stroke.target_r * drum->radius_m;
    double target[3] = {centre[0] + r_m * cos(AIM_ANGLE_RAD),
                        centre[1] + r_m * sin(AIM_ANGLE_RAD), tip_height_m(&sk, impact)};
    /* off the drum in front, or from a turned torso, the arm turns about
     * its shoulder to face its drum's spot, and aims the rest in the turned
     * frame: the target turned back (the drum in front from a still torso is
     * played as the one drum) */
    ps->swing_rad = 0.0;
    if (!ps->unswung && (drum->yaw_rad != 0.0 || ps->yaw_rad != 0.0)) {
        ps->swing_rad = swing_to_rad(&planner->skeleton, impact, target);
        tp_turn_about_axis(planner->skeleton.shoulder_m[TP_RIGHT], -ps->swing_rad, target);
    }
    memcpy(q, impact, sizeof q);
    tp_arm_ik_tip(&planner->skeleton, TP_RIGHT, target, mobility, impact, 0.0, q,
                  AIM_IK_ITERATIONS);
    for (int j = 0; j < TP_ARM_DOF; j++)
        ps->offset_q[j] = q[j] - impact[j];
}

/* Where each joint's saturation starts: LIMIT_BAND_RAD inside its limits,
 * or just beyond the strike's own angles (the contact, impact and rebound
 * poses, with and without the location offset), keeping at least
 * LIMIT_BAND_MIN_RAD of band. */
static void plan_limits(const struct tp_planner *planner, struct planned_stroke *ps)
{
    const struct tp_gesture_unit *unit = ps->stroke.unit;
    const double *impact = unit->angles_rad + unit->impact_frame * TP_ARM_DOF;
    for (int j = 0; j < TP_ARM_DOF; j++) {
        double lo = planner->skeleton.dof_min[j], hi = planner->skeleton.dof_max[j];
        const double strike[4] = {ps->profile.contact_q[j], ps->profile.rebound_q[j], impact[j],
                                  impact[j] + ps->offset_q[j]};
        double strike_min = strike[0] + fmin(ps->offset_q[j], 0.0);
        double strike_max = strike[0] + fmax(ps->offset_q[j], 0.0);
        for (int k = 0; k < 4; k++) {
            strike_min = fmin(strike_min, strike[k]);
            strike_max = fmax(strike_max, strike[k]);
        }
        ps->limit_min_rad[j] = lo;
        ps->limit_max_rad[j] = hi;
        ps->knee_min_rad[j] =
            fmax(fmin(lo + LIMIT_BAND_RAD, strike_min), lo + LIMIT_BAND_MIN_RAD);
        ps->knee_max_rad[j] =
            fmin(fmax(hi - LIMIT_BAND_RAD, strike_max), hi - LIMIT_BAND_MIN_RAD);
    }
}

/* The time from a unit's first frame to its impact frame, plan s, for these
 * warps (the ramps are symmetric about their turns, so they add nothing). */
static double preparation_time_s(const struct unit_profile *p, double preparation, double scale,
                                 double strike)
{
    return preparation * p->top_u_s + scale * strike * (p->contact_u_s - p->top_u_s) +
           strike * (p->impact_u_s - p->contact_u_s);
}

/* The room a stroke has after the previous impact of its hand: fit_s for
 * its whole preparation (a preparation that does not fit is played faster,
 * and cross-faded with the end of the previous stroke), down_s for its
 * downstroke and strike (a downstroke that does not fit is lowered);
 * INFINITY for the first stroke of a hand. */
struct stroke_room {
    double fit_s, down_s;
};

/* The striking speed and the preparation height a stroke asks for (its
 * variation, dynamic, a hairpin's step, speed trim and tempo), m/s and m. */
static double stroke_speed_mps(const struct tp_stroke *stroke)
{
    return (1.0 + stroke->speed_trim) *
           tp_stroke_striking_speed_step_mps(stroke->unit->variation, stroke->dynamic,
                                             stroke->dynamic_step);
}

static double stroke_preparation_m(const struct tp_stroke *stroke)
{
    const struct tp_gesture_unit *unit = stroke->unit;
    return tp_stroke_preparation_height_step_m(unit->grip, unit->variation, stroke->dynamic,
                                               stroke->dynamic_step, stroke->tempo_bpm);
}

/* The warp of a stroke's strike (from the contact on): the one that brings
 * the unit's tip into the head at the stroke's striking speed. */
static double strike_warp(const struct tp_stroke *stroke, const struct unit_profile *p)
{
    return p->speed_mps / stroke_speed_mps(stroke);
}

/* The lowest preparation scale of a stroke of unit profile p that still
 * reaches its dynamic's striking speed (tp_stroke_min_preparation_m), within
 * the joints' room. */
static double lowest_scale(const struct tp_stroke *stroke, const struct unit_profile *p)
{
    double speed_mps = stroke_speed_mps(stroke);
    double highest = fmin(p->limit_scale, SCALE_MAX);
    return clamp(tp_stroke_min_preparation_m(speed_mps) / p->top_height_m, SCALE_MIN, highest);
}

/* The warps and scale of a stroke of unit profile p at its own tempo and
 * dynamic, within the room it has. The scale keeps the downstroke out of the
 * joints' saturation (limit_scale) and, as far as that allows, high enough
 * for the striking speed (tp_stroke_min_preparation_m). */
static void stroke_warps(const struct tp_stroke *stroke, const struct unit_profile *p,
                         const struct stroke_room *room, double *preparation, double *scale,
                         double *strike)
{
    const struct tp_gesture_unit *unit = stroke->unit;
    double captured_bpm = unit->tempo_bpm > 0 ? unit->tempo_bpm : stroke->tempo_bpm;
    double reference =
        tp_stroke_preparation_height_m(unit->grip, unit->variation, TP_MF, captured_bpm);
    double wanted = stroke_preparation_m(stroke);
    double highest = fmin(p->limit_scale, SCALE_MAX);
    double lowest = lowest_scale(stroke, p);
    *strike = strike_warp(stroke, p);
    *scale = reference > 0 ? clamp(wanted / reference, lowest, highest) : 1.0;
    *preparation = tempo_warp(unit, stroke->tempo_bpm);
    double down_u_s = *strike * (p->contact_u_s - p->top_u_s);
    double strike_s = *strike * (p->impact_u_s - p->contact_u_s);
    if (*scale * down_u_s + strike_s > room->down_s && down_u_s > 0)
        *scale = clamp((room->down_s - strike_s) / down_u_s, lowest, *scale);
    if (preparation_time_s(p, *preparation, *scale, *strike) > room->fit_s && p->top_u_s > 0)
        *preparation = clamp((room->fit_s - *scale * down_u_s - strike_s) / p->top_u_s,
                             WARP_MIN, *preparation);
}

/* Plan seconds from a stroke's impact to its rebound, and from the top of
 * its preparation to its impact. */
static double after_impact_s(const struct planned_stroke *ps)
{
    return time_map_t(&ps->map, ps->profile.rebound_u_s) -
           time_map_t(&ps->map, ps->profile.impact_u_s);
}

static double top_time_s(const struct planned_stroke *ps)
{
    return ps->start_s + time_map_t(&ps->map, ps->profile.top_u_s);
}

/* Sets warps, scale, extent and aim of stroke i from its predecessor: the
 * preparation within the gap between their impacts, the downstroke after
 * the predecessor's rebound and the shortest cross-fade. */
static void plan_timing(const struct tp_planner *planner, struct stroke_list *list, int i)
{
    struct planned_stroke *ps = &list->items[i];
    const struct unit_profile *p = &ps->profile;
    struct stroke_room room = {INFINITY, INFINITY};
    if (i > 0) {
        const struct planned_stroke *before = &list->items[i - 1];
        double gap_s = ps->plan_impact_s - before->plan_impact_s;
        room.fit_s = PREPARATION_SHARE_OF_GAP * gap_s;
        room.down_s = gap_s - after_impact_s(before) - MIN_BLEND_SHARE * gap_s;
    }
    double preparation, scale, strike;
    stroke_warps(&ps->stroke, p, &room, &preparation, &scale, &strike);
    ps->warp_preparation = preparation;
    ps->warp_strike = strike;
    ps->scale = scale;
    time_map_make(&ps->map, p, preparation, scale * strike, strike);
    ps->start_s = ps->plan_impact_s - time_map_t(&ps->map, p->impact_u_s);
    ps->end_s = ps->start_s + ps->map.t_s[TIME_KNOTS - 1];
    ps->from_s = ps->stroke.from_top ? top_time_s(ps) : ps->start_s;
    ps->until_s =
        ps->stroke.from_top ? ps->start_s + time_map_t(&ps->map, p->lift_u_s) : ps->end_s;
    solve_location_offset(planner, ps);
    plan_limits(planner, ps);
}

/* The cross-fade from stroke i to what follows it. To ready after its end
 * when it is the last stroke or the next one starts after it has ended (the
 * next one then fades in from ready during its preparation, ready_window);
 * else to the next stroke, after stroke i's rebound and before stroke
 * i + 1's downstroke (when they leave room for it; else clear of both
 * impacts by a share of their gap), over the overlap of the two and at least
 * MIN_BLEND_SHARE of the gap, from when stroke i + 1 starts if it can (a
 * stroke added now changes nothing before it starts). */
static void plan_blend(struct stroke_list *list, int i)
{
    struct planned_stroke *a = &list->items[i];
    a->via_ready = 1;
    a->blend_from_s = a->until_s;
    a->blend_to_s = a->until_s + READY_BLEND_S;
    if (i + 1 == list->count)
        return;
    const struct planned_stroke *b = &list->items[i + 1];
    if (b->from_s >= a->until_s + MIN_READY_BLEND_S) {
        a->blend_to_s = fmin(a->blend_to_s, b->from_s);
        return;
    }
    double gap_s = b->plan_impact_s - a->plan_impact_s, span_s = MIN_BLEND_SHARE * gap_s;
    double lo = a->plan_impact_s + fmax(IMPACT_GUARD_SHARE * gap_s, after_impact_s(a));
    double hi = fmin(b->plan_impact_s - IMPACT_GUARD_SHARE * gap_s, top_time_s(b));
    if (hi - lo < span_s) {
        lo = a->plan_impact_s + IMPACT_GUARD_SHARE * gap_s;
        hi = b->plan_impact_s - IMPACT_GUARD_SHARE * gap_s;
    }
    double earliest = fmax(lo, fmin(b->from_s, hi - span_s));
    double from = clamp(b->from_s, earliest, hi), to = clamp(a->until_s, from, hi);
    if (to - from < span_s) {
        to = fmin(from + span_s, hi);
        from = fmax(earliest, to - span_s);
    }
    a->blend_from_s = from;
    a->blend_to_s = to;
    a->via_ready = 0;
}

static int list_reserve(struct stroke_list *list)
{
    if (list->count < list->capacity)
        return 0;
    int capacity = list->capacity ? 2 * list->capacity : 32;
    struct planned_stroke *items = realloc(list->items, capacity * sizeof *items);
    if (!items)
        return -1;
    list->items = items;
    list->capacity = capacity;
    return 0;
}

/* Index of the first stroke whose planned impact is later than t_s. */
static int first_after(const struct stroke_list *list, double t_s)
{
    int lo = 0, hi = list->count;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (list->items[mid].plan_impact_s <= t_s)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

/* ---- the torso's turn ----------------------------------------------------
 *
 * The torso stands still at every impact (of either hand, in the order of
 * their impacts), at the yaw that stroke asks for, and turns from one
 * impact to the next by a minimum-jerk turn, so that a stroke lands from a
 * torso at rest while the other hand's stroke is still on its way. The yaw a
 * stroke asks for is its drum's (facing it) less its hand's share: the yaw
 * of the hand's natural spot, so that a hand on a drum on its side turns the
 * torso less (the right hand on a drum to the right stands the torso that
 * much short of facing it) and a hand on a drum across turns it more; never
 * past facing front, and not at all for the drum in front. A stroke gets
 * that yaw when the turn from the impact before fits in the time between at
 * TORSO_TURN_PEAK_RPS; else the torso turns only as far as it can towards
 * it, and the arm reaches the rest. A double stop on two drums faces the
 * torso between them (the mean of their yaws).
 *
 * On a set the arm reaches the rest by turning as a whole about the
 * vertical through its shoulder (swing_rad: tp_arm_swing), to the beating
 * spot's azimuth, and its location offset corrects the distance in the
 * turned frame (solve_location_offset). A turn about a vertical axis keeps
 * every point's height, so the stroke keeps its timing and its striking
 * speed; the body drives it in the turned frame (tp_body_set_swing), where
 * it meets the same inertias and gains as the stroke itself. A joint offset
 * alone would aim it too, but a large one changes the arm's posture and with
 * it the stroke's speed and force (a side drum's f 40 % louder at 120 bpm).
 * The arms' servos feel the turns: body.c reads their velocity forces in
 * the turning frame, with the planned angular accelerations. */

/* The time a turn of turn_rad needs, s. */
static double turn_time_s(double turn_rad)
{
    double d = fabs(turn_rad);
    return fmax(MIN_JERK_PEAK_FACTOR * d / TORSO_TURN_PEAK_RPS,
                sqrt(MIN_JERK_ACCELERATION_FACTOR * d / TORSO_TURN_PEAK_RPS2));
}

/* The largest turn the torso makes in window_s, rad. */
static double turn_reach_rad(double window_s)
{
    return fmin(TORSO_TURN_PEAK_RPS * window_s / MIN_JERK_PEAK_FACTOR,
                TORSO_TURN_PEAK_RPS2 * window_s * window_s / MIN_JERK_ACCELERATION_FACTOR);
}

/* The stroke of either hand with the next impact from the heads k[] of the
 * two lists (NULL when both are done); advances that head. */
static struct planned_stroke *next_in_time(struct tp_planner *planner, int k[TP_HAND_COUNT])
{
    struct stroke_list *l = &planner->hand[TP_LEFT], *r = &planner->hand[TP_RIGHT];
    int left = k[TP_LEFT] < l->count, right = k[TP_RIGHT] < r->count;
    if (!left && !right)
        return NULL;
    if (left &&
        (!right || l->items[k[TP_LEFT]].plan_impact_s <= r->items[k[TP_RIGHT]].plan_impact_s))
        return &l->items[k[TP_LEFT]++];
    return &r->items[k[TP_RIGHT]++];
}

/* The yaw a stroke asks for: its drum's, less its hand's share (the hand
 * reaches that far sideways, so the torso turns less); facing front for the
 * drum in front, and where the share would turn it past front. */
static double hand_yaw_rad(const struct tp_planner *planner, enum tp_hand hand, int drum)
{
    double facing = aimed_drum(planner, drum)->yaw_rad;
    double yaw = facing - planner->share_rad[hand];
    return yaw * facing > 0.0 ? yaw : 0.0;
}

/* The other hand on the same drum. */
static int partner_on_drum(const struct tp_turn_stroke *s, const struct tp_turn_stroke *other)
{
    return other && other->hand != s->hand && other->drum == s->drum;
}

double tp_planner_stroke_yaw_rad(const struct tp_planner *planner,
                                 const struct tp_turn_stroke *before,
                                 const struct tp_turn_stroke *s,
                                 const struct tp_turn_stroke *after)
{
    /* a double stop on two drums: facing between them, each arm turned
     * about its shoulder to its drum */
    if (s->stop_drum >= 0 && s->stop_drum != s->drum)
        return 0.5 * (aimed_drum(planner, s->drum)->yaw_rad +
                      aimed_drum(planner, s->stop_drum)->yaw_rad);
    /* both hands on one drum, one after the other (a roll, a double stop on
     * it): facing it, each hand on its side of the beating spot */
    if (s->roll || partner_on_drum(s, before) ||
        (s->scored && after && after->scored && partner_on_drum(s, after)))
        return aimed_drum(planner, s->drum)->yaw_rad;
    return hand_yaw_rad(planner, s->hand, s->drum);
}

static struct tp_turn_stroke turn_stroke(const struct planned_stroke *ps)
{
    const struct tp_gesture_unit *unit = ps->stroke.unit;
    return (struct tp_turn_stroke){ps->stroke.hand,
                                   ps->stroke.drum,
                                   ps->plan_impact_s,
                                   ps->stroke.note >= 0,
                                   unit && unit->variation == TP_ROLL,
                                   ps->stop_drum};
}

static double wanted_yaw_rad(const struct tp_planner *planner,
                             const struct planned_stroke *before,
                             const struct planned_stroke *ps,
                             const struct planned_stroke *after)
{
    struct tp_turn_stroke b, s = turn_stroke(ps), a;
    if (before)
        b = turn_stroke(before);
    if (after)
        a = turn_stroke(after);
    return tp_planner_stroke_yaw_rad(planner, before ? &b : NULL, &s, after ? &a : NULL);
}

/* The other hand's drum when ps and the stroke before or after it in time
 * are one score note's (a double stop), else -1. */
static int double_stop_drum(const struct planned_stroke *ps,
                            const struct planned_stroke *before,
                            const struct planned_stroke *after)
{
    const struct planned_stroke *other[2] = {before, after};
    for (int k = 0; k < 2; k++)
        if (other[k] && ps->stroke.note >= 0 && other[k]->stroke.note == ps->stroke.note &&
            other[k]->stroke.hand != ps->stroke.hand)
            return other[k]->stroke.drum;
    return -1;
}

/* Sets every stroke's yaw by the rule above, and pairs a double stop's two
 * strokes; re-aims the strokes whose yaw or pairing changed. */
static void plan_torso(struct tp_planner *planner)
{
    int k[TP_HAND_COUNT] = {0, 0};
    const struct planned_stroke *before = NULL;
    struct planned_stroke *ps = next_in_time(planner, k);
    planner->turns = 0;
    planner->needed_peak_rps = 0.0;
    while (ps) {
        struct planned_stroke *after = next_in_time(planner, k);
        int stop_drum = double_stop_drum(ps, before, after);
        int restop = stop_drum != ps->stop_drum;
        ps->stop_drum = stop_drum;
        double wanted = wanted_yaw_rad(planner, before, ps, after), yaw = wanted;
        if (before) {
            double window_s = ps->plan_impact_s - before->plan_impact_s;
            double reach = window_s > 0 ? turn_reach_rad(window_s) : 0.0;
            double turn = fabs(wanted - before->yaw_rad);
            if (turn > 0.0)
                planner->needed_peak_rps =
                    fmax(planner->needed_peak_rps,
                         window_s > 0 ? MIN_JERK_PEAK_FACTOR * turn / window_s : INFINITY);
            yaw = before->yaw_rad + clamp(wanted - before->yaw_rad, -reach, reach);
        }
        if (yaw != ps->yaw_rad || restop) {
            ps->yaw_rad = yaw;
            solve_location_offset(planner, ps);
            plan_limits(planner, ps);
        }
        planner->turns |= yaw != 0.0;
        before = ps;
        ps = after;
    }
}

/* The last stroke of either hand whose impact is at or before t_s, and the
 * first after it (NULL for none). */
static void strokes_around(const struct tp_planner *planner, double t_s,
                           const struct planned_stroke **last,
                           const struct planned_stroke **next)
{
    *last = *next = NULL;
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        const struct stroke_list *list = &planner->hand[h];
        int k = first_after(list, t_s);
        if (k > 0 && (!*last || list->items[k - 1].plan_impact_s > (*last)->plan_impact_s))
            *last = &list->items[k - 1];
        if (k < list->count &&
            (!*next || list->items[k].plan_impact_s < (*next)->plan_impact_s))
            *next = &list->items[k];
    }
}

void tp_planner_torso(const struct tp_planner *planner, double t_s, struct tp_torso_target *out)
{
    const struct planned_stroke *last, *next;
    strokes_around(planner, t_s, &last, &next);
    double from_yaw = last ? last->yaw_rad : 0.0, to_yaw = next ? next->yaw_rad : from_yaw;
    double to_s = next ? next->plan_impact_s : -INFINITY;
    double from_s = last ? last->plan_impact_s : to_s - turn_time_s(to_yaw - from_yaw);
    *out = (struct tp_torso_target){to_yaw, 0.0, 0.0};
    if (t_s >= to_s || to_yaw == from_yaw)
        return;
    out->yaw_rad = from_yaw;
    if (t_s <= from_s)
        return;
    double span = to_s - from_s, x = (t_s - from_s) / span, turn = to_yaw - from_yaw;
    double x2 = x * x, x3 = x2 * x;
    out->yaw_rad = from_yaw + turn * x3 * (10.0 - 15.0 * x + 6.0 * x2);
    out->rate_rps = turn * 30.0 * x2 * (1.0 - 2.0 * x + x2) / span;
    out->acceleration_rps2 = turn * 60.0 * x * (1.0 - 3.0 * x + 2.0 * x2) / (span * span);
}

int tp_planner_turns(const struct tp_planner *planner)
{
    return planner->turns;
}

double tp_planner_needed_turn_rps(const struct tp_planner *planner)
{
    return planner->needed_peak_rps;
}

double tp_planner_turn_time_s(double turn_rad)
{
    return turn_time_s(turn_rad);
}

/* The unit has frames to play. */
static int unit_usable(const struct tp_gesture_unit *unit)
{
    return unit && unit->frame_rate_hz > 0 && unit->frame_count >= 2;
}

double tp_planner_double_stop_reach_rad(const struct tp_planner *planner,
                                        const struct tp_stroke *left,
                                        const struct tp_stroke *right)
{
    const struct tp_stroke *pair[TP_HAND_COUNT] = {left, right};
    double reach = 0.0;
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        if (!unit_usable(pair[h]->unit))
            continue;
        struct planned_stroke ps;
        memset(&ps, 0, sizeof ps);
        ps.stroke = *pair[h];
        ps.stop_drum = pair[1 - h]->drum;
        struct tp_turn_stroke s = turn_stroke(&ps);
        ps.yaw_rad = tp_planner_stroke_yaw_rad(planner, NULL, &s, NULL);
        solve_location_offset(planner, &ps);
        reach = fmax(reach, fabs(ps.swing_rad));
    }
    return reach;
}

double tp_planner_turn_peak_rps(void)
{
    return TORSO_TURN_PEAK_RPS;
}

double tp_planner_turn_ready_s(const struct tp_planner *planner, enum tp_hand hand, int drum,
                               int roll, double t_s)
{
    /* after the planned strokes the turn to or from it would not fit
     * between, then far enough after the last of them */
    for (;;) {
        const struct planned_stroke *last, *next;
        strokes_around(planner, t_s, &last, &next);
        struct tp_turn_stroke s = {hand, drum, t_s, 0, roll, -1}, before;
        if (last)
            before = turn_stroke(last);
        double yaw = tp_planner_stroke_yaw_rad(planner, last ? &before : NULL, &s, NULL);
        if (next && turn_time_s(next->yaw_rad - yaw) > next->plan_impact_s - t_s) {
            t_s = next->plan_impact_s;
            continue;
        }
        return last ? fmax(t_s, last->plan_impact_s + turn_time_s(yaw - last->yaw_rad)) : t_s;
    }
}

void tp_planner_use_set(struct tp_planner *planner, const struct tp_drum_set *set)
{
    struct tp_drum_place place[TP_DRUM_SET_MAX];
    tp_drum_set_place(set, planner->seat_m[0], place);
    planner->drum_count = set->count;
    for (int i = 0; i < set->count; i++) {
        struct aim_drum *d = &planner->drums[i];
        d->centre_m[0] = place[i].x_m;
        d->centre_m[1] = place[i].y_m;
        d->radius_m = set->drums[i].radius_m;
        /* facing -x at yaw 0, turned about +z; the drum in front (its centre
         * off the axis by rounding alone) faced with the torso still */
        double yaw =
            atan2(-(d->centre_m[1] - planner->seat_m[1]), planner->seat_m[0] - d->centre_m[0]);
        d->yaw_rad = fabs(yaw) < FRONT_YAW_RAD ? 0.0 : yaw;
        for (int k = 0; k < 2; k++)
            if (fabs(d->centre_m[k]) < FRONT_YAW_RAD)
                d->centre_m[k] = 0.0;
    }
    for (int h = 0; h < TP_HAND_COUNT; h++)
        for (int i = 0; i < planner->hand[h].count; i++) {
            solve_location_offset(planner, &planner->hand[h].items[i]);
            plan_limits(planner, &planner->hand[h].items[i]);
        }
    plan_torso(planner);
}

int tp_planner_add_stroke(struct tp_planner *planner, const struct tp_stroke *stroke,
                          struct tp_error *err)
{
    const struct tp_gesture_unit *unit = stroke->unit;
    if (stroke->hand != TP_LEFT && stroke->hand != TP_RIGHT)
        return tp_error_set(err, "", 0, 0, "stroke of note %d: no such hand", stroke->note);
    if (!unit_usable(unit) || unit->impact_frame < 0 ||
        unit->impact_frame >= unit->frame_count || unit->performer < 0 ||
        unit->performer >= planner->db->performer_count)
        return tp_error_set(err, "", 0, 0,
                            "stroke of note %d: expected a unit of a known performer "
                            "with at least 2 frames and its impact frame inside them",
                            stroke->note);
    if (!isfinite(stroke->impact_s) || !isfinite(stroke->lead_s))
        return tp_error_set(err, "", 0, 0, "stroke of note %d: impact time is not finite",
                            stroke->note);
    struct stroke_list *list = &planner->hand[stroke->hand];
    if (list_reserve(list) != 0)
        return tp_error_set(err, "", 0, 0, "out of memory planning note %d", stroke->note);

    struct planned_stroke ps;
    memset(&ps, 0, sizeof ps);
    ps.stroke = *stroke;
    ps.plan_impact_s = stroke->impact_s - stroke->lead_s;
    ps.stop_drum = -1;
    struct unit_profile scratch;
    ps.profile = *unit_profile_of(planner, unit, 1, &scratch);

    int at = first_after(list, ps.plan_impact_s);
    memmove(list->items + at + 1, list->items + at, (list->count - at) * sizeof ps);
    list->items[at] = ps;
    list->count++;
    for (int i = at; i <= at + 1 && i < list->count; i++)
        plan_timing(planner, list, i);
    for (int i = at - 1; i <= at + 1; i++)
        if (i >= 0 && i < list->count)
            plan_blend(list, i);
    plan_torso(planner);
    return 0;
}

/* A roll's stroke is played at its hand's beat, half the roll's rate. */
static double stroke_tempo_bpm(const struct tp_score_note *note)
{
    if (!(note->rate_hz > 0))
        return note->tempo_bpm;
    return clamp(30.0 * note->rate_hz, TP_TEMPO_MIN_BPM, TP_TEMPO_MAX_BPM);
}

struct tp_stroke tp_note_stroke(const struct tp_score_note *note,
                                const struct tp_gesture_unit *unit)
{
    return (struct tp_stroke){
        .hand = note->hand,
        .unit = unit,
        .impact_s = note->onset_s,
        .tempo_bpm = stroke_tempo_bpm(note),
        .dynamic = note->dynamic,
        .target_r = tp_location_radius(note->location),
        .note = note->index,
        .drum = note->drum,
        .pitch_hz = note->pitch_hz,
        .stroke = note->stroke,
        .dynamic_step = note->dynamic_step,
    };
}

int tp_planner_add_score(struct tp_planner *planner, const struct tp_score *score,
                         const double *lead_s, struct tp_error *err)
{
    for (int n = 0; n < score->note_count; n++) {
        const struct tp_score_note *note = &score->notes[n];
        const struct tp_gesture_unit *unit = tp_gesture_db_find(
            planner->db, note->grip, note->variation, note->location, note->performer);
        if (!unit)
            return tp_error_set(err, "", note->line, 1,
                                "note %d: the gesture database has no %s %s %s unit "
                                "for performer %d",
                                note->index, tp_grip_name(note->grip),
                                tp_variation_name(note->variation),
                                tp_location_name(note->location), note->performer);
        struct tp_stroke stroke = tp_note_stroke(note, unit);
        stroke.lead_s = lead_s ? lead_s[n] : 0.0;
        if (tp_planner_add_stroke(planner, &stroke, err) != 0) {
            if (err) {
                err->line = note->line;
                err->col = 1;
            }
            return -1;
        }
    }
    return 0;
}

/* ---- life cycle, sampling ---------------------------------------------- */

/* The unit whose first frame is the hand's ready pose. */
static const struct tp_gesture_unit *ready_unit(const struct tp_gesture_db *db, int performer,
                                                enum tp_grip grip)
{
    const struct tp_gesture_unit *unit =
        tp_gesture_db_find(db, grip, TP_LEGATO, TP_ONE_THIRD, performer);
    for (int i = 0; !unit && i < db->unit_count; i++)
        if (db->units[i].grip == grip && db->units[i].frame_count > 0)
            unit = &db->units[i];
    return unit;
}

struct tp_planner *tp_planner_new(const struct tp_gesture_db *db, int performer,
                                  enum tp_grip grip, double head_radius_m)
{
    if (!db || performer < 0 || performer >= db->performer_count || !(head_radius_m > 0))
        return NULL;
    struct tp_planner *planner = calloc(1, sizeof *planner);
    if (!planner)
        return NULL;
    planner->db = db;
    planner->performer = performer;
    planner->grip = grip;
    planner->head_radius_m = head_radius_m;
    planner->drum_count = 1;
    planner->drums[0] = (struct aim_drum){{0.0, 0.0}, head_radius_m, 0.0};
    const struct tp_performer *who = &db->performers[performer];
    tp_skeleton_build(&planner->skeleton, who->height_m, who->mass_kg, grip);
    planner->seat_m[0] = planner->skeleton.spine_m[0];
    planner->seat_m[1] = planner->skeleton.spine_m[1];
    double spot_m = planner->seat_m[0] - BEATING_SPOT_R * head_radius_m;
    for (int h = 0; h < TP_HAND_COUNT; h++)
        planner->share_rad[h] =
            -atan2(HAND_SHARE_OF_SHOULDER * planner->skeleton.shoulder_m[h][1], spot_m);
    const struct tp_gesture_unit *unit = ready_unit(db, performer, grip);
    if (unit) {
        memcpy(planner->ready_q[TP_RIGHT], unit->angles_rad, sizeof planner->ready_q[0]);
        tp_arm_mirror(planner->ready_q[TP_RIGHT], planner->ready_q[TP_LEFT]);
    }
    for (int h = 0; h < TP_HAND_COUNT; h++)
        memcpy(planner->rest_q[h], planner->ready_q[TP_RIGHT], sizeof planner->rest_q[h]);
    planner->profiles =
        calloc(db->unit_count > 0 ? db->unit_count : 1, sizeof *planner->profiles);
    if (!planner->profiles) {
        free(planner);
        return NULL;
    }
    for (int u = 0; u < db->unit_count; u++)
        if (db->units[u].performer == performer && db->units[u].grip == grip &&
            db->units[u].frame_count >= 2 && db->units[u].frame_rate_hz > 0)
            profile_unit(db, &planner->skeleton, &db->units[u], &planner->profiles[u]);
    return planner;
}

void tp_planner_free(struct tp_planner *planner)
{
    if (!planner)
        return;
    for (int h = 0; h < TP_HAND_COUNT; h++)
        free(planner->hand[h].items);
    free(planner->profiles);
    free(planner);
}

void tp_planner_forget(struct tp_planner *planner, double t_s)
{
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        struct stroke_list *list = &planner->hand[h];
        int drop = 0;
        while (drop < list->count) {
            const struct planned_stroke *ps = &list->items[drop];
            double done_s = ps->blend_to_s;
            if (drop + 1 < list->count)
                done_s = fmax(done_s, list->items[drop + 1].from_s);
            if (!(done_s < t_s))
                break;
            drop++;
        }
        if (drop == 0)
            continue;
        list->count -= drop;
        memmove(list->items, list->items + drop, list->count * sizeof *list->items);
    }
}

static void ready_target(const struct tp_planner *planner, const struct stroke_list *list,
                         struct tp_arm_target *out)
{
    memcpy(out->angle_rad, planner->rest_q[list - planner->hand], sizeof out->angle_rad);
    memset(out->velocity_rps, 0, sizeof out->velocity_rps);
    out->striking = 0;
    out->rolling = 0;
    out->swing_rad = out->swing_rps = 0.0;
}

/* Element k of a hand's sequence: ready (k < 0 or k >= count) or stroke k. */
static void element_eval(const struct tp_planner *planner, const struct stroke_list *list,
                         int k, double t_s, struct tp_arm_target *out)
{
    if (k < 0 || k >= list->count)
        ready_target(planner, list, out);
    else
        stroke_eval(&list->items[k], t_s, out);
}

/* The fade from ready into a stroke: during its preparation, before its
 * downstroke, from its start on (a stroke planned to start now starts from
 * where the hand is). */
static void ready_window(const struct planned_stroke *ps, double *from, double *to)
{
    *from = ps->from_s;
    *to = ps->stroke.from_top ? ps->from_s : fmin(ps->start_s + READY_BLEND_S, top_time_s(ps));
    if (*to - *from < MIN_READY_BLEND_S)
        *from = *to - MIN_READY_BLEND_S;
}

/* Element a's targets at t_s cross-faded into element b's over [from, to]
 * (elements as in element_eval). */
static void fade(const struct tp_planner *planner, const struct stroke_list *list, int a, int b,
                 double from, double to, double t_s, struct tp_arm_target *out)
{
    if (t_s <= from) {
        element_eval(planner, list, a, t_s, out);
        return;
    }
    if (t_s >= to) {
        element_eval(planner, list, b, t_s, out);
        return;
    }
    struct tp_arm_target next;
    element_eval(planner, list, a, t_s, out);
    element_eval(planner, list, b, t_s, &next);
    out->striking |= next.striking;
    out->rolling &= next.rolling;
    double slope, c = smooth_step((t_s - from) / (to - from), &slope);
    double rate = slope / (to - from);
    for (int j = 0; j < TP_ARM_DOF; j++) {
        double difference = next.angle_rad[j] - out->angle_rad[j];
        out->velocity_rps[j] +=
            c * (next.velocity_rps[j] - out->velocity_rps[j]) + rate * difference;
        out->angle_rad[j] += c * difference;
    }
    double difference = next.swing_rad - out->swing_rad;
    out->swing_rps += c * (next.swing_rps - out->swing_rps) + rate * difference;
    out->swing_rad += c * difference;
}

void tp_planner_sample(const struct tp_planner *planner, enum tp_hand hand, double t_s,
                       struct tp_arm_target *out)
{
    const struct stroke_list *list = &planner->hand[hand == TP_LEFT ? TP_LEFT : TP_RIGHT];
    int k = first_after(list, t_s) - 1; /* t_s lies between element k and k + 1 */
    double from, to;
    if (list->count == 0) {
        ready_target(planner, list, out);
    } else if (k >= 0 && (!list->items[k].via_ready || k + 1 == list->count ||
                          t_s < list->items[k + 1].from_s)) {
        fade(planner, list, k, list->items[k].via_ready ? -1 : k + 1,
             list->items[k].blend_from_s, list->items[k].blend_to_s, t_s, out);
    } else {
        ready_window(&list->items[k + 1], &from, &to);
        fade(planner, list, -1, k + 1, from, to, t_s, out);
    }
    memcpy(out->stroke_angle_rad, out->angle_rad, sizeof out->stroke_angle_rad);
    memcpy(out->stroke_velocity_rps, out->velocity_rps, sizeof out->stroke_velocity_rps);
    tp_arm_swing_rates(out->angle_rad, out->velocity_rps, out->swing_rad, out->swing_rps);
    if (hand == TP_LEFT) {
        tp_arm_mirror(out->angle_rad, out->angle_rad);
        tp_arm_mirror(out->velocity_rps, out->velocity_rps);
        tp_arm_mirror(out->stroke_angle_rad, out->stroke_angle_rad);
        tp_arm_mirror(out->stroke_velocity_rps, out->stroke_velocity_rps);
    }
}

/* The plan time from an isolated stroke's first frame to its impact, s, and
 * in *before_top_s the share of it before the top of its preparation. */
static double isolated_preparation_s(const struct tp_planner *planner,
                                     const struct tp_gesture_unit *unit, double tempo_bpm,
                                     enum tp_dynamic dynamic, double *before_top_s)
{
    *before_top_s = 0.0;
    if (!unit_usable(unit))
        return 0.0;
    struct unit_profile scratch;
    const struct unit_profile *p = unit_profile_of(planner, unit, 0, &scratch);
    struct tp_stroke stroke = {.unit = unit, .tempo_bpm = tempo_bpm, .dynamic = dynamic};
    const struct stroke_room room = {INFINITY, INFINITY};
    double preparation, scale, strike;
    stroke_warps(&stroke, p, &room, &preparation, &scale, &strike);
    *before_top_s = preparation * p->top_u_s;
    return preparation_time_s(p, preparation, scale, strike);
}

double tp_planner_preparation_s(const struct tp_planner *planner,
                                const struct tp_gesture_unit *unit, double tempo_bpm,
                                enum tp_dynamic dynamic)
{
    double before_top_s;
    return isolated_preparation_s(planner, unit, tempo_bpm, dynamic, &before_top_s);
}

double tp_planner_shortest_gap_s(const struct tp_planner *planner,
                                 const struct tp_stroke *before, const struct tp_stroke *stroke)
{
    if (!unit_usable(stroke->unit))
        return 0.0;
    struct unit_profile scratch;
    const struct unit_profile *p = unit_profile_of(planner, stroke->unit, 0, &scratch);
    double strike = strike_warp(stroke, p), lowest = lowest_scale(stroke, p);
    double down_s =
        strike * (lowest * (p->contact_u_s - p->top_u_s) + (p->impact_u_s - p->contact_u_s));
    double fit_s = stroke->from_top ? down_s : preparation_time_s(p, WARP_MIN, lowest, strike);
    double after_s = 0.0;
    if (before && unit_usable(before->unit)) {
        const struct stroke_room room = {INFINITY, INFINITY};
        double preparation, scale, strike_before;
        struct unit_profile scratch_before;
        struct planned_stroke b;
        b.profile = *unit_profile_of(planner, before->unit, 0, &scratch_before);
        stroke_warps(before, &b.profile, &room, &preparation, &scale, &strike_before);
        time_map_make(&b.map, &b.profile, preparation, scale * strike_before, strike_before);
        after_s = after_impact_s(&b);
    }
    return fmax(fit_s / PREPARATION_SHARE_OF_GAP, (after_s + down_s) / (1.0 - MIN_BLEND_SHARE));
}

double tp_planner_downstroke_s(const struct tp_planner *planner,
                               const struct tp_gesture_unit *unit, double tempo_bpm,
                               enum tp_dynamic dynamic)
{
    double before_top_s;
    return isolated_preparation_s(planner, unit, tempo_bpm, dynamic, &before_top_s) -
           before_top_s;
}

int tp_planner_set_stance(struct tp_planner *planner, enum tp_hand hand,
                          const struct tp_stroke *stance, struct tp_error *err)
{
    if (hand != TP_LEFT && hand != TP_RIGHT)
        return tp_error_set(err, "", 0, 0, "stance: no such hand");
    if (!stance) {
        memcpy(planner->rest_q[hand], planner->ready_q[TP_RIGHT], sizeof planner->rest_q[hand]);
        return 0;
    }
    if (!unit_usable(stance->unit) || stance->unit->impact_frame < 0 ||
        stance->unit->impact_frame >= stance->unit->frame_count)
        return tp_error_set(err, "", 0, 0, "stance: the unit has no frames to play");
    struct stroke_list one = {0};
    struct planned_stroke ps;
    memset(&ps, 0, sizeof ps);
    ps.stroke = *stance;
    ps.stroke.from_top = 1;
    ps.stroke.impact_s = ps.plan_impact_s = 0.0;
    ps.stop_drum = -1;
    ps.unswung = 1;
    struct unit_profile scratch;
    ps.profile = *unit_profile_of(planner, stance->unit, 0, &scratch);
    one.items = &ps;
    one.count = 1;
    plan_timing(planner, &one, 0);
    struct tp_arm_target top;
    stroke_eval(&ps, ps.from_s, &top);
    memcpy(planner->rest_q[hand], top.angle_rad, sizeof planner->rest_q[hand]);
    return 0;
}

double tp_planner_end_s(const struct tp_planner *planner)
{
    double end_s = 0.0;
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        const struct stroke_list *list = &planner->hand[h];
        if (list->count > 0)
            end_s = fmax(end_s, list->items[list->count - 1].blend_to_s);
    }
    return end_s;
}

const struct tp_skeleton *tp_planner_skeleton(const struct tp_planner *planner)
{
    return &planner->skeleton;
}
