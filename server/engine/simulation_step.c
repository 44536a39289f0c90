/* simulation_step.c — the engine of one grip and its physics step: the
 * planner's targets through the servos (control.h, stable PD with
 * inverse-dynamics feed-forward) into the body (body.h, ODE), the drum's
 * contacts (drum.h), and a watchdog that puts the body back in a safe pose
 * when the physics runs away (the paper's Figure 1 from the planner to the
 * contacts, sections 3.2 and 3.3).
 *
 * Near the head the step is cut into substeps; while a tip is on the head,
 * or its plan braking into the head (planner.h), the arm's inertial
 * feed-forward is dropped: the head, not the arm, stops the stick.
 */
#include "simulation_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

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

static double seconds_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static void engine_auto_gains(struct engine *e)
{
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        struct tp_arm_state state;
        tp_body_read(e->body, (enum tp_hand)h, &state);
        tp_control_auto_gains(&state, e->grip, &e->auto_gains[h]);
        tp_control_set_ranges(&e->auto_gains[h], &e->skeleton, (enum tp_hand)h, e->grip);
        e->gains[h] = e->auto_gains[h];
    }
    struct tp_torso_state torso;
    tp_body_read_torso(e->body, &torso);
    tp_control_torso_gains(&torso, &e->torso_gains);
}

void tp_engine_free(struct engine *e)
{
    if (!e)
        return;
    tp_drum_free(e->drum);
    tp_body_free(e->body);
    tp_planner_free(e->planner);
    free(e->strokes);
    free(e);
}

int tp_engine_simulates(const struct engine *e, int hand)
{
    return (e->hand_mask >> hand) & 1u;
}

/* Both hands held at the ready pose, at rest, handed over to the plan from
 * there. */
static void engine_hold_ready(struct engine *e)
{
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        memcpy(e->handover_q[h], e->ready_q[h], sizeof e->ready_q[h]);
        memcpy(e->previous_target[h], e->ready_q[h], sizeof e->ready_q[h]);
        memset(e->handover_v[h], 0, sizeof e->handover_v[h]);
        memset(e->previous_velocity[h], 0, sizeof e->previous_velocity[h]);
        memset(e->servo_velocity[h], 0, sizeof e->servo_velocity[h]);
        e->swing_rps[h] = 0.0;
        tp_body_set_swing(e->body, (enum tp_hand)h, 0.0, 0.0, 0.0);
        e->contact_stroke[h] = -1;
        e->handover_from_s[h] = e->time_s;
    }
}

void tp_engine_hand_over(struct engine *e, enum tp_hand hand)
{
    memcpy(e->handover_q[hand], e->previous_target[hand], sizeof e->handover_q[hand]);
    memcpy(e->handover_v[hand], e->previous_velocity[hand], sizeof e->handover_v[hand]);
    e->handover_from_s[hand] = e->time_s;
}

struct engine *tp_engine_new(const struct tp_simulation_config *config, enum tp_grip grip,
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
    tp_drum_set_default(&e->set);
    if (!e->planner || !e->drum) {
        tp_engine_free(e);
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
        tp_engine_free(e);
        return NULL;
    }
    for (int h = 0; h < TP_HAND_COUNT; h++)
        tp_body_set_arm_enabled(e->body, (enum tp_hand)h, tp_engine_simulates(e, h));
    engine_auto_gains(e);
    engine_hold_ready(e);
    tp_live_clear(e);
    return e;
}

void tp_engine_use_set(struct engine *e, const struct tp_drum_set *set)
{
    e->set = *set;
    tp_drum_place_set(e->drum, set, e->skeleton.spine_m[0]);
    tp_planner_use_set(e->planner, set);
}

/* Back to the ready pose at rest at time t_s, with no strokes. */
void tp_engine_restart(struct engine *e, double t_s)
{
    tp_planner_forget(e->planner, INFINITY);
    tp_body_reset(e->body, (const double(*)[TP_ARM_DOF])e->ready_q);
    tp_drum_clear(e->drum);
    e->time_s = t_s;
    e->stroke_count = 0;
    tp_live_clear(e);
    e->event_count = e->event_head = 0;
    engine_hold_ready(e);
    for (int h = 0; h < TP_HAND_COUNT; h++)
        e->handover_from_s[h] = t_s - HANDOVER_S;
}

void tp_engine_push_event(struct engine *e, const struct tp_event *event)
{
    if (e->event_count == EVENT_CAPACITY) {
        e->event_head = (e->event_head + 1) % EVENT_CAPACITY;
        e->event_count--;
    }
    e->events[(e->event_head + e->event_count) % EVENT_CAPACITY] = *event;
    e->event_count++;
}

static double smooth_step(double x, double *slope)
{
    if (x <= 0 || x >= 1) {
        *slope = 0;
        return x <= 0 ? 0.0 : 1.0;
    }
    *slope = 6.0 * x * (1.0 - x);
    return x * x * (3.0 - 2.0 * x);
}

/* A hand's target angles and velocities (its own convention) as the frame
 * its shoulder is driven in sees them: the arm's swing (right arm's
 * convention) taken out, so that the servos drive the stroke itself in the
 * swung frame (tp_body_set_swing). */
static void swung_target(enum tp_hand hand, double swing_rad, double swing_rps,
                         struct tp_arm_target_step *out)
{
    if (hand == TP_LEFT) {
        tp_arm_mirror(out->angle_rad, out->angle_rad);
        tp_arm_mirror(out->velocity_rps, out->velocity_rps);
    }
    tp_arm_swing_rates(out->angle_rad, out->velocity_rps, -swing_rad, -swing_rps);
    if (hand == TP_LEFT) {
        tp_arm_mirror(out->angle_rad, out->angle_rad);
        tp_arm_mirror(out->velocity_rps, out->velocity_rps);
    }
}

/* The servo targets of a hand for t_s, the end of a step of h_s: the plan,
 * blended in after a handover from the held target, which goes on moving
 * as it moved and slows down (HANDOVER_DECAY_S). Returns whether the plan
 * is in a stroke's strike, and in *rolling whether in a roll's stroke
 * (planner.h). */
static int engine_target(struct engine *e, enum tp_hand hand, double t_s, double h_s,
                         struct tp_arm_target_step *out, int *rolling)
{
    struct tp_arm_target plan;
    tp_planner_sample(e->planner, hand, t_s, &plan);
    double since_s = t_s - e->handover_from_s[hand];
    double slope, w = smooth_step(since_s / HANDOVER_S, &slope);
    double rate = slope / HANDOVER_S;
    double decay = since_s > 0 ? exp(-since_s / HANDOVER_DECAY_S) : 1.0;
    for (int d = 0; d < TP_ARM_DOF; d++) {
        double v0 = w < 1 ? e->handover_v[hand][d] : 0.0;
        double held = e->handover_q[hand][d] + v0 * HANDOVER_DECAY_S * (1.0 - decay);
        double held_velocity = v0 * decay, difference = plan.angle_rad[d] - held;
        out->angle_rad[d] = held + w * difference;
        out->velocity_rps[d] =
            held_velocity + w * (plan.velocity_rps[d] - held_velocity) + rate * difference;
        e->previous_velocity[hand][d] = out->velocity_rps[d];
        e->previous_target[hand][d] = out->angle_rad[d];
    }
    /* in the swung frame: the plan's own unswung stroke once the handover
     * is done; the blend with the held target unswung while it lasts */
    if (plan.swing_rad != 0.0 || plan.swing_rps != 0.0) {
        if (w >= 1.0) {
            memcpy(out->angle_rad, plan.stroke_angle_rad, sizeof out->angle_rad);
            memcpy(out->velocity_rps, plan.stroke_velocity_rps, sizeof out->velocity_rps);
        } else {
            swung_target(hand, plan.swing_rad, plan.swing_rps, out);
        }
    }
    for (int d = 0; d < TP_ARM_DOF; d++) {
        out->acceleration_rps2[d] = (out->velocity_rps[d] - e->servo_velocity[hand][d]) / h_s;
        e->servo_velocity[hand][d] = out->velocity_rps[d];
    }
    tp_body_set_swing(e->body, hand, plan.swing_rad, plan.swing_rps,
                      (plan.swing_rps - e->swing_rps[hand]) / h_s);
    e->swing_rps[hand] = plan.swing_rps;
    *rolling = plan.rolling;
    return plan.striking;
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
    tp_engine_push_event(e, &event);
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
    double depth =
        fmax(tp_drum_penetration_m(e->drum, TP_LEFT), tp_drum_penetration_m(e->drum, TP_RIGHT));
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

/* Whether a hand's tip touches the head or may reach it within the next
 * step. */
static int hand_near_head(const struct engine *e, enum tp_hand hand)
{
    double tip[3], velocity[3];
    tp_body_tip(e->body, hand, tip, velocity);
    double gap_m = tip[2] - TP_MALLET_RADIUS_M;
    return gap_m < CONTACT_MARGIN_M + 1.5 * e->step_s * fmax(-velocity[2], 0.0);
}

/* The torso's servo towards the plan's yaw, the torso locked facing front
 * while no stroke of the plan turns it (every score on one drum, or on the
 * drum in front, plays as from a still torso); 0 when its torque is not sane
 * (the body was reset). */
static int engine_torso(struct engine *e, double h_s)
{
    struct tp_torso_target target;
    struct tp_torso_state state;
    int turns = tp_planner_turns(e->planner);
    if (turns != e->torso_free) {
        tp_body_set_torso_free(e->body, turns);
        e->torso_free = turns;
    }
    tp_planner_torso(e->planner, e->time_s + h_s, &target);
    tp_body_set_torso_acceleration(e->body, target.acceleration_rps2);
    tp_body_read_torso(e->body, &state);
    double torque = tp_control_torso_torque(&e->torso_gains, &state, &target, h_s);
    if (!(fabs(torque) <= WATCHDOG_TORQUE_NM)) {
        engine_reset_body(e, "the torso's servo torque is not finite or beyond any muscle's");
        return 0;
    }
    tp_body_apply_torso(e->body, torque);
    return 1;
}

/* One step of length h_s: servos, contacts, dWorldStep. */
static void engine_substep(struct engine *e, double h_s)
{
    if (!engine_torso(e, h_s))
        return;
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        struct tp_arm_target_step target;
        struct tp_arm_state state;
        double torque[TP_ARM_DOF];
        if (!tp_engine_simulates(e, h))
            continue;
        int rolling;
        int striking =
            engine_target(e, (enum tp_hand)h, e->time_s + h_s, h_s, &target, &rolling);
        if (striking || tp_drum_penetration_m(e->drum, (enum tp_hand)h) > 0)
            memset(target.acceleration_rps2, 0, sizeof target.acceleration_rps2);
        tp_body_read(e->body, (enum tp_hand)h, &state);
        struct tp_arm_gains roll_gains;
        const struct tp_arm_gains *gains = &e->gains[h];
        if (rolling) {
            roll_gains = e->gains[h];
            tp_control_roll_grip(&roll_gains, e->grip);
            gains = &roll_gains;
        }
        tp_control_torques(gains, &state, &target, h_s, torque);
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
        tp_engine_contact(e, &reports[i]);
}

/* Whether a tip touches the head or may reach it within the next step. */
static int near_head(const struct engine *e)
{
    for (int h = 0; h < TP_HAND_COUNT; h++)
        if (tp_engine_simulates(e, h) && hand_near_head(e, (enum tp_hand)h))
            return 1;
    return 0;
}

void tp_engine_step(struct engine *e)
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

int tp_engine_reserve(struct engine *e, int score_strokes, struct tp_error *err)
{
    int capacity = score_strokes > 0 ? score_strokes : 1;
    if (capacity > e->stroke_capacity) {
        struct stroke_record *grown = realloc(e->strokes, capacity * sizeof *grown);
        if (!grown)
            return tp_error_set(err, "", 0, 0, "out of memory for %d strokes", capacity);
        e->strokes = grown;
        e->stroke_capacity = capacity;
    }
    return 0;
}

/* Plans the strokes again from the records (their leads included), with
 * the target handed over from the body's present pose. A simulation of one
 * hand plans the other's strokes too: the torso turns for both hands'
 * strokes, as the one body's torso does. */
int tp_engine_replan(struct engine *e, struct tp_error *err)
{
    struct tp_arm_target before[TP_HAND_COUNT];
    for (int h = 0; h < TP_HAND_COUNT; h++)
        tp_planner_sample(e->planner, (enum tp_hand)h, e->time_s, &before[h]);
    tp_planner_forget(e->planner, INFINITY);
    int status = 0;
    for (int i = 0; i < e->stroke_count && status == 0; i++)
        status = tp_planner_add_stroke(e->planner, &e->strokes[i].stroke, err);
    if (status == 0)
        status = tp_live_replan(e, err);
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        struct tp_arm_target after;
        tp_planner_sample(e->planner, (enum tp_hand)h, e->time_s, &after);
        if (memcmp(before[h].angle_rad, after.angle_rad, sizeof after.angle_rad) != 0 ||
            memcmp(before[h].velocity_rps, after.velocity_rps, sizeof after.velocity_rps) != 0)
            tp_engine_hand_over(e, (enum tp_hand)h);
    }
    return status;
}

/* Steps between two polls of the engine's cancel callback. */
#define CANCEL_POLL_STEPS 64

void tp_engine_run_until(struct engine *e, double end_s)
{
    for (long i = 0; e->time_s < end_s; i++) {
        if (e->cancel && e->cancel->cancelled && i % CANCEL_POLL_STEPS == 0 &&
            e->cancel->cancelled(e->cancel->user)) {
            e->cancelled = 1;
            return;
        }
        tp_engine_step(e);
        e->event_count = e->event_head = 0;
    }
}

int tp_engine_idle(const struct engine *e)
{
    return tp_planner_end_s(e->planner) < e->time_s;
}

/* Below these speeds a settled body counts as at rest, m/s and rad/s. */
#define REST_LINEAR_MPS 1e-4

#define REST_ANGULAR_RPS 1e-3

/* Both hands idle and settled (tp_simulation_skip_at_rest). */
int tp_engine_at_rest(const struct engine *e)
{
    if (!tp_engine_idle(e) || near_head(e))
        return 0;
    for (int h = 0; h < TP_HAND_COUNT; h++)
        if (e->time_s < e->handover_from_s[h] + HANDOVER_S)
            return 0;
    double linear, angular;
    tp_body_max_speed(e->body, &linear, &angular);
    return linear < REST_LINEAR_MPS && angular < REST_ANGULAR_RPS;
}
