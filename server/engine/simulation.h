/* simulation.h — the virtual percussionist: planner, controller, physics and
 * contacts behind one clocked interface (the paper's Figure 1 from the score to
 * the impact features). No I/O: the daemon, the renderer and the tests are
 * shells around it.
 *
 * In: a score, or live hits, and calls to tp_simulation_step() at the fixed
 * physics rate. Out: impact events (in the step in which they happen), the
 * stick tips, the body's pose.
 *
 * Nothing here allocates after tp_simulation_new() except when a score is
 * loaded or the body is rebuilt (grip or performer change), so that the step
 * is real-time safe.
 */
#ifndef TP_SIMULATION_H
#define TP_SIMULATION_H

#include "error.h"
#include "gesture_db.h"
#include "score.h"
#include "skeleton.h"
#include "typology.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One stick-head contact (one row of the events CSV: server/doc/architecture.md). */
struct tp_impact {
    double time_s; /* contact onset */
    enum tp_hand hand;
    int note;                  /* the score note it belongs to, -1 for none */
    int hit;                   /* the live hit it belongs to (tp_hit.id), -1 for none */
    int primary;               /* 1 for the first contact of a note, 0 for a rebound */
    int stroke;                /* the stroke's number within its note: 0, or 0.. for a roll
                                  (its rebounds too); 0 for none */
    double x_m, y_m;           /* from the head's centre in its plane, +x towards the player */
    double r;                  /* distance / head radius */
    double theta_rad;          /* atan2(y, x) */
    double velocity_mps;       /* the tip's approach speed along the head's normal at onset */
    double force_n;            /* peak normal contact force */
    double contact_ms;         /* duration of the contact */
    double impulse_ns;         /* integral of the normal force over the contact */
    int drum;                  /* the drum it is on, 1-based (its place in the score's set) */
    double pitch_hz;           /* that drum's tuning: its note's pitch, else its first tuning */
    double drum_x_m, drum_y_m; /* that drum's centre in the world frame of skeleton.h
                                  (the origin where the paper's one drum stands, +x
                                  towards the player, +y to the player's right) */
};

/* A contact of a hand this soon after its roll stroke's primary contact is
 * heard with it as a buzz, a double stroke (a roll's strokes must have none:
 * the planner's roll strokes are matched without one, simulation_rolls.c,
 * and render warns of those that still do), s. */
#define TP_BUZZ_S 0.030

enum tp_event_kind {
    TP_EVENT_IMPACT,      /* the contact's peak force is known (a few ms after onset) */
    TP_EVENT_CONTACT_END, /* the contact ended: contact_ms and impulse_ns are final */
    TP_EVENT_WATCHDOG,    /* the body was reset to a safe pose: message says why */
    TP_EVENT_HIT_UNPLAYED /* a live hit (impact.hit) will not be played: message says why */
};

struct tp_event {
    enum tp_event_kind kind;
    struct tp_impact impact;
    char message[120];
};

/* The physics rates a simulation accepts: a step of 2 ms or less keeps a
 * stick contact (3-8 ms, Wagner 2006) over several steps. */
#define TP_SIMULATION_RATE_MIN_HZ 500.0
#define TP_SIMULATION_RATE_MAX_HZ 20000.0

struct tp_simulation_config {
    double rate_hz;       /* physics rate (default 1000; TP_SIMULATION_RATE_MIN_HZ
                                  ..TP_SIMULATION_RATE_MAX_HZ) */
    double head_radius_m; /* default 0.33 */
    const struct tp_gesture_db *db;
    int performer; /* index into db->performers */
    enum tp_grip grip;
    int kinematic;      /* 1: no physics, the plan's forward kinematics */
    int lead_passes;    /* passes of simulation that refine the strokes' lead
                                  times when a score is loaded (default 0: leads
                                  from the plan's kinematics alone; each pass costs
                                  about one play of the score) */
    unsigned hand_mask; /* bit h set for each hand simulated (default both,
                                  (1 << TP_HAND_COUNT) - 1). The arms are separate
                                  ODE islands: a simulation of one hand plans and
                                  plays that hand's strokes alone (its score ends
                                  with that hand's last motion) and holds the other
                                  arm still at ready (its bodies out of the
                                  stepping), so the two hands of a score can be
                                  simulated apart, e.g. on two threads, and their
                                  results merged */
};

/* Fills a config with the defaults. */
void tp_simulation_config_default(struct tp_simulation_config *config,
                                  const struct tp_gesture_db *db);

struct tp_simulation;

struct tp_simulation *tp_simulation_new(const struct tp_simulation_config *config,
                                        struct tp_error *err);
void tp_simulation_free(struct tp_simulation *sim);

/* Call on a thread before stepping there a simulation made on another
 * thread. Simulations of their own may be made, stepped and freed on separate
 * threads at the same time. Returns 0, or -1 with err. */
int tp_simulation_prepare_thread(struct tp_error *err);

/* Simulated time, s, and the step length, s. */
double tp_simulation_time_s(const struct tp_simulation *sim);
double tp_simulation_step_s(const struct tp_simulation *sim);

/* Advances by one step. */
void tp_simulation_step(struct tp_simulation *sim);

/* With on = 1, a step while both hands are idle and at rest (no stroke
 * planned, the hand-over to the ready pose over, every segment slower than
 * a hair's breadth a second, both tips clear of the head) only advances
 * time: the body stays as it is instead of being stepped by ODE (the
 * daemon's idle CPU). Off (0) by default, which keeps offline runs as they
 * are. */
void tp_simulation_skip_at_rest(struct tp_simulation *sim, int on);

/* Takes the next pending event; returns 0 when none. Events are kept in a
 * bounded queue between steps; take them after every step. */
int tp_simulation_next_event(struct tp_simulation *sim, struct tp_event *out);

/* Plays a score with its time 0 at simulated time offset_s (its first onset
 * is then offset_s + score->start_s). Replaces a score already playing.
 * Returns 0, or -1 with err. */
int tp_simulation_play_score(struct tp_simulation *sim, const struct tp_score *score,
                             double offset_s, struct tp_error *err);

/* Stops the score: the hands finish no new strokes and return to ready. */
void tp_simulation_stop_score(struct tp_simulation *sim);

/* When the score being played ends (its last motion), s; <0 when none. */
double tp_simulation_score_end_s(const struct tp_simulation *sim);

/* The force the striking speed of the score's entry was matched to, N: a
 * roll stroke's, that of a single legato stroke of its dynamic on its drum
 * and spot (its speed is raised or lowered until it strikes so, unless
 * that makes its roll buzz, miss or go uneven); 0 for any other stroke, a
 * hand not simulated, or an entry not of the score being played (entries
 * number a score's notes, a roll's strokes one each, as tp_score has them). */
double tp_simulation_stroke_target_n(const struct tp_simulation *sim, int entry);

struct tp_hit {
    enum tp_hand hand;
    enum tp_variation variation;
    enum tp_location location;
    enum tp_dynamic dynamic;
    double tempo_bpm;
    double impact_s; /* when the impact is wanted; < 0: as soon as possible */
    int id;          /* the caller's, given back in the impact (tp_impact.hit) */
    int drum;        /* the drum, 0-based place in the simulation's set */
    double pitch_hz; /* its tuning, Hz (0: its tuning in the set) */
    /* A stroke of a live roll (variation TP_ROLL): the roll's strokes per
     * second (TP_ROLL_RATE_MIN_HZ..TP_ROLL_RATE_MAX_HZ; 0 for any other
     * variation), the stroke's number in the roll, and its place between
     * dynamic and the next louder one (0..1), as a score's roll strokes. */
    double rate_hz;
    int stroke;
    double dynamic_step;
};

/* Live strokes waiting or under way at most: a hit beyond is refused. They
 * are kept in fixed arrays made with the simulation; a hit, and each one's
 * turn in the planner, costs O(log n) in the step (simulation_live.c). */
#define TP_LIVE_STROKES_MAX 256

/* Plans a live stroke. *planned_impact_s receives when its impact is due
 * (later than asked when there is not enough preparation time). A hit whose
 * impact would come too soon after its hand's previous stroke (score or
 * live) or too soon before its next one, by the playable-stroke rule
 * (playable.h), is refused, with when the hand has room. A hit that turns
 * out not to be played gives a TP_EVENT_HIT_UNPLAYED. Returns 0, or -1 with
 * err (no room, TP_LIVE_STROKES_MAX are unresolved, or the hit is wrong). */
int tp_simulation_hit(struct tp_simulation *sim, const struct tp_hit *hit,
                      double *planned_impact_s, struct tp_error *err);

/* Cancels the live stroke tp_hit.id id if it is still waiting or under way
 * (no event for it); the hand is handed over smoothly to what is left.
 * Returns 1 when it was cancelled, 0 when there was no such stroke. */
int tp_simulation_cancel_hit(struct tp_simulation *sim, int id);

/* Live strokes waiting or under way (not yet struck nor reported unplayed). */
int tp_simulation_live_pending(const struct tp_simulation *sim);

/* Cancels every live stroke waiting or under way (no event for them: the
 * caller knows which it asked for); a hand whose motion this changes is
 * handed over smoothly to what is left. Returns how many were cancelled. */
int tp_simulation_clear_hits(struct tp_simulation *sim);

/* Measures the lead times of live strokes (every variation and dynamic, by
 * simulating isolated strokes: allocates, takes a fraction of a second).
 * tp_simulation_hit does it on its first call; a daemon calls it before
 * playing live. Again after a grip or performer change. Returns 0, or -1
 * with err. */
int tp_simulation_prepare_live(struct tp_simulation *sim, struct tp_error *err);

/* The preparation time of a live stroke: from the call to its impact, s. */
double tp_simulation_hit_latency_s(const struct tp_simulation *sim, enum tp_variation variation,
                                   enum tp_dynamic dynamic, double tempo_bpm);

/* The preparation time of a live roll's stroke at rate_hz strokes per
 * second: from the call to its impact, s; < 0 without a roll unit. */
double tp_simulation_roll_latency_s(const struct tp_simulation *sim, enum tp_dynamic dynamic,
                                    double rate_hz);

/* The earliest impact time, s (simulated), at which a stroke of this
 * variation and dynamic at tempo_bpm can be struck with hand and be played
 * as asked: the hand's latest planned impact (score or live) plus the
 * shortest time after it (playable.h, the rule of tp_score_validate);
 * -INFINITY when the hand has nothing planned. For a live hit that must
 * not distort or lose a stroke: refuse it when its impact would come
 * earlier, and say when the hand is next free. No allocation. */
double tp_simulation_hand_free_s(struct tp_simulation *sim, enum tp_hand hand,
                                 enum tp_variation variation, enum tp_dynamic dynamic,
                                 double tempo_bpm);

/* Makes the drums' heads those of set (as a score's set, placed in front of
 * the player), in O(set->count), no allocation. For an idle simulation: no
 * score playing, no live stroke waiting (a playing score's own set replaces
 * it). */
void tp_simulation_use_set(struct tp_simulation *sim, const struct tp_drum_set *set);
/* The ready stance for live playing: with on = 1, each hand is held
 * raised at the top of the preparation of a stroke of this variation,
 * location, dynamic and tempo (planner.h, tp_planner_set_stance) before,
 * between and after its strokes, and a hit of that stroke plays only the
 * downstroke from there (tp_simulation_hit_latency_s falls to the
 * downstroke and the lead); a hit of another stroke plays its whole unit.
 * Called again with another stroke, the hands move to its height; with
 * on = 0 they go back to the ready pose. The hands are handed over
 * smoothly from where they are. Returns 0, or -1 with err (no such unit,
 * out of range). */
int tp_simulation_set_stance(struct tp_simulation *sim, int on, enum tp_variation variation,
                             enum tp_location location, enum tp_dynamic dynamic,
                             double tempo_bpm, struct tp_error *err);

/* Whether the ready stance is on. */
int tp_simulation_stance(const struct tp_simulation *sim);

/* The grip for strokes from the next one on (rebuilds the body when idle). */
int tp_simulation_set_grip(struct tp_simulation *sim, enum tp_grip grip, struct tp_error *err);

/* Overrides the servo gains of one joint degree of freedom (by the names of
 * tp_arm_dof_name, both arms) or restores the automatic ones. A joint whose
 * gains are set by hand is driven by the paper's explicit law alone, without
 * the automatic controller's feed-forward (control.h), as the paper's were:
 * bad gains then show, as in its Figure 6 (e.g. elbow_flex ks 40, kd 0). */
int tp_simulation_set_gains(struct tp_simulation *sim, const char *joint, double ks, double kd,
                            struct tp_error *err);
void tp_simulation_auto_gains(struct tp_simulation *sim);

/* The mallet tips (centre of the felt ball) in world coordinates, m. */
void tp_simulation_tips(const struct tp_simulation *sim, double left_m[3], double right_m[3]);

/* The joint angles of both arms (as simulated), rad, for motion export. */
/* The torso's yaw (rad, about +z, 0 facing front) and its turning axis (x,
 * y in the world, m). */
double tp_simulation_torso_yaw_rad(const struct tp_simulation *sim);
void tp_simulation_turn_axis(const struct tp_simulation *sim, double axis_m[2]);

void tp_simulation_angles(const struct tp_simulation *sim,
                          double angles_rad[TP_HAND_COUNT][TP_ARM_DOF]);

/* The body segments' world poses, for 3-D views. */
void tp_simulation_pose(const struct tp_simulation *sim,
                        struct tp_arm_pose pose[TP_HAND_COUNT]);

/* Step statistics for benchmarks: time spent in ODE vs. the rest, s. */
struct tp_simulation_stats {
    long steps;
    double physics_s, control_s;
    long watchdog_resets;
};
void tp_simulation_stats(const struct tp_simulation *sim, struct tp_simulation_stats *out);

/* ---- preparation off the real-time thread --------------------------------
 * What is slow in playing a score or changing the grip (planning the
 * strokes' leads, building a body and measuring its live leads) can be done
 * on another thread, from the configuration alone, without touching a
 * running simulation; the step loop then swaps the result in cheaply.
 * cancelled (may be NULL) is polled while simulating: when it returns
 * non-zero the preparation gives up with an error. */

struct tp_cancel {
    int (*cancelled)(void *user);
    void *user;
};

struct tp_prepared_score;

/* A score's strokes with their leads, time 0 at the score's time 0. The
 * score must outlive the prepared score. NULL with err on failure. */
struct tp_prepared_score *tp_simulation_prepare_score(const struct tp_simulation_config *config,
                                                      const struct tp_score *score,
                                                      const struct tp_cancel *cancel,
                                                      struct tp_error *err);
void tp_prepared_score_free(struct tp_prepared_score *prepared);

/* Plays a prepared score with its time 0 at offset_s: O(notes), no
 * simulation, when its grip and performer are the simulation's or it holds
 * a body of its own grip and performer (swapped in, the old body kept in the
 * prepared score: free it off the loop); otherwise as
 * tp_simulation_play_score (rebuilds the body and re-measures). Returns 0,
 * or -1 with err. */
int tp_simulation_play_prepared(struct tp_simulation *sim, struct tp_prepared_score *prepared,
                                double offset_s, struct tp_error *err);

/* Adds another round of a prepared score after the strokes already planned,
 * without disturbing them (looping): its first onset at first_onset_s, its
 * time from the score's start on multiplied by time_scale (> 0; its tempi
 * divided by it). The strokes of earlier rounds whose impacts are more than
 * a second past are dropped; so are live strokes. The score's grip and
 * performer must be the simulation's. Returns 0, or -1 with err. */
int tp_simulation_queue_prepared(struct tp_simulation *sim,
                                 const struct tp_prepared_score *prepared, double first_onset_s,
                                 double time_scale, struct tp_error *err);

struct tp_prepared_body;

/* The score's grip and performer, for tp_prepared_score_give_body. */
void tp_prepared_score_grip(const struct tp_prepared_score *prepared, enum tp_grip *grip,
                            int *performer);

/* Hands a prepared body (of the score's grip and performer) to the prepared
 * score, which owns it from now on. */
void tp_prepared_score_give_body(struct tp_prepared_score *prepared,
                                 struct tp_prepared_body *body);

/* A body with the given grip and performer, and its live leads. */
struct tp_prepared_body *tp_simulation_prepare_body(const struct tp_simulation_config *config,
                                                    enum tp_grip grip, int performer,
                                                    const struct tp_cancel *cancel,
                                                    struct tp_error *err);
void tp_prepared_body_free(struct tp_prepared_body *prepared);

/* Swaps the prepared body in, in O(1), when both hands are idle and no live
 * stroke waits: returns 1
 * (the prepared object then holds the old body: free it off the loop) or 0
 * (not idle: try again after a later step). */
int tp_simulation_swap_body(struct tp_simulation *sim, struct tp_prepared_body *prepared);

/* The grip of the body being simulated. */
enum tp_grip tp_simulation_grip(const struct tp_simulation *sim);

/* The skeleton being simulated. */
const struct tp_skeleton *tp_simulation_skeleton(const struct tp_simulation *sim);

#ifdef __cplusplus
}
#endif

#endif
