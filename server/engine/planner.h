/* planner.h — from a gesture score to joint targets (the paper's section 3.2:
 * the score "derived into angular motion trajectories at the articulation
 * level").
 *
 * In: strokes (a unit of the gesture database, the hand, when the impact is
 * due, its dynamic, tempo and aimed location), one at a time or a whole score.
 * Out: for each hand and each physics step, the target angle and the desired
 * velocity of every joint degree of freedom (skeleton.h). A hand with nothing
 * to play holds its ready pose.
 *
 * Each stroke's unit is re-timed so that its impact frame lands at the
 * impact time minus the stroke's lead time (the lag of the physical tracking,
 * calibrated by the physics stage; 0 for a kinematic plan) and the stick
 * meets the head at the striking speed of its variation and dynamic at any
 * tempo; its preparation is scaled with dynamic and tempo (lower when the
 * hand's previous stroke is close), and consecutive strokes of a hand are
 * blended with no jump in angle or velocity.
 */
#ifndef TP_PLANNER_H
#define TP_PLANNER_H

#include "drum_set.h"
#include "error.h"
#include "gesture_db.h"
#include "score.h"
#include "skeleton.h"

#ifdef __cplusplus
extern "C" {
#endif

struct tp_arm_target {
    double angle_rad[TP_ARM_DOF];
    double velocity_rps[TP_ARM_DOF];
    int striking; /* 1 from the planned contact to the lowest point: the
                     head, not the arm, brakes the stick there */
    int rolling;  /* 1 while a roll's stroke rebounds and lifts, from its
                     contact to the top of its lift, unless it is fading into
                     the next stroke: the fingers let the stick rebound
                     (tp_control_roll_grip) */
    /* The arm's turn about the vertical through its shoulder that the
     * angles include (tp_arm_swing: on a set of drums, the arm's reach to
     * the drum's spot), rad, and its rate, rad/s, in the right arm's
     * convention for either hand; 0 on the one drum. */
    double swing_rad, swing_rps;
    /* The angles and rates before that turn (the hand's own convention):
     * the stroke the body drives in the arm's turned frame
     * (tp_body_set_swing); the same as angle_rad and velocity_rps on the one
     * drum. */
    double stroke_angle_rad[TP_ARM_DOF], stroke_velocity_rps[TP_ARM_DOF];
};

struct tp_stroke {
    enum tp_hand hand;
    const struct tp_gesture_unit *unit;
    double impact_s; /* when the stick must meet the head */
    double lead_s;   /* plan the unit's impact frame this much earlier */
    double tempo_bpm;
    enum tp_dynamic dynamic;
    double target_r;     /* aimed normalised radius r/a */
    int note;            /* score note number, -1 for a live hit */
    int drum;            /* the note's drum, 0-based place in the score's set */
    double pitch_hz;     /* its tuning at the note, Hz (0: the drum's first tuning) */
    int stroke;          /* its number within the note: 0, or 0.. for a roll's strokes */
    double dynamic_step; /* 0..1 of the way from dynamic to the next louder one (a
                            hairpin's strokes between its dynamics) */
    int from_top;        /* played from the top of its preparation, where the hand
                            is held in the ready stance (tp_planner_set_stance):
                            only the downstroke, strike, lift and back up */
    double speed_trim;   /* the striking speed is (1 + speed_trim) times the one
                            its variation and dynamic ask for (0: as asked); a
                            roll stroke's is found by the physics so that it
                            strikes as hard as a single stroke of its dynamic */
};

/* The stroke that plays one entry of a score's notes with unit (every
 * field but lead_s, which is 0). */
struct tp_stroke tp_note_stroke(const struct tp_score_note *note,
                                const struct tp_gesture_unit *unit);

struct tp_planner;

/* A planner for one performer and grip, with the database it draws units
 * from. head_radius_m is the drum's (for aiming). */
struct tp_planner *tp_planner_new(const struct tp_gesture_db *db, int performer,
                                  enum tp_grip grip, double head_radius_m);
void tp_planner_free(struct tp_planner *planner);

/* Adds every note of a score as a stroke. lead_s may be NULL (no lead) or
 * give a lead time per note. Returns 0, or -1 with err (a unit is missing). */
int tp_planner_add_score(struct tp_planner *planner, const struct tp_score *score,
                         const double *lead_s, struct tp_error *err);

/* Adds one stroke. Returns 0, or -1 with err when it cannot be planned. */
int tp_planner_add_stroke(struct tp_planner *planner, const struct tp_stroke *stroke,
                          struct tp_error *err);

/* Forgets strokes whose motion ended before t_s (keeps memory bounded in a
 * long live session) or all strokes (t_s = INFINITY). */
void tp_planner_forget(struct tp_planner *planner, double t_s);

/* The targets of one hand at time t_s. */
void tp_planner_sample(const struct tp_planner *planner, enum tp_hand hand, double t_s,
                       struct tp_arm_target *out);

/* When the unit's motion starts before its impact, s (at this tempo and
 * dynamic): the earliest a stroke can be planned after it is asked for. */
double tp_planner_preparation_s(const struct tp_planner *planner,
                                const struct tp_gesture_unit *unit, double tempo_bpm,
                                enum tp_dynamic dynamic);

/* The playable-stroke rule. A stroke whose hand struck shortly before is
 * fitted into the gap (plan_timing): its preparation is played faster (down
 * to the shortest warp) and lowered, but never below the height from which
 * the stick still reaches its dynamic's striking speed; its downstroke and
 * strike come after the previous stroke's rebound, and a cross-fade of at
 * least 0.3 of the gap joins the two. The shortest gap after the same
 * hand's stroke before (NULL: none) at which stroke is played as asked, s:
 * the larger of its fastest lowest preparation and of the previous rebound
 * plus its lowest downstroke, with the cross-fade's share (0 for a unit
 * without frames). Derived from the plan, so it follows the database's
 * units and the stroke model's sizing rules (server/doc/score-format.md,
 * "How close one hand's notes may be"). */
double tp_planner_shortest_gap_s(const struct tp_planner *planner,
                                 const struct tp_stroke *before,
                                 const struct tp_stroke *stroke);

/* The ready stance of a hand: with stance, the hand rests (before, between
 * and after its strokes) at the top of that stroke's preparation, its
 * unit, dynamic, tempo and aim, instead of the ready pose; NULL restores
 * the ready pose. A stroke like it with from_top set starts from there.
 * Returns 0, or -1 with err when the stroke's unit cannot be played. */
int tp_planner_set_stance(struct tp_planner *planner, enum tp_hand hand,
                          const struct tp_stroke *stance, struct tp_error *err);

/* From the top of the unit's preparation to its impact, s (at this tempo
 * and dynamic): the earliest a from_top stroke can be planned. */
double tp_planner_downstroke_s(const struct tp_planner *planner,
                               const struct tp_gesture_unit *unit, double tempo_bpm,
                               enum tp_dynamic dynamic);

/* The last time any planned motion is still moving, s. */
double tp_planner_end_s(const struct tp_planner *planner);

/* Aims at the drums of a set (drum_set.h's places around the player, each
 * head's radius) instead of the one drum of head_radius_m in front; re-aims
 * the strokes planned so far. */
void tp_planner_use_set(struct tp_planner *planner, const struct tp_drum_set *set);

/* The torso's target at t_s: yaw about +z (0 facing front), rate and
 * acceleration. The torso holds a stroke's yaw from its downstroke to its
 * rebound and turns between strokes by a minimum-jerk turn no faster than a
 * player's deliberate turn (planner.c: the rule when the turn does not fit). */
struct tp_torso_target {
    double yaw_rad, rate_rps, acceleration_rps2;
};
void tp_planner_torso(const struct tp_planner *planner, double t_s,
                      struct tp_torso_target *out);

/* 1 when some planned stroke has the torso turned from facing front. */
int tp_planner_turns(const struct tp_planner *planner);

/* The peak rate of the fastest minimum-jerk turn the planned strokes ask
 * for between one impact and the next, rad/s (0 when none turns; the plan
 * turns no faster than tp_planner_turn_peak_rps, the arms reaching the
 * rest). */
double tp_planner_needed_turn_rps(const struct tp_planner *planner);

/* The torso's fastest turn, rad/s: the peak of a minimum-jerk turn. */
double tp_planner_turn_peak_rps(void);

/* A stroke as the torso's turn sees it: its hand, drum (0-based place),
 * impact, and whether it is a score's (whose next stroke is known when it
 * is planned; a live hit's is not). */
struct tp_turn_stroke {
    enum tp_hand hand;
    int drum;
    double impact_s;
    int scored;
    int roll;      /* a roll's stroke: both hands play its drum in turn */
    int stop_drum; /* in a double stop, the other hand's drum; else -1 */
};

/* The torso's yaw for stroke s between the strokes before and after it (of
 * either hand, in the order of their impacts; NULL for none), rad: the
 * hand's yaw (its drum's less its share, see planner.c); facing the drum for a
 * roll's stroke and when the other hand plays the same drum just before or
 * after (each hand on its side of the beating spot). The planner and the playability check share
 * it. */
double tp_planner_stroke_yaw_rad(const struct tp_planner *planner,
                                 const struct tp_turn_stroke *before,
                                 const struct tp_turn_stroke *s,
                                 const struct tp_turn_stroke *after);

/* The time a turn of turn_rad needs, s. */
double tp_planner_turn_time_s(double turn_rad);

/* A double stop on two drums: the torso faces between them and each arm
 * turns about the vertical through its shoulder to its own drum (planner.c).
 * The larger of the two arms' turns for these strokes (one per hand, each
 * on its drum), rad, and the largest an arm makes (beyond it the stroke no
 * longer lands where and when planned; a double stop on the adjacent drums
 * of the standard four turns each arm 50-70 deg). */
double tp_planner_double_stop_reach_rad(const struct tp_planner *planner,
                                        const struct tp_stroke *left,
                                        const struct tp_stroke *right);
#define TP_PLANNER_SWING_MAX_RAD 1.3962634015954636 /* 80 deg */

/* The earliest impact at or after t_s for a stroke of hand on drum that the
 * torso can turn to from the planned stroke whose impact is last before it,
 * s (t_s when none is planned, or no turn is needed). */
double tp_planner_turn_ready_s(const struct tp_planner *planner, enum tp_hand hand, int drum,
                               int roll, double t_s);

/* The skeleton the planner plans for. */
const struct tp_skeleton *tp_planner_skeleton(const struct tp_planner *planner);

#ifdef __cplusplus
}
#endif

#endif
