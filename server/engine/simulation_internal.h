/* simulation_internal.h — what the files of the simulation share, private
 * to them (simulation.h is the interface):
 *
 *  simulation.c           the interface: life cycle, scores, live hits,
 *                         settings and state
 *  simulation_step.c      the engine of one grip (body, drum, servos and
 *                         planner) and its physics step, with the watchdog
 *  simulation_contacts.c  each contact attached to the stroke (note) it
 *                         belongs to
 *  simulation_leads.c     the strokes' lead times, calibrated by playing
 *                         them in a shadow engine
 *  simulation_rolls.c     a roll's striking speeds, matched in a shadow
 *                         engine to the force of single strokes
 *  simulation_prepared.c  the slow part of playing a score or changing the
 *                         grip, done off the real-time thread and swapped in
 */
#ifndef TP_SIMULATION_INTERNAL_H
#define TP_SIMULATION_INTERNAL_H

#include "body.h"
#include "control.h"
#include "drum.h"
#include "planner.h"
#include "simulation.h"

#define EVENT_CAPACITY 256
/* Live strokes: slots for those waiting or under way (TP_LIVE_STROKES_MAX)
 * and as many done ones kept for their rebounds; a stroke goes to the
 * planner this long before its impact at the latest (more than the longest
 * preparation, 2.5 s at 30 bpm), and its record is kept this long after its
 * impact (simulation_live.c). */
#define LIVE_SLOTS (2 * TP_LIVE_STROKES_MAX)
#define LIVE_ADMIT_AHEAD_S 4.0
#define LIVE_KEEP_S 1.0
/* A contact further than this from every stroke's impact is a stray: a
 * rebound (primary 0) of the hand's latest stroke; a live stroke with no
 * contact within this after its impact was not played. */
#define NOTE_WINDOW_S 0.25
/* How long the target is blended from a held pose into the plan after a
 * reset or a change of plan, s, and how fast the held pose's motion dies
 * away meanwhile (its velocity falls by e every HANDOVER_DECAY_S): the
 * target's angle and velocity stay continuous, so that no servo sees a jump
 * (a stop in mid-stroke would otherwise ask a downstroke's 20 rad/s to
 * become 0 within a step, beyond any muscle's torque: the watchdog's reset). */
#define HANDOVER_S 0.3
#define HANDOVER_DECAY_S 0.02
/* Lead calibration: passes over the score at most. */
#define MAX_LEAD_PASSES 8

/* Live leads: at the calibration tempo by variation and dynamic, and their
 * change per second of beat period by variation (simulation_leads.c). */
struct live_leads {
    double at_calibration_s[TP_VARIATION_COUNT][TP_DYNAMIC_COUNT];
    double per_period_s[TP_VARIATION_COUNT];
};

struct stroke_record {
    struct tp_stroke stroke;
    double onset_s;        /* when the impact is due (= stroke.impact_s) */
    int struck;            /* its primary contact happened */
    double struck_s;       /* that contact's onset */
    double struck_force_n; /* and its peak force */
    double rebound_s;      /* how soon after it a later contact of it came, s; 0
                              for none */
    double target_force_n; /* a roll stroke's force to match (simulation_rolls.c);
                              0 for any other stroke */
};

enum live_state { LIVE_FREE, LIVE_WAITING, LIVE_PLANNED, LIVE_DONE };

struct live_stroke {
    struct stroke_record record;
    int id; /* tp_hit.id */
    enum live_state state;
    int cancelled; /* done by tp_live_cancel: neither played nor in the way */
};

/* The live strokes (simulation_live.c): slots, the free ones, a heap per
 * hand of those waiting for the planner and one of those planned and not
 * yet struck (both by impact time), and the done ones in the order they
 * were done. */
struct live_strokes {
    struct live_stroke slot[LIVE_SLOTS];
    int free_list[LIVE_SLOTS], free_count;
    int waiting[TP_HAND_COUNT][LIVE_SLOTS], waiting_count[TP_HAND_COUNT];
    int planned[LIVE_SLOTS], planned_count;
    int done[LIVE_SLOTS], done_head, done_count;
};

/* The body, drum, servos and planner of one grip and performer, and the
 * strokes it plays: the score's in strokes, the live ones in live. A
 * contact's stroke is a reference: an index of strokes (>= 0), or -2 - a
 * live slot (tp_engine_record). */
struct engine {
    struct tp_skeleton skeleton;
    enum tp_grip grip;
    int performer;
    unsigned hand_mask; /* the hands simulated (config.hand_mask) */
    struct tp_body *body;
    struct tp_drum *drum;
    struct tp_drum_set set; /* the drums' set (tp_engine_use_set; the default at first) */
    struct tp_planner *planner;
    struct tp_arm_gains gains[TP_HAND_COUNT], auto_gains[TP_HAND_COUNT];
    struct tp_torso_gains torso_gains; /* from the inertia the torso carries at ready */
    int torso_free;                    /* the torso's hinge unlocked (tp_planner_turns) */
    double ready_q[TP_HAND_COUNT][TP_ARM_DOF];
    double time_s, step_s;
    double previous_target[TP_HAND_COUNT][TP_ARM_DOF];   /* the last servo target, rad */
    double previous_velocity[TP_HAND_COUNT][TP_ARM_DOF]; /* and its velocity, rad/s */
    /* The last target's velocity in the frame the arm is driven in (the
     * shoulder's swung frame, tp_body_set_swing), and that frame's rate. */
    double servo_velocity[TP_HAND_COUNT][TP_ARM_DOF];
    double swing_rps[TP_HAND_COUNT];
    /* A hand over from a target the plan no longer gives (after a replan or
     * a reset) to the plan: from handover_q moving at handover_v at
     * handover_from_s, slowing down, blended into the plan over HANDOVER_S. */
    double handover_q[TP_HAND_COUNT][TP_ARM_DOF];
    double handover_v[TP_HAND_COUNT][TP_ARM_DOF];
    double handover_from_s[TP_HAND_COUNT];
    struct stroke_record *strokes;
    int stroke_count, stroke_capacity;
    struct live_strokes live;
    double hand_planned_until_s[TP_HAND_COUNT]; /* the latest impact in the planner */
    int contact_stroke[TP_HAND_COUNT];          /* the stroke of the current contact, -1 */
    int contact_primary[TP_HAND_COUNT];
    struct tp_event events[EVENT_CAPACITY];
    int event_head, event_count;
    struct tp_simulation_stats stats;
    const struct tp_cancel *cancel; /* polled by tp_engine_run_until; NULL none */
    int cancelled;                  /* tp_engine_run_until gave up on cancel */
};

struct tp_simulation {
    struct tp_simulation_config config;
    struct engine *engine;
    double score_end_s;
    int live_ready;
    struct live_leads live;
    int stance_on;        /* the ready stance (tp_simulation_set_stance) */
    struct tp_hit stance; /* its stroke: variation, location, dynamic, tempo */
    int pending_grip;
    enum tp_grip next_grip;
    int skip_at_rest; /* tp_simulation_skip_at_rest */
};

/* ---- simulation_step.c */

/* An engine of this grip and performer at the ready pose, or NULL. */
struct engine *tp_engine_new(const struct tp_simulation_config *config, enum tp_grip grip,
                             int performer);
void tp_engine_free(struct engine *e);

/* Whether hand is simulated (config.hand_mask). */
int tp_engine_simulates(const struct engine *e, int hand);

/* Back to the ready pose at rest at time t_s, with no strokes. */
/* Makes the drum's heads a score's set, around the player's shoulders
 * (between steps; allocates nothing). */
void tp_engine_use_set(struct engine *e, const struct tp_drum_set *set);

void tp_engine_restart(struct engine *e, double t_s);

/* Room for score_strokes score strokes. */
int tp_engine_reserve(struct engine *e, int score_strokes, struct tp_error *err);

/* Plans the strokes of the hands simulated again from the records (their
 * leads included); a hand whose target this changes is handed over from its
 * present target (engine_hand_over). */
int tp_engine_replan(struct engine *e, struct tp_error *err);

/* Hands a hand's target over to the plan from the target it had at the last
 * step, moving on as it moved and slowing down (HANDOVER_DECAY_S). */
void tp_engine_hand_over(struct engine *e, enum tp_hand hand);

/* One physics step (substeps near the head), then the watchdog. */
void tp_engine_step(struct engine *e);

/* Steps until end_s, dropping the events (a shadow engine's run); gives up,
 * cancelled, when e->cancel says so. */
void tp_engine_run_until(struct engine *e, double end_s);

/* No planned motion left. */
int tp_engine_idle(const struct engine *e);

/* Both hands idle and settled (tp_simulation_skip_at_rest). */
int tp_engine_at_rest(const struct engine *e);

/* Queues an event for tp_simulation_next_event (the oldest goes when full). */
void tp_engine_push_event(struct engine *e, const struct tp_event *event);

/* ---- simulation_live.c */

/* No live stroke, every slot free. */
void tp_live_clear(struct engine *e);

/* A live stroke (its record, impact and lead set) for the planner, in its
 * turn. Returns 0, or -1 with err when TP_LIVE_STROKES_MAX are unresolved. */
int tp_live_add(struct engine *e, const struct stroke_record *record, int id,
                struct tp_error *err);

/* Live strokes waiting or planned and not yet struck. */
int tp_live_unresolved(const struct engine *e);

/* Once a step: strokes due go to the planner, strokes struck or missed are
 * done (a TP_EVENT_HIT_UNPLAYED for those missed), old records freed. */
void tp_live_step(struct engine *e);

/* hand_planned_until_s from the score's strokes and the planned live ones
 * (after the score's strokes changed). */
void tp_live_note_strokes(struct engine *e);

/* The planned live strokes added to the planner again (after it forgot
 * everything). */
int tp_live_replan(struct engine *e, struct tp_error *err);

/* Every unresolved live stroke dropped (the planner keeps those planned:
 * replan). Returns how many were dropped. */
int tp_live_cancel(struct engine *e);
/* Cancels the live stroke of that id if it is waiting or planned (the
 * caller replans); 1 when it was, else 0. */
int tp_live_cancel_id(struct engine *e, int id);

/* The hand's strokes (score and live, not cancelled) whose impacts come
 * nearest before t_s (at or before) and after it; NULL when none. */
void tp_live_neighbours(struct engine *e, enum tp_hand hand, double t_s,
                        const struct stroke_record **before,
                        const struct stroke_record **after);

/* The record a contact reference names, or NULL; the references of all
 * records are tp_engine_record_ref(e, 0 .. tp_engine_record_count(e) - 1);
 * the live hit id of a reference, -1 for a score stroke. */
struct stroke_record *tp_engine_record(struct engine *e, int ref);
int tp_engine_record_count(const struct engine *e);
int tp_engine_record_ref(const struct engine *e, int index);
int tp_engine_record_id(struct engine *e, int ref);

/* ---- simulation_contacts.c */

/* A contact report of the drum turned into an event of its stroke's note. */
void tp_engine_contact(struct engine *e, const struct tp_contact_report *c);

/* ---- simulation_leads.c */

/* A shadow engine like model (its grip, performer, gains and set) with room
 * for count score strokes, polling cancel (may be NULL); NULL with err. */
struct engine *tp_sim_shadow_new(const struct tp_simulation_config *config,
                                 const struct engine *model, int count,
                                 const struct tp_cancel *cancel, struct tp_error *err);

/* Adds to each record's lead how far before its onset its planned tip
 * first reaches the head, planned in shadow from the ready pose at start_s
 * (the first estimate of tp_sim_calibrate_leads). Returns 0, or -1 with err. */
int tp_sim_kinematic_leads(struct engine *shadow, struct stroke_record *records, int count,
                           double start_s, struct tp_error *err);

/* Plays records in shadow from the ready pose at start_s until end_s; the
 * strokes as played (struck, struck_s, struck_force_n) are then in
 * shadow->strokes. Returns 0, or -1 with err (a plan refused, cancelled). */
int tp_sim_shadow_play(struct engine *shadow, const struct stroke_record *records, int count,
                       double start_s, double end_s, struct tp_error *err);

/* Finds the leads of the strokes in records: from the plan's kinematics,
 * then by playing them `passes` times in a shadow engine like model from
 * the ready pose at start_s until end_s. cancel may be NULL. */
int tp_sim_calibrate_leads(const struct tp_simulation_config *config,
                           const struct engine *model, struct stroke_record *records, int count,
                           double start_s, double end_s, int passes,
                           const struct tp_cancel *cancel, struct tp_error *err);

/* The latest impact of the records, s. */
double tp_sim_last_onset_s(const struct stroke_record *records, int count);

/* The live leads of engine e, measured in a shadow engine. */
int tp_sim_measure_live_leads(const struct tp_simulation_config *config, const struct engine *e,
                              struct live_leads *leads, const struct tp_cancel *cancel,
                              struct tp_error *err);

/* The lead of a live stroke at tempo_bpm. */
double tp_sim_live_lead_s(const struct live_leads *leads, enum tp_variation variation,
                          enum tp_dynamic dynamic, double tempo_bpm);

/* ---- simulation_rolls.c */

/* Sets the speed trim of each roll stroke in records (played by a shadow
 * engine like model from the ready pose at start_s) so that it strikes as
 * hard as a single legato stroke of its dynamic, hand, drum and spot; a
 * score without rolls is left as it is. Leaves the leads alone. */
int tp_sim_match_rolls(const struct tp_simulation_config *config, const struct engine *model,
                       struct stroke_record *records, int count, double start_s,
                       const struct tp_cancel *cancel, struct tp_error *err);

/* ---- simulation.c */

/* The ready stance of sim, if on, given to its engine's planner (after the
 * engine was replaced), the hands handed over to it from where they are. */
void tp_sim_apply_stance(struct tp_simulation *sim);

/* The strokes of a score, each note's impact at offset_s + its onset. */
int tp_sim_score_strokes(const struct tp_simulation *sim, const struct tp_score *score,
                         double offset_s, struct stroke_record *records, struct tp_error *err);

#endif
