/* simulation.c — the virtual percussionist's clocked loop; see simulation.h.
 *
 * In: a score or live hits, and one call per physics step. Out: impact
 * events, tips, angles, poses. The paper's Figure 1 from the planner to the
 * impact features: planner (targets) -> control (stable PD servos) -> body
 * (ODE) -> drum (contacts), sections 3.2 and 3.3.
 *
 * Timing. The planner puts a unit's impact frame at impact_s - lead_s. The
 * units aim below the head (stroke_model.h), so the stick meets the head
 * before the impact frame; the servos, with their inverse-dynamics
 * feed-forward, add a tracking lag of a fraction of a millisecond. When a
 * score is loaded, each note's lead is first taken from the plan's
 * kinematics (when the planned tip reaches the head); config.lead_passes
 * passes of a shadow engine, playing the score from the same state, then
 * correct each note's lead by its primary contact's error (deterministic:
 * the same score gives the same leads). Live hits use a table of leads by
 * variation and dynamic, measured the same way, with one pass, on isolated
 * strokes at 90 bpm (tp_simulation_prepare_live). The planner stretches a
 * unit's time with the beat, so the part of the lead from the unit's
 * kinematics grows with the beat period while the servos' lag does not: a
 * second, slower mf stroke of each variation gives the lead's slope against
 * the period, and a live hit at another tempo takes its lead on that line.
 *
 * Contacts are attached to notes: a contact's note is the hand's stroke
 * whose impact is nearest its onset (within NOTE_WINDOW_S); the first
 * contact of a stroke is its primary, the later ones are rebounds (primary
 * 0). A stray contact, further from every impact, is a rebound of the
 * hand's latest stroke (note -1 and primary 0 only before any stroke). While a tip is on the
 * head the step is cut into substeps and the arm's inertial feed-forward is
 * dropped: the head, not the arm, stops the stick.
 *
 * Gains set by hand (tp_simulation_set_gains) drive their joint by the
 * paper's explicit law without feed-forward (control.h), so that the
 * paper's Figure 6 can be reproduced; tp_simulation_auto_gains restores the
 * automatic, feed-forward controller.
 */
#include "simulation.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "body.h"
#include "control.h"
#include "drum.h"
#include "planner.h"

#define EVENT_CAPACITY 256
#define LIVE_STROKE_CAPACITY 64
/* How long the target is blended from a held pose into the plan after a
 * reset or a change of plan, s. */
#define HANDOVER_S 0.3
/* Watchdog limits: speeds no arm reaches, a tip deep through the head. */
#define WATCHDOG_LINEAR_MPS 60.0
#define WATCHDOG_ANGULAR_RPS 600.0
#define WATCHDOG_DEPTH_M 0.05
/* No joint of an arm makes more than a few hundred N m (shoulder ~100). */
#define WATCHDOG_TORQUE_NM 2000.0
/* Near the head the step is cut into substeps, so that a 3-8 ms contact is
 * resolved by a dozen or more ODE steps (its peak force, duration and
 * impulse then do not depend on where in a 1 ms step it began). */
#define CONTACT_SUBSTEPS 4
#define CONTACT_MARGIN_M 0.0005
/* A contact further than this from every stroke's impact is a stray: a
 * rebound (primary 0) of the hand's latest stroke. */
#define NOTE_WINDOW_S 0.25
/* Lead calibration: passes over the score, and the error that ends them. */
#define LIVE_CALIBRATION_PASSES 1
#define MAX_LEAD_PASSES 8
#define KINEMATIC_WINDOW_S 0.15
#define CALIBRATION_TOLERANCE_S 0.0002
/* Live leads are measured at this tempo, and their slope against the beat
 * period from one more mf stroke at the slower one; a hand's strokes are
 * this far apart at 90 bpm (further apart in proportion at slower tempi). */
#define LIVE_CALIBRATION_BPM 90.0
#define LIVE_SLOPE_BPM 45.0
#define LIVE_CALIBRATION_GAP_S 1.5

/* Live leads: at LIVE_CALIBRATION_BPM by variation and dynamic, and their
 * change per second of beat period by variation. */
struct live_leads {
    double at_calibration_s[TP_VARIATION_COUNT][TP_DYNAMIC_COUNT];
    double per_period_s[TP_VARIATION_COUNT];
};

struct stroke_record {
    struct tp_stroke stroke;
    double onset_s;        /* when the impact is due (= stroke.impact_s) */
    int struck;            /* its primary contact happened */
    double struck_s;       /* that contact's onset */
};

struct engine {
    struct tp_skeleton skeleton;
    enum tp_grip grip;
    int performer;
    unsigned hand_mask;      /* the hands simulated (config.hand_mask) */
    struct tp_body *body;
    struct tp_drum *drum;
    struct tp_planner *planner;
    struct tp_arm_gains gains[TP_HAND_COUNT], auto_gains[TP_HAND_COUNT];
    double ready_q[TP_HAND_COUNT][TP_ARM_DOF];
    double time_s, step_s;
    double previous_velocity[TP_HAND_COUNT][TP_ARM_DOF];
    double handover_q[TP_HAND_COUNT][TP_ARM_DOF];
    double handover_from_s;
    struct stroke_record *strokes;
    int stroke_count, stroke_capacity, live_first, live_next;
    int contact_stroke[TP_HAND_COUNT]; /* the stroke of the current contact, -1 */
    int contact_primary[TP_HAND_COUNT];
    struct tp_event events[EVENT_CAPACITY];
    int event_head, event_count;
    struct tp_simulation_stats stats;
    const struct tp_cancel *cancel; /* polled by engine_run_until; NULL none */
    int cancelled;                  /* engine_run_until gave up on cancel */
};

struct tp_simulation {
    struct tp_simulation_config config;
    struct engine *engine;
    double score_end_s;
    int live_ready;
    struct live_leads live;
    int pending_grip;
    enum tp_grip next_grip;
    int skip_at_rest;      /* tp_simulation_skip_at_rest */
};

static double seconds_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* ---- the engine: body, drum, servos and planner of one grip ------------ */

static void engine_auto_gains(struct engine *e)
{
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        struct tp_arm_state state;
        tp_body_read(e->body, (enum tp_hand)h, &state);
        tp_control_auto_gains(&state, e->grip, &e->auto_gains[h]);
        e->gains[h] = e->auto_gains[h];
    }
}

static void engine_free(struct engine *e)
{
    if (!e)
        return;
    tp_drum_free(e->drum);
    tp_body_free(e->body);
    tp_planner_free(e->planner);
    free(e->strokes);
    free(e);
}

static int engine_simulates(const struct engine *e, int hand)
{
    return (e->hand_mask >> hand) & 1u;
}

static void engine_hold_ready(struct engine *e)
{
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        memcpy(e->handover_q[h], e->ready_q[h], sizeof e->ready_q[h]);
        memset(e->previous_velocity[h], 0, sizeof e->previous_velocity[h]);
        e->contact_stroke[h] = -1;
    }
    e->handover_from_s = e->time_s;
}

static struct engine *engine_new(const struct tp_simulation_config *config, enum tp_grip grip,
                                 int performer)
{
    struct engine *e = calloc(1, sizeof *e);
    if (!e)
        return NULL;
    e->grip = grip;
    e->performer = performer;
    e->hand_mask = config->hand_mask;
    e->step_s = 1.0 / config->rate_hz;
    e->planner = tp_planner_new(config->db, performer, grip, config->head_radius_m);
    struct tp_drum_config drum_config;
    tp_drum_config_default(&drum_config);
    drum_config.radius_m = config->head_radius_m;
    e->drum = tp_drum_new(&drum_config);
    if (!e->planner || !e->drum) {
        engine_free(e);
        return NULL;
    }
    e->skeleton = *tp_planner_skeleton(e->planner);
    struct tp_arm_target ready[TP_HAND_COUNT];
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        tp_planner_sample(e->planner, (enum tp_hand)h, -1e9, &ready[h]);
        memcpy(e->ready_q[h], ready[h].angle_rad, sizeof ready[h].angle_rad);
    }
    e->body = tp_body_new(&e->skeleton, (const double(*)[TP_ARM_DOF])e->ready_q);
    if (!e->body) {
        engine_free(e);
        return NULL;
    }
    for (int h = 0; h < TP_HAND_COUNT; h++)
        tp_body_set_arm_enabled(e->body, (enum tp_hand)h, engine_simulates(e, h));
    engine_auto_gains(e);
    engine_hold_ready(e);
    return e;
}

/* Back to the ready pose at rest at time t_s, with no strokes. */
static void engine_restart(struct engine *e, double t_s)
{
    tp_planner_forget(e->planner, INFINITY);
    tp_body_reset(e->body, (const double(*)[TP_ARM_DOF])e->ready_q);
    tp_drum_clear(e->drum);
    e->time_s = t_s;
    e->stroke_count = e->live_first = e->live_next = 0;
    e->event_count = e->event_head = 0;
    engine_hold_ready(e);
    e->handover_from_s = t_s - HANDOVER_S;
}

static void push_event(struct engine *e, const struct tp_event *event)
{
    if (e->event_count == EVENT_CAPACITY) {
        e->event_head = (e->event_head + 1) % EVENT_CAPACITY;
        e->event_count--;
    }
    e->events[(e->event_head + e->event_count) % EVENT_CAPACITY] = *event;
    e->event_count++;
}

/* ---- one step ----------------------------------------------------------- */

static double smooth_step(double x, double *slope)
{
    if (x <= 0 || x >= 1) {
        *slope = 0;
        return x <= 0 ? 0.0 : 1.0;
    }
    *slope = 6.0 * x * (1.0 - x);
    return x * x * (3.0 - 2.0 * x);
}

/* The servo targets of a hand for t_s, the end of a step of h_s: the plan,
 * blended in from the held pose after a handover. */
static void engine_target(struct engine *e, enum tp_hand hand, double t_s, double h_s,
                          struct tp_arm_target_step *out)
{
    struct tp_arm_target plan;
    tp_planner_sample(e->planner, hand, t_s, &plan);
    double slope, w = smooth_step((t_s - e->handover_from_s) / HANDOVER_S, &slope);
    double rate = slope / HANDOVER_S;
    for (int d = 0; d < TP_ARM_DOF; d++) {
        double held = e->handover_q[hand][d], difference = plan.angle_rad[d] - held;
        out->angle_rad[d] = held + w * difference;
        out->velocity_rps[d] = w * plan.velocity_rps[d] + rate * difference;
        out->acceleration_rps2[d] = (out->velocity_rps[d] - e->previous_velocity[hand][d]) / h_s;
        e->previous_velocity[hand][d] = out->velocity_rps[d];
    }
}

/* The hand's stroke whose impact is nearest t_s, within NOTE_WINDOW_S, or
 * -1. */
static int nearest_stroke(const struct engine *e, enum tp_hand hand, double t_s)
{
    int best = -1;
    double best_gap = NOTE_WINDOW_S;
    for (int i = 0; i < e->stroke_count; i++) {
        const struct stroke_record *r = &e->strokes[i];
        double gap = fabs(r->onset_s - t_s);
        if (r->stroke.hand == hand && gap < best_gap) {
            best = i;
            best_gap = gap;
        }
    }
    return best;
}

/* The hand's stroke with the latest impact due at or before t_s, or -1. */
static int latest_stroke(const struct engine *e, enum tp_hand hand, double t_s)
{
    int best = -1;
    for (int i = 0; i < e->stroke_count; i++) {
        const struct stroke_record *r = &e->strokes[i];
        if (r->stroke.hand == hand && r->onset_s <= t_s &&
            (best < 0 || r->onset_s > e->strokes[best].onset_s))
            best = i;
    }
    return best;
}

static void fill_impact(const struct tp_contact_report *c, int note, int primary,
                        struct tp_impact *out)
{
    out->time_s = c->onset_s;
    out->hand = c->hand;
    out->note = note;
    out->primary = primary;
    out->x_m = c->x_m;
    out->y_m = c->y_m;
    out->r = c->r;
    out->theta_rad = c->theta_rad;
    out->velocity_mps = c->velocity_mps;
    out->force_n = c->force_n;
    out->contact_ms = c->contact_ms;
    out->impulse_ns = c->impulse_ns;
}

static void engine_contact(struct engine *e, const struct tp_contact_report *c)
{
    enum tp_hand h = c->hand;
    struct tp_event event;
    memset(&event, 0, sizeof event);
    if (c->kind == TP_CONTACT_PEAK) {
        int s = nearest_stroke(e, h, c->onset_s);
        e->contact_primary[h] = s >= 0 && !e->strokes[s].struck;
        if (s < 0)
            s = latest_stroke(e, h, c->onset_s);
        e->contact_stroke[h] = s;
        if (e->contact_primary[h]) {
            e->strokes[s].struck = 1;
            e->strokes[s].struck_s = c->onset_s;
        }
        event.kind = TP_EVENT_IMPACT;
    } else {
        event.kind = TP_EVENT_CONTACT_END;
    }
    int s = e->contact_stroke[h];
    fill_impact(c, s >= 0 ? e->strokes[s].stroke.note : -1, e->contact_primary[h],
                &event.impact);
    push_event(e, &event);
}

/* Back to the ready pose at rest, with a TP_EVENT_WATCHDOG saying why. */
static void engine_reset_body(struct engine *e, const char *why)
{
    struct tp_event event;
    memset(&event, 0, sizeof event);
    event.kind = TP_EVENT_WATCHDOG;
    event.impact.time_s = e->time_s;
    event.impact.note = -1;
    snprintf(event.message, sizeof event.message, "%.3f s: %s; body reset to the ready pose",
             e->time_s, why);
    push_event(e, &event);
    tp_body_reset(e->body, (const double(*)[TP_ARM_DOF])e->ready_q);
    tp_drum_clear(e->drum);
    engine_hold_ready(e);
    e->stats.watchdog_resets++;
}

/* NaN, runaway speeds, a tip deep through the head: back to a safe pose. */
static void engine_watchdog(struct engine *e)
{
    double linear, angular;
    tp_body_max_speed(e->body, &linear, &angular);
    double depth = fmax(tp_drum_penetration_m(e->drum, TP_LEFT),
                        tp_drum_penetration_m(e->drum, TP_RIGHT));
    if (!isfinite(linear) || !isfinite(angular))
        engine_reset_body(e, "the body's state is not finite");
    else if (linear > WATCHDOG_LINEAR_MPS || angular > WATCHDOG_ANGULAR_RPS)
        engine_reset_body(e, "a segment moves faster than an arm can");
    else if (depth > WATCHDOG_DEPTH_M)
        engine_reset_body(e, "a mallet went deep through the head");
}

static int torques_sane(const double torque_nm[TP_ARM_DOF])
{
    for (int d = 0; d < TP_ARM_DOF; d++)
        if (!(fabs(torque_nm[d]) <= WATCHDOG_TORQUE_NM))
            return 0;
    return 1;
}

/* One step of length h_s: servos, contacts, dWorldStep. */
static void engine_substep(struct engine *e, double h_s)
{
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        struct tp_arm_target_step target;
        struct tp_arm_state state;
        double torque[TP_ARM_DOF];
        if (!engine_simulates(e, h))
            continue;
        engine_target(e, (enum tp_hand)h, e->time_s + h_s, h_s, &target);
        if (tp_drum_penetration_m(e->drum, (enum tp_hand)h) > 0)
            memset(target.acceleration_rps2, 0, sizeof target.acceleration_rps2);
        tp_body_read(e->body, (enum tp_hand)h, &state);
        tp_control_torques(&e->gains[h], &state, &target, h_s, torque);
        if (!torques_sane(torque)) {
            engine_reset_body(e, "a servo torque is not finite or beyond any muscle's");
            return;
        }
        tp_body_apply(e->body, (enum tp_hand)h, &state, torque);
    }
    tp_drum_collide(e->drum, e->body, e->time_s, h_s, e->hand_mask);
    double physics_started = seconds_now();
    tp_body_step(e->body, h_s);
    e->stats.physics_s += seconds_now() - physics_started;
    struct tp_contact_report reports[TP_DRUM_MAX_REPORTS];
    int n = tp_drum_after_step(e->drum, h_s, reports);
    for (int i = 0; i < n; i++)
        engine_contact(e, &reports[i]);
}

/* Whether a tip touches the head or may reach it within the next step. */
static int near_head(const struct engine *e)
{
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        double tip[3], velocity[3];
        if (!engine_simulates(e, h))
            continue;
        tp_body_tip(e->body, (enum tp_hand)h, tip, velocity);
        double gap_m = tip[2] - TP_MALLET_RADIUS_M;
        if (gap_m < CONTACT_MARGIN_M + 1.5 * e->step_s * fmax(-velocity[2], 0.0))
            return 1;
    }
    return 0;
}

static void engine_step(struct engine *e)
{
    double started = seconds_now(), physics_before = e->stats.physics_s;
    double start_s = e->time_s;
    int substeps = near_head(e) ? CONTACT_SUBSTEPS : 1;
    for (int i = 0; i < substeps; i++) {
        engine_substep(e, e->step_s / substeps);
        e->time_s = start_s + e->step_s * (i + 1) / substeps;
    }
    e->time_s = start_s + e->step_s;
    engine_watchdog(e);
    e->stats.steps++;
    e->stats.control_s += (seconds_now() - started) - (e->stats.physics_s - physics_before);
}

/* ---- strokes ------------------------------------------------------------ */

static int engine_reserve(struct engine *e, int score_strokes, struct tp_error *err)
{
    int capacity = score_strokes + LIVE_STROKE_CAPACITY;
    if (capacity > e->stroke_capacity) {
        struct stroke_record *grown = realloc(e->strokes, capacity * sizeof *grown);
        if (!grown)
            return tp_error_set(err, "", 0, 0, "out of memory for %d strokes", capacity);
        e->strokes = grown;
        e->stroke_capacity = capacity;
    }
    return 0;
}

/* Plans the strokes of the hands simulated again from the records (their
 * leads included), with the target handed over from the body's present
 * pose. */
static int engine_replan(struct engine *e, struct tp_error *err)
{
    tp_planner_forget(e->planner, INFINITY);
    for (int i = 0; i < e->stroke_count; i++)
        if (engine_simulates(e, e->strokes[i].stroke.hand) &&
            tp_planner_add_stroke(e->planner, &e->strokes[i].stroke, err) != 0)
            return -1;
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        struct tp_arm_state state;
        tp_body_read(e->body, (enum tp_hand)h, &state);
        memcpy(e->handover_q[h], state.angle_rad, sizeof state.angle_rad);
    }
    e->handover_from_s = e->time_s;
    return 0;
}

/* Steps between two polls of the engine's cancel callback. */
#define CANCEL_POLL_STEPS 64

static void engine_run_until(struct engine *e, double end_s)
{
    for (long i = 0; e->time_s < end_s; i++) {
        if (e->cancel && e->cancel->cancelled && i % CANCEL_POLL_STEPS == 0 &&
            e->cancel->cancelled(e->cancel->user)) {
            e->cancelled = 1;
            return;
        }
        engine_step(e);
        e->event_count = e->event_head = 0;
    }
}

/* Corrects each stroke's lead by its primary contact's error; returns the
 * largest error, s. */
static double correct_leads(struct engine *shadow, struct stroke_record *records, int count)
{
    double worst = 0;
    for (int i = 0; i < count; i++) {
        const struct stroke_record *played = &shadow->strokes[i];
        if (!played->struck)
            continue;
        double error = played->struck_s - played->onset_s;
        records[i].stroke.lead_s += error;
        worst = fmax(worst, fabs(error));
    }
    return worst;
}

/* When the planned tip of a stroke first reaches the head, searched from
 * KINEMATIC_WINDOW_S before its onset (1 ms samples, interpolated); the
 * onset itself when it never does. */
static double planned_contact_s(const struct engine *e, const struct stroke_record *r)
{
    double previous_gap = INFINITY;
    for (double t = r->onset_s - KINEMATIC_WINDOW_S; t < r->onset_s + KINEMATIC_WINDOW_S;
         t += 0.001) {
        struct tp_arm_target target;
        struct tp_arm_pose pose;
        tp_planner_sample(e->planner, r->stroke.hand, t, &target);
        tp_arm_fk(&e->skeleton, r->stroke.hand, target.angle_rad, &pose);
        double gap = pose.tip_m[2] - TP_MALLET_RADIUS_M;
        if (gap <= 0 && previous_gap > 0 && isfinite(previous_gap))
            return t - 0.001 * gap / (gap - previous_gap);
        previous_gap = gap;
    }
    return r->onset_s;
}

/* First estimate of the leads from the plan alone: a unit aims below the
 * head, so its tip reaches the head before the impact frame. */
static int kinematic_leads(struct engine *shadow, struct stroke_record *records, int count,
                           struct tp_error *err)
{
    memcpy(shadow->strokes, records, count * sizeof *records);
    shadow->stroke_count = count;
    if (engine_replan(shadow, err) != 0)
        return -1;
    for (int i = 0; i < count; i++)
        if (engine_simulates(shadow, records[i].stroke.hand))
            records[i].stroke.lead_s +=
                planned_contact_s(shadow, &records[i]) - records[i].onset_s;
    return 0;
}

/* Finds the leads of the strokes in records: from the plan's kinematics,
 * then by playing them in a shadow engine from the ready pose at start_s
 * (see the header comment). */
static int calibrate_leads_cancellable(const struct tp_simulation_config *config,
                                       const struct engine *model,
                                       struct stroke_record *records, int count,
                                       double start_s, double end_s, int passes,
                                       const struct tp_cancel *cancel, struct tp_error *err)
{
    struct engine *shadow = engine_new(config, model->grip, model->performer);
    if (!shadow || engine_reserve(shadow, count, err) != 0) {
        engine_free(shadow);
        return tp_error_set(err, "", 0, 0, "out of memory calibrating the strokes");
    }
    memcpy(shadow->gains, model->gains, sizeof shadow->gains);
    shadow->cancel = cancel;
    engine_restart(shadow, start_s);
    int status = kinematic_leads(shadow, records, count, err);
    for (int pass = 0; pass < passes && status == 0; pass++) {
        engine_restart(shadow, start_s);
        memcpy(shadow->strokes, records, count * sizeof *records);
        shadow->stroke_count = count;
        status = engine_replan(shadow, err);
        if (status == 0) {
            engine_run_until(shadow, end_s);
            if (shadow->cancelled) {
                status = tp_error_set(err, "", 0, 0, "the stroke calibration was cancelled");
                break;
            }
            if (correct_leads(shadow, records, count) < CALIBRATION_TOLERANCE_S)
                break;
        }
    }
    engine_free(shadow);
    return status;
}

static int calibrate_leads(const struct tp_simulation_config *config,
                           const struct engine *model, struct stroke_record *records,
                           int count, double start_s, double end_s, int passes,
                           struct tp_error *err)
{
    return calibrate_leads_cancellable(config, model, records, count, start_s, end_s, passes,
                                       NULL, err);
}

/* ---- life cycle --------------------------------------------------------- */

void tp_simulation_config_default(struct tp_simulation_config *config,
                                  const struct tp_gesture_db *db)
{
    memset(config, 0, sizeof *config);
    config->rate_hz = 1000.0;
    config->head_radius_m = 0.33; /* DESIGN.md */
    config->db = db;
    config->performer = 0;
    config->grip = TP_GERMAN;
    config->seed = 0;
    config->kinematic = 0;
    config->lead_passes = 0;
    config->hand_mask = (1u << TP_HAND_COUNT) - 1;
}

static int check_config(const struct tp_simulation_config *config, struct tp_error *err)
{
    if (config->kinematic)
        return tp_error_set(err, "", 0, 0,
                            "the simulation has no kinematic mode: the plan alone is "
                            "rendered from the planner (timpanistd render --kinematic)");
    if (!config->db || config->db->performer_count <= 0)
        return tp_error_set(err, "", 0, 0, "expected a gesture database with performers");
    if (config->performer < 0 || config->performer >= config->db->performer_count)
        return tp_error_set(err, "", 0, 0, "performer %d: expected 0..%d", config->performer,
                            config->db->performer_count - 1);
    if (!(config->rate_hz >= TP_SIMULATION_RATE_MIN_HZ &&
          config->rate_hz <= TP_SIMULATION_RATE_MAX_HZ))
        return tp_error_set(err, "", 0, 0,
                            "physics rate %g Hz: expected %g to %g Hz (a step of "
                            "2 ms or less keeps a contact over several steps)",
                            config->rate_hz, TP_SIMULATION_RATE_MIN_HZ,
                            TP_SIMULATION_RATE_MAX_HZ);
    if (config->lead_passes < 0 || config->lead_passes > MAX_LEAD_PASSES)
        return tp_error_set(err, "", 0, 0, "lead passes %d: expected 0 to %d",
                            config->lead_passes, MAX_LEAD_PASSES);
    if (config->hand_mask == 0 || config->hand_mask >= (1u << TP_HAND_COUNT))
        return tp_error_set(err, "", 0, 0,
                            "hand mask %u: expected 1 (left), 2 (right) or 3 (both)",
                            config->hand_mask);
    if (!(config->head_radius_m > 0.1 && config->head_radius_m < 0.6))
        return tp_error_set(err, "", 0, 0, "head radius %g m: expected 0.1 to 0.6 m",
                            config->head_radius_m);
    return 0;
}

struct tp_simulation *tp_simulation_new(const struct tp_simulation_config *config,
                                        struct tp_error *err)
{
    if (check_config(config, err) != 0)
        return NULL;
    struct tp_simulation *sim = calloc(1, sizeof *sim);
    if (!sim) {
        tp_error_set(err, "", 0, 0, "out of memory");
        return NULL;
    }
    sim->config = *config;
    sim->score_end_s = -1;
    sim->engine = engine_new(config, config->grip, config->performer);
    if (!sim->engine || engine_reserve(sim->engine, 0, err) != 0) {
        tp_error_set(err, "", 0, 0, "cannot build the body for performer %d (%s grip): the "
                     "gesture database has no unit to take its ready pose from",
                     config->performer, tp_grip_name(config->grip));
        tp_simulation_free(sim);
        return NULL;
    }
    return sim;
}

void tp_simulation_free(struct tp_simulation *sim)
{
    if (!sim)
        return;
    engine_free(sim->engine);
    free(sim);
}

int tp_simulation_prepare_thread(struct tp_error *err)
{
    if (tp_body_prepare_thread() != 0)
        return tp_error_set(err, "", 0, 0, "out of memory for the physics on a thread");
    return 0;
}

double tp_simulation_time_s(const struct tp_simulation *sim)
{
    return sim->engine->time_s;
}

double tp_simulation_step_s(const struct tp_simulation *sim)
{
    return sim->engine->step_s;
}

static int engine_idle(const struct engine *e)
{
    return tp_planner_end_s(e->planner) < e->time_s;
}

/* Replaces the engine by one of another grip or performer, at the same time
 * and with the hands at ready. */
static int rebuild_engine(struct tp_simulation *sim, enum tp_grip grip, int performer,
                          struct tp_error *err)
{
    struct engine *e = engine_new(&sim->config, grip, performer);
    if (!e || engine_reserve(e, 0, err) != 0) {
        engine_free(e);
        return tp_error_set(err, "", 0, 0,
                            "cannot build the body for performer %d with the %s grip",
                            performer, tp_grip_name(grip));
    }
    engine_restart(e, sim->engine->time_s);
    e->stats = sim->engine->stats;
    engine_free(sim->engine);
    sim->engine = e;
    sim->live_ready = 0;
    return 0;
}

/* Below these speeds a settled body counts as at rest, m/s and rad/s. */
#define REST_LINEAR_MPS 1e-4
#define REST_ANGULAR_RPS 1e-3

/* Both hands idle and settled (tp_simulation_skip_at_rest). */
static int engine_at_rest(const struct engine *e)
{
    if (!engine_idle(e) || e->time_s < e->handover_from_s + HANDOVER_S || near_head(e))
        return 0;
    double linear, angular;
    tp_body_max_speed(e->body, &linear, &angular);
    return linear < REST_LINEAR_MPS && angular < REST_ANGULAR_RPS;
}

void tp_simulation_skip_at_rest(struct tp_simulation *sim, int on)
{
    sim->skip_at_rest = on != 0;
}

void tp_simulation_step(struct tp_simulation *sim)
{
    if (sim->pending_grip && engine_idle(sim->engine) &&
        rebuild_engine(sim, sim->next_grip, sim->engine->performer, NULL) == 0)
        sim->pending_grip = 0;
    struct engine *e = sim->engine;
    if (sim->skip_at_rest && engine_at_rest(e)) {
        e->time_s += e->step_s;
        e->stats.steps++;
        return;
    }
    engine_step(e);
}

int tp_simulation_next_event(struct tp_simulation *sim, struct tp_event *out)
{
    struct engine *e = sim->engine;
    if (e->event_count == 0)
        return 0;
    *out = e->events[e->event_head];
    e->event_head = (e->event_head + 1) % EVENT_CAPACITY;
    e->event_count--;
    return 1;
}

/* ---- scores ------------------------------------------------------------- */

/* The strokes of a score, each note's impact at offset_s + its onset. */
static int score_strokes(const struct tp_simulation *sim, const struct tp_score *score,
                         double offset_s, struct stroke_record *records,
                         struct tp_error *err)
{
    const struct tp_score_note *first = &score->notes[0];
    for (int n = 0; n < score->note_count; n++) {
        const struct tp_score_note *note = &score->notes[n];
        if (note->grip != first->grip || note->performer != first->performer)
            return tp_error_set(err, "", note->line, 1,
                                "note %d: the grip or performer changes within the score; "
                                "expected one grip and one performer per score", note->index);
        const struct tp_gesture_unit *unit =
            tp_gesture_db_find(sim->config.db, note->grip, note->variation, note->location,
                               note->performer);
        if (!unit)
            return tp_error_set(err, "", note->line, 1,
                                "note %d: the gesture database has no %s %s %s unit",
                                note->index, tp_grip_name(note->grip),
                                tp_variation_name(note->variation),
                                tp_location_name(note->location));
        struct stroke_record *r = &records[n];
        memset(r, 0, sizeof *r);
        r->stroke = (struct tp_stroke){
            .hand = note->hand,
            .unit = unit,
            .impact_s = offset_s + note->onset_s,
            .lead_s = 0.0,
            .tempo_bpm = note->tempo_bpm,
            .dynamic = note->dynamic,
            .target_r = tp_location_radius(note->location),
            .note = note->index,
        };
        r->onset_s = r->stroke.impact_s;
    }
    return 0;
}

static double last_onset_s(const struct stroke_record *records, int count)
{
    double last = -INFINITY;
    for (int i = 0; i < count; i++)
        last = fmax(last, records[i].onset_s);
    return last;
}

/* Puts the records in the engine and plans them from now on. */
static int engine_adopt(struct engine *e, const struct stroke_record *records, int count,
                        struct tp_error *err)
{
    if (engine_reserve(e, count, err) != 0)
        return -1;
    memcpy(e->strokes, records, count * sizeof *records);
    e->stroke_count = e->live_first = count;
    e->live_next = 0;
    for (int h = 0; h < TP_HAND_COUNT; h++)
        e->contact_stroke[h] = -1;
    return engine_replan(e, err);
}

int tp_simulation_play_score(struct tp_simulation *sim, const struct tp_score *score,
                             double offset_s, struct tp_error *err)
{
    if (!score || score->note_count <= 0) {
        tp_simulation_stop_score(sim);
        return 0;
    }
    const struct tp_score_note *first = &score->notes[0];
    struct engine *e = sim->engine;
    if ((first->grip != e->grip || first->performer != e->performer) &&
        rebuild_engine(sim, first->grip, first->performer, err) != 0)
        return -1;
    e = sim->engine;
    struct stroke_record *records = calloc(score->note_count, sizeof *records);
    if (!records)
        return tp_error_set(err, "", 0, 0, "out of memory for %d notes", score->note_count);
    int status = score_strokes(sim, score, offset_s, records, err);
    if (status == 0)
        status = calibrate_leads(&sim->config, e, records, score->note_count, e->time_s,
                                 last_onset_s(records, score->note_count) + 0.5,
                                 sim->config.lead_passes, err);
    if (status == 0)
        status = engine_adopt(e, records, score->note_count, err);
    free(records);
    sim->score_end_s = status == 0 ? tp_planner_end_s(e->planner) : -1;
    return status;
}

void tp_simulation_stop_score(struct tp_simulation *sim)
{
    struct engine *e = sim->engine;
    /* keep the strokes already past their impact, drop the rest */
    int kept = 0;
    for (int i = 0; i < e->stroke_count; i++)
        if (e->strokes[i].onset_s <= e->time_s)
            e->strokes[kept++] = e->strokes[i];
    e->stroke_count = e->live_first = kept;
    e->live_next = 0;
    engine_replan(e, NULL);
    sim->score_end_s = -1;
}

double tp_simulation_score_end_s(const struct tp_simulation *sim)
{
    return sim->score_end_s;
}

/* ---- live hits ---------------------------------------------------------- */

/* One isolated live stroke at t_s; its note number says which lead it measures. */
static void live_record(struct stroke_record *r, const struct tp_gesture_unit *unit,
                        enum tp_hand hand, double t_s, double tempo_bpm,
                        enum tp_dynamic dynamic, int note)
{
    memset(r, 0, sizeof *r);
    r->stroke = (struct tp_stroke){.hand = hand,
                                   .unit = unit,
                                   .impact_s = t_s,
                                   .tempo_bpm = tempo_bpm,
                                   .dynamic = dynamic,
                                   .target_r = tp_location_radius(TP_ONE_THIRD),
                                   .note = note};
    r->onset_s = t_s;
}

/* Isolated strokes of every variation and dynamic at LIVE_CALIBRATION_BPM
 * (notes v * TP_DYNAMIC_COUNT + d), then one mf stroke of each variation at
 * LIVE_SLOPE_BPM (notes LIVE_SLOPE_NOTE + v); hands alternating. */
#define LIVE_SLOPE_NOTE (TP_VARIATION_COUNT * TP_DYNAMIC_COUNT)
#define LIVE_RECORDS_MAX (LIVE_SLOPE_NOTE + TP_VARIATION_COUNT)
static int live_records(const struct tp_simulation *sim, const struct engine *e,
                        struct stroke_record *records, int *count)
{
    int n = 0;
    double t_s = e->time_s + 1.0;
    for (int slow = 0; slow < 2; slow++)
        for (int v = 0; v < TP_VARIATION_COUNT; v++)
            for (int d = slow ? TP_MF : 0; d < (slow ? TP_MF + 1 : TP_DYNAMIC_COUNT); d++) {
                const struct tp_gesture_unit *unit = tp_gesture_db_find(
                    sim->config.db, e->grip, (enum tp_variation)v, TP_ONE_THIRD, e->performer);
                if (!unit)
                    continue;
                double tempo_bpm = slow ? LIVE_SLOPE_BPM : LIVE_CALIBRATION_BPM;
                t_s += slow ? LIVE_CALIBRATION_GAP_S * LIVE_CALIBRATION_BPM / LIVE_SLOPE_BPM / 2
                            : 0.0;
                live_record(&records[n], unit, n % 2 ? TP_LEFT : TP_RIGHT, t_s, tempo_bpm,
                            (enum tp_dynamic)d,
                            slow ? LIVE_SLOPE_NOTE + v : v * TP_DYNAMIC_COUNT + d);
                t_s += slow ? 0.0 : LIVE_CALIBRATION_GAP_S / 2;
                n++;
            }
    *count = n;
    return n > 0 ? 0 : -1;
}

/* The live leads of engine e (see the header comment), measured in a
 * shadow engine. */
static int measure_live_leads(const struct tp_simulation_config *config, const struct engine *e,
                              struct live_leads *leads, const struct tp_cancel *cancel,
                              struct tp_error *err)
{
    const struct tp_simulation view = {.config = *config};
    struct stroke_record records[LIVE_RECORDS_MAX];
    int count = 0;
    if (live_records(&view, e, records, &count) != 0)
        return tp_error_set(err, "", 0, 0,
                            "the gesture database has no one_third unit for the %s grip",
                            tp_grip_name(e->grip));
    if (calibrate_leads_cancellable(config, e, records, count, e->time_s,
                                    last_onset_s(records, count) + 0.5,
                                    LIVE_CALIBRATION_PASSES, cancel, err) != 0)
        return -1;
    memset(leads, 0, sizeof *leads);
    for (int i = 0; i < count; i++) {
        int note = records[i].stroke.note;
        if (note < LIVE_SLOPE_NOTE)
            leads->at_calibration_s[note / TP_DYNAMIC_COUNT][note % TP_DYNAMIC_COUNT] =
                records[i].stroke.lead_s;
    }
    const double period_change_s = 60.0 / LIVE_SLOPE_BPM - 60.0 / LIVE_CALIBRATION_BPM;
    for (int i = 0; i < count; i++) {
        int v = records[i].stroke.note - LIVE_SLOPE_NOTE;
        if (v >= 0)
            leads->per_period_s[v] =
                (records[i].stroke.lead_s - leads->at_calibration_s[v][TP_MF]) / period_change_s;
    }
    return 0;
}

/* The lead of a live stroke at tempo_bpm. */
static double live_lead_s(const struct live_leads *leads, enum tp_variation variation,
                          enum tp_dynamic dynamic, double tempo_bpm)
{
    return leads->at_calibration_s[variation][dynamic] +
           leads->per_period_s[variation] * (60.0 / tempo_bpm - 60.0 / LIVE_CALIBRATION_BPM);
}

int tp_simulation_prepare_live(struct tp_simulation *sim, struct tp_error *err)
{
    if (sim->live_ready)
        return 0;
    if (measure_live_leads(&sim->config, sim->engine, &sim->live, NULL, err) != 0)
        return -1;
    sim->live_ready = 1;
    return 0;
}

static double live_latency_s(const struct tp_simulation *sim,
                             const struct tp_gesture_unit *unit, enum tp_variation variation,
                             enum tp_dynamic dynamic, double tempo_bpm)
{
    const struct engine *e = sim->engine;
    double lead = live_lead_s(&sim->live, variation, dynamic, tempo_bpm);
    double latency = tp_planner_preparation_s(e->planner, unit, tempo_bpm, dynamic) + lead;
    return fmax(latency, 0.0) + 2.0 * e->step_s;
}

double tp_simulation_hit_latency_s(const struct tp_simulation *sim,
                                   enum tp_variation variation, enum tp_dynamic dynamic,
                                   double tempo_bpm)
{
    const struct engine *e = sim->engine;
    if (variation < 0 || variation >= TP_VARIATION_COUNT || dynamic < 0 ||
        dynamic >= TP_DYNAMIC_COUNT)
        return -1.0;
    const struct tp_gesture_unit *unit = tp_gesture_db_find(
        sim->config.db, e->grip, variation, TP_ONE_THIRD, e->performer);
    return unit ? live_latency_s(sim, unit, variation, dynamic, tempo_bpm) : -1.0;
}

static int check_hit(const struct tp_hit *hit, struct tp_error *err)
{
    if (hit->hand != TP_LEFT && hit->hand != TP_RIGHT)
        return tp_error_set(err, "", 0, 0, "hit: expected the left or the right hand");
    if (hit->variation < 0 || hit->variation >= TP_VARIATION_COUNT ||
        hit->location < 0 || hit->location >= TP_LOCATION_COUNT || hit->dynamic < 0 ||
        hit->dynamic >= TP_DYNAMIC_COUNT)
        return tp_error_set(err, "", 0, 0, "hit: variation, location or dynamic out of range");
    if (!(hit->tempo_bpm >= 20.0 && hit->tempo_bpm <= 400.0))
        return tp_error_set(err, "", 0, 0, "hit: tempo %g bpm: expected 20 to 400",
                            hit->tempo_bpm);
    if (!isfinite(hit->impact_s) && !(hit->impact_s < 0))
        return tp_error_set(err, "", 0, 0, "hit: the impact time is not finite");
    return 0;
}

int tp_simulation_hit(struct tp_simulation *sim, const struct tp_hit *hit,
                      double *planned_impact_s, struct tp_error *err)
{
    if (check_hit(hit, err) != 0 || tp_simulation_prepare_live(sim, err) != 0)
        return -1;
    struct engine *e = sim->engine;
    const struct tp_gesture_unit *unit = tp_gesture_db_find(
        sim->config.db, e->grip, hit->variation, hit->location, e->performer);
    if (!unit)
        return tp_error_set(err, "", 0, 0, "hit: the gesture database has no %s %s %s unit",
                            tp_grip_name(e->grip), tp_variation_name(hit->variation),
                            tp_location_name(hit->location));
    double earliest = e->time_s +
                      live_latency_s(sim, unit, hit->variation, hit->dynamic, hit->tempo_bpm);
    double impact = hit->impact_s < 0 ? earliest : fmax(hit->impact_s, earliest);
    struct stroke_record *r =
        &e->strokes[e->live_first + e->live_next % LIVE_STROKE_CAPACITY];
    memset(r, 0, sizeof *r);
    r->stroke = (struct tp_stroke){.hand = hit->hand,
                                   .unit = unit,
                                   .impact_s = impact,
                                   .lead_s = live_lead_s(&sim->live, hit->variation, hit->dynamic,
                                                         hit->tempo_bpm),
                                   .tempo_bpm = hit->tempo_bpm,
                                   .dynamic = hit->dynamic,
                                   .target_r = tp_location_radius(hit->location),
                                   .note = -1};
    r->onset_s = impact;
    e->live_next++;
    int live_count = e->live_next < LIVE_STROKE_CAPACITY ? e->live_next : LIVE_STROKE_CAPACITY;
    e->stroke_count = e->live_first + live_count;
    tp_planner_forget(e->planner, e->time_s - 1.0);
    if (tp_planner_add_stroke(e->planner, &r->stroke, err) != 0)
        return -1;
    if (planned_impact_s)
        *planned_impact_s = impact;
    return 0;
}

/* ---- settings and state ------------------------------------------------- */

int tp_simulation_set_grip(struct tp_simulation *sim, enum tp_grip grip,
                           struct tp_error *err)
{
    if (grip != TP_GERMAN && grip != TP_FRENCH)
        return tp_error_set(err, "", 0, 0, "grip: expected german or french");
    sim->config.grip = grip;
    if (grip == sim->engine->grip) {
        sim->pending_grip = 0;
        return 0;
    }
    if (engine_idle(sim->engine))
        return rebuild_engine(sim, grip, sim->engine->performer, err);
    sim->pending_grip = 1;
    sim->next_grip = grip;
    return 0;
}

int tp_simulation_set_gains(struct tp_simulation *sim, const char *joint, double ks,
                            double kd, struct tp_error *err)
{
    int dof = -1;
    for (int d = 0; d < TP_ARM_DOF && joint; d++)
        if (strcmp(joint, tp_arm_dof_name((enum tp_arm_dof)d)) == 0)
            dof = d;
    if (dof < 0)
        return tp_error_set(err, "", 0, 0,
                            "gains: unknown joint \"%s\"; expected shoulder_z, shoulder_y, "
                            "shoulder_x, elbow_flex, forearm_roll, wrist_flex, wrist_dev, "
                            "grip_y or grip_z", joint ? joint : "");
    if (!(ks >= 0 && isfinite(ks)) || !(kd >= 0 && isfinite(kd)))
        return tp_error_set(err, "", 0, 0,
                            "gains of %s: expected finite ks >= 0 and kd >= 0, got %g, %g",
                            joint, ks, kd);
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        sim->engine->gains[h].ks[dof] = ks;
        sim->engine->gains[h].kd[dof] = kd;
        sim->engine->gains[h].hand_tuned[dof] = 1;
    }
    return 0;
}

void tp_simulation_auto_gains(struct tp_simulation *sim)
{
    memcpy(sim->engine->gains, sim->engine->auto_gains, sizeof sim->engine->gains);
}

void tp_simulation_tips(const struct tp_simulation *sim, double left_m[3], double right_m[3])
{
    tp_body_tip(sim->engine->body, TP_LEFT, left_m, NULL);
    tp_body_tip(sim->engine->body, TP_RIGHT, right_m, NULL);
}

void tp_simulation_angles(const struct tp_simulation *sim,
                          double angles_rad[TP_HAND_COUNT][TP_ARM_DOF])
{
    for (int h = 0; h < TP_HAND_COUNT; h++)
        tp_body_read_angles(sim->engine->body, (enum tp_hand)h, angles_rad[h]);
}

void tp_simulation_pose(const struct tp_simulation *sim,
                        struct tp_arm_pose pose[TP_HAND_COUNT])
{
    for (int h = 0; h < TP_HAND_COUNT; h++)
        tp_body_pose(sim->engine->body, (enum tp_hand)h, &pose[h]);
}

void tp_simulation_stats(const struct tp_simulation *sim, struct tp_simulation_stats *out)
{
    *out = sim->engine->stats;
}

enum tp_grip tp_simulation_grip(const struct tp_simulation *sim)
{
    return sim->engine->grip;
}

const struct tp_skeleton *tp_simulation_skeleton(const struct tp_simulation *sim)
{
    return &sim->engine->skeleton;
}

/* ---- preparation off the real-time thread -------------------------------- */

struct tp_prepared_score {
    const struct tp_score *score;
    enum tp_grip grip;
    int performer;
    struct stroke_record *records;  /* impacts at the score's own times */
    int count;
    struct tp_prepared_body *body;  /* a body of the score's grip, or NULL */
};

/* Keeps the score strokes whose impact is less than a second past, first in
 * the array; the live ones and the contacts' strokes follow the move. */
static int keep_recent_strokes(struct engine *e)
{
    int kept = 0;
    for (int i = 0; i < e->live_first; i++) {
        if (e->strokes[i].onset_s < e->time_s - 1.0)
            continue;
        for (int h = 0; h < TP_HAND_COUNT; h++)
            if (e->contact_stroke[h] == i)
                e->contact_stroke[h] = kept;
        e->strokes[kept++] = e->strokes[i];
    }
    for (int h = 0; h < TP_HAND_COUNT; h++)
        if (e->contact_stroke[h] >= kept)
            e->contact_stroke[h] = -1;
    return kept;
}

int tp_simulation_queue_prepared(struct tp_simulation *sim,
                                 const struct tp_prepared_score *prepared,
                                 double first_onset_s, double time_scale,
                                 struct tp_error *err)
{
    struct engine *e = sim->engine;
    if (!(time_scale > 0 && isfinite(time_scale)) || !isfinite(first_onset_s))
        return tp_error_set(err, "", 0, 0, "loop: expected a finite onset and a scale > 0");
    if (prepared->count > 0 && (prepared->grip != e->grip || prepared->performer != e->performer))
        return tp_error_set(err, "", 0, 0, "loop: the score's grip is not the body's");
    int kept = keep_recent_strokes(e);
    if (engine_reserve(e, kept + prepared->count, err) != 0)
        return -1;
    double start_s = prepared->score->start_s;
    tp_planner_forget(e->planner, e->time_s - 1.0);
    for (int i = 0; i < prepared->count; i++) {
        struct stroke_record *r = &e->strokes[kept + i];
        *r = prepared->records[i];
        r->onset_s = first_onset_s + (r->onset_s - start_s) * time_scale;
        r->stroke.impact_s = r->onset_s;
        r->stroke.tempo_bpm /= time_scale;
        if (tp_planner_add_stroke(e->planner, &r->stroke, err) != 0) {
            e->stroke_count = e->live_first = kept + i;
            e->live_next = 0;
            return -1;
        }
    }
    e->stroke_count = e->live_first = kept + prepared->count;
    e->live_next = 0;
    sim->score_end_s = tp_planner_end_s(e->planner);
    return 0;
}

struct tp_prepared_body {
    struct engine *engine;
    struct live_leads live;
};

void tp_prepared_body_free(struct tp_prepared_body *prepared)
{
    if (!prepared)
        return;
    engine_free(prepared->engine);
    free(prepared);
}

void tp_prepared_score_free(struct tp_prepared_score *prepared)
{
    if (!prepared)
        return;
    tp_prepared_body_free(prepared->body);
    free(prepared->records);
    free(prepared);
}

void tp_prepared_score_grip(const struct tp_prepared_score *prepared, enum tp_grip *grip,
                            int *performer)
{
    *grip = prepared->grip;
    *performer = prepared->performer;
}

void tp_prepared_score_give_body(struct tp_prepared_score *prepared,
                                 struct tp_prepared_body *body)
{
    tp_prepared_body_free(prepared->body);
    prepared->body = body;
}

/* Puts the prepared body in place of the simulation's at once; the old one
 * goes into the prepared body. */
static void swap_body_now(struct tp_simulation *sim, struct tp_prepared_body *prepared)
{
    struct engine *old = sim->engine, *fresh = prepared->engine;
    engine_restart(fresh, old->time_s);
    fresh->stats = old->stats;
    sim->engine = fresh;
    prepared->engine = old;
    sim->live = prepared->live;
    sim->live_ready = 1;
    sim->config.grip = fresh->grip;
    sim->pending_grip = 0;
}

/* The strokes and leads of a non-empty score, as tp_simulation_play_score
 * finds them, with the score's time 0 at simulated time 0. */
static int prepare_records(const struct tp_simulation_config *config,
                           struct tp_prepared_score *p, const struct tp_cancel *cancel,
                           struct tp_error *err)
{
    const struct tp_simulation view = {.config = *config};
    struct engine *model = engine_new(config, p->grip, p->performer);
    p->records = calloc(p->count, sizeof *p->records);
    int status = model && p->records
                     ? 0
                     : tp_error_set(err, "", 0, 0, "out of memory for %d notes", p->count);
    if (status == 0)
        status = score_strokes(&view, p->score, 0.0, p->records, err);
    if (status == 0)
        status = calibrate_leads_cancellable(config, model, p->records, p->count, 0.0,
                                             last_onset_s(p->records, p->count) + 0.5,
                                             config->lead_passes, cancel, err);
    engine_free(model);
    return status;
}

struct tp_prepared_score *tp_simulation_prepare_score(
    const struct tp_simulation_config *config, const struct tp_score *score,
    const struct tp_cancel *cancel, struct tp_error *err)
{
    struct tp_prepared_score *p = calloc(1, sizeof *p);
    if (!p) {
        tp_error_set(err, "", 0, 0, "out of memory");
        return NULL;
    }
    p->score = score;
    p->count = score ? score->note_count : 0;
    if (p->count <= 0)
        return p;
    p->grip = score->notes[0].grip;
    p->performer = score->notes[0].performer;
    if (prepare_records(config, p, cancel, err) != 0) {
        tp_prepared_score_free(p);
        return NULL;
    }
    return p;
}

int tp_simulation_play_prepared(struct tp_simulation *sim,
                                struct tp_prepared_score *prepared, double offset_s,
                                struct tp_error *err)
{
    if (prepared->count <= 0) {
        tp_simulation_stop_score(sim);
        return 0;
    }
    const struct engine *body = prepared->body ? prepared->body->engine : NULL;
    if ((prepared->grip != sim->engine->grip || prepared->performer != sim->engine->performer) &&
        body && body->grip == prepared->grip && body->performer == prepared->performer)
        swap_body_now(sim, prepared->body);
    struct engine *e = sim->engine;
    if (prepared->grip != e->grip || prepared->performer != e->performer)
        return tp_simulation_play_score(sim, prepared->score, offset_s, err);
    if (engine_reserve(e, prepared->count, err) != 0)
        return -1;
    for (int i = 0; i < prepared->count; i++) {
        e->strokes[i] = prepared->records[i];
        e->strokes[i].stroke.impact_s += offset_s;
        e->strokes[i].onset_s += offset_s;
    }
    e->stroke_count = e->live_first = prepared->count;
    e->live_next = 0;
    for (int h = 0; h < TP_HAND_COUNT; h++)
        e->contact_stroke[h] = -1;
    int status = engine_replan(e, err);
    sim->score_end_s = status == 0 ? tp_planner_end_s(e->planner) : -1;
    return status;
}

struct tp_prepared_body *tp_simulation_prepare_body(
    const struct tp_simulation_config *config, enum tp_grip grip, int performer,
    const struct tp_cancel *cancel, struct tp_error *err)
{
    struct tp_prepared_body *p = calloc(1, sizeof *p);
    if (p)
        p->engine = engine_new(config, grip, performer);
    if (!p || !p->engine || engine_reserve(p->engine, 0, err) != 0) {
        tp_prepared_body_free(p);
        tp_error_set(err, "", 0, 0, "cannot build the body for performer %d with the %s grip",
                     performer, tp_grip_name(grip));
        return NULL;
    }
    if (measure_live_leads(config, p->engine, &p->live, cancel, err) != 0) {
        tp_prepared_body_free(p);
        return NULL;
    }
    return p;
}

int tp_simulation_swap_body(struct tp_simulation *sim, struct tp_prepared_body *prepared)
{
    if (!engine_idle(sim->engine))
        return 0;
    swap_body_now(sim, prepared);
    return 1;
}
