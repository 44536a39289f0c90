/* simulation.c — the virtual percussionist's clocked interface; see
 * simulation.h (and simulation_internal.h for the files behind it).
 *
 * In: a score or live hits, and one call per physics step. Out: impact
 * events, tips, angles, poses. The paper's Figure 1 from the planner to the
 * impact features, sections 3.2 and 3.3.
 *
 * Gains set by hand (tp_simulation_set_gains) drive their joint by the
 * paper's explicit law without feed-forward (control.h), so that the
 * paper's Figure 6 can be reproduced; tp_simulation_auto_gains restores the
 * automatic, feed-forward controller.
 */
#include "playable.h"
#include "simulation_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void tp_simulation_config_default(struct tp_simulation_config *config,
                                  const struct tp_gesture_db *db)
{
    memset(config, 0, sizeof *config);
    config->rate_hz = 1000.0;
    config->head_radius_m = 0.33; /* the paper's 26-inch drum */
    config->db = db;
    config->performer = 0;
    config->grip = TP_GERMAN;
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
    sim->engine = tp_engine_new(config, config->grip, config->performer);
    if (!sim->engine || tp_engine_reserve(sim->engine, 0, err) != 0) {
        tp_error_set(err, "", 0, 0,
                     "cannot build the body for performer %d (%s grip): the "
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
    tp_engine_free(sim->engine);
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

/* Replaces the engine by one of another grip or performer, at the same time
 * and with the hands at ready. */
static int rebuild_engine(struct tp_simulation *sim, enum tp_grip grip, int performer,
                          struct tp_error *err)
{
    struct engine *e = tp_engine_new(&sim->config, grip, performer);
    if (!e || tp_engine_reserve(e, 0, err) != 0) {
        tp_engine_free(e);
        return tp_error_set(err, "", 0, 0,
                            "cannot build the body for performer %d with the %s grip",
                            performer, tp_grip_name(grip));
    }
    tp_engine_restart(e, sim->engine->time_s);
    tp_engine_use_set(e, &sim->engine->set);
    e->stats = sim->engine->stats;
    tp_engine_free(sim->engine);
    sim->engine = e;
    sim->live_ready = 0;
    tp_sim_apply_stance(sim);
    return 0;
}

void tp_simulation_skip_at_rest(struct tp_simulation *sim, int on)
{
    sim->skip_at_rest = on != 0;
}

void tp_simulation_step(struct tp_simulation *sim)
{
    if (sim->pending_grip && tp_engine_idle(sim->engine) &&
        rebuild_engine(sim, sim->next_grip, sim->engine->performer, NULL) == 0)
        sim->pending_grip = 0;
    struct engine *e = sim->engine;
    tp_live_step(e);
    if (sim->skip_at_rest && tp_engine_at_rest(e)) {
        e->time_s += e->step_s;
        e->stats.steps++;
        return;
    }
    tp_engine_step(e);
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

/* The strokes of a score, each note's impact at offset_s + its onset. */
int tp_sim_score_strokes(const struct tp_simulation *sim, const struct tp_score *score,
                         double offset_s, struct stroke_record *records, struct tp_error *err)
{
    const struct tp_score_note *first = &score->notes[0];
    for (int n = 0; n < score->note_count; n++) {
        const struct tp_score_note *note = &score->notes[n];
        if (note->grip != first->grip || note->performer != first->performer)
            return tp_error_set(err, "", note->line, 1,
                                "note %d: the grip or performer changes within the score; "
                                "expected one grip and one performer per score",
                                note->index);
        const struct tp_gesture_unit *unit = tp_gesture_db_find(
            sim->config.db, note->grip, note->variation, note->location, note->performer);
        if (!unit)
            return tp_error_set(
                err, "", note->line, 1, "note %d: the gesture database has no %s %s %s unit",
                note->index, tp_grip_name(note->grip), tp_variation_name(note->variation),
                tp_location_name(note->location));
        struct stroke_record *r = &records[n];
        memset(r, 0, sizeof *r);
        r->stroke = tp_note_stroke(note, unit);
        r->stroke.impact_s = offset_s + note->onset_s;
        r->onset_s = r->stroke.impact_s;
    }
    return 0;
}

/* Puts the records in the engine and plans them from now on. */
static int engine_adopt(struct engine *e, const struct stroke_record *records, int count,
                        struct tp_error *err)
{
    if (tp_engine_reserve(e, count, err) != 0)
        return -1;
    memcpy(e->strokes, records, count * sizeof *records);
    e->stroke_count = count;
    for (int h = 0; h < TP_HAND_COUNT; h++)
        e->contact_stroke[h] = -1;
    tp_live_note_strokes(e);
    return tp_engine_replan(e, err);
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
    tp_engine_use_set(e, &score->set);
    struct stroke_record *records = calloc(score->note_count, sizeof *records);
    if (!records)
        return tp_error_set(err, "", 0, 0, "out of memory for %d notes", score->note_count);
    int status = tp_sim_score_strokes(sim, score, offset_s, records, err);
    if (status == 0)
        status = tp_sim_match_rolls(&sim->config, e, records, score->note_count, e->time_s,
                                    NULL, err);
    if (status == 0)
        status = tp_sim_calibrate_leads(&sim->config, e, records, score->note_count, e->time_s,
                                        tp_sim_last_onset_s(records, score->note_count) + 0.5,
                                        sim->config.lead_passes, NULL, err);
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
        if (e->strokes[i].onset_s <= e->time_s) {
            for (int h = 0; h < TP_HAND_COUNT; h++)
                if (e->contact_stroke[h] == i)
                    e->contact_stroke[h] = kept;
            e->strokes[kept++] = e->strokes[i];
        }
    for (int h = 0; h < TP_HAND_COUNT; h++)
        if (e->contact_stroke[h] >= kept)
            e->contact_stroke[h] = -1;
    e->stroke_count = kept;
    tp_live_note_strokes(e);
    tp_engine_replan(e, NULL);
    sim->score_end_s = -1;
}

double tp_simulation_score_end_s(const struct tp_simulation *sim)
{
    return sim->score_end_s;
}

double tp_simulation_stroke_target_n(const struct tp_simulation *sim, int entry)
{
    const struct engine *e = sim->engine;
    if (sim->score_end_s < 0 || entry < 0 || entry >= e->stroke_count)
        return 0.0;
    return e->strokes[entry].target_force_n;
}

int tp_simulation_prepare_live(struct tp_simulation *sim, struct tp_error *err)
{
    if (sim->live_ready)
        return 0;
    if (tp_sim_measure_live_leads(&sim->config, sim->engine, &sim->live, NULL, err) != 0)
        return -1;
    sim->live_ready = 1;
    return 0;
}

/* A hit played from the ready stance: the stance is on and the hit is its
 * stroke (a hit of another variation, location, dynamic or tempo plays its
 * whole unit from the stance). */
static int from_stance(const struct tp_simulation *sim, enum tp_variation variation,
                       enum tp_location location, enum tp_dynamic dynamic, double tempo_bpm)
{
    const struct tp_hit *s = &sim->stance;
    return sim->stance_on && s->variation == variation && s->location == location &&
           s->dynamic == dynamic && s->tempo_bpm == tempo_bpm;
}

static double live_latency_s(const struct tp_simulation *sim,
                             const struct tp_gesture_unit *unit, enum tp_variation variation,
                             enum tp_dynamic dynamic, double tempo_bpm, int from_top)
{
    const struct engine *e = sim->engine;
    double lead = tp_sim_live_lead_s(&sim->live, variation, dynamic, tempo_bpm);
    double motion_s = from_top ? tp_planner_downstroke_s(e->planner, unit, tempo_bpm, dynamic)
                               : tp_planner_preparation_s(e->planner, unit, tempo_bpm, dynamic);
    double latency = motion_s + lead;
    return fmax(latency, 0.0) + 2.0 * e->step_s;
}

double tp_simulation_hit_latency_s(const struct tp_simulation *sim, enum tp_variation variation,
                                   enum tp_dynamic dynamic, double tempo_bpm)
{
    const struct engine *e = sim->engine;
    if (variation < 0 || variation >= TP_VARIATION_COUNT || dynamic < 0 ||
        dynamic >= TP_DYNAMIC_COUNT)
        return -1.0;
    const struct tp_gesture_unit *unit =
        tp_gesture_db_find(sim->config.db, e->grip, variation, TP_ONE_THIRD, e->performer);
    int from_top = from_stance(sim, variation, sim->stance.location, dynamic, tempo_bpm);
    return unit ? live_latency_s(sim, unit, variation, dynamic, tempo_bpm, from_top) : -1.0;
}

double tp_simulation_roll_latency_s(const struct tp_simulation *sim, enum tp_dynamic dynamic,
                                    double rate_hz)
{
    const struct engine *e = sim->engine;
    const struct tp_gesture_unit *unit =
        tp_gesture_db_find(sim->config.db, e->grip, TP_ROLL, TP_ONE_THIRD, e->performer);
    if (!unit || dynamic < 0 || dynamic >= TP_DYNAMIC_COUNT)
        return -1.0;
    struct tp_score_note note = {.variation = TP_ROLL, .dynamic = dynamic, .rate_hz = rate_hz};
    double tempo_bpm = tp_note_stroke(&note, unit).tempo_bpm;
    return live_latency_s(sim, unit, TP_ROLL, dynamic, tempo_bpm, 0);
}

static int check_hit(const struct tp_hit *hit, struct tp_error *err)
{
    if (hit->hand != TP_LEFT && hit->hand != TP_RIGHT)
        return tp_error_set(err, "", 0, 0, "hit: expected the left or the right hand");
    if (hit->variation < 0 || hit->variation >= TP_VARIATION_COUNT || hit->location < 0 ||
        hit->location >= TP_LOCATION_COUNT || hit->dynamic < 0 ||
        hit->dynamic >= TP_DYNAMIC_COUNT)
        return tp_error_set(err, "", 0, 0, "hit: variation, location or dynamic out of range");
    if ((hit->variation == TP_ROLL) !=
        (hit->rate_hz >= TP_ROLL_RATE_MIN_HZ && hit->rate_hz <= TP_ROLL_RATE_MAX_HZ))
        return tp_error_set(err, "", 0, 0,
                            "hit: a roll's stroke needs a rate of %g..%g strokes per second, "
                            "and only a roll's stroke has one (got %g)",
                            TP_ROLL_RATE_MIN_HZ, TP_ROLL_RATE_MAX_HZ, hit->rate_hz);
    if (!(hit->dynamic_step >= 0.0 && hit->dynamic_step <= 1.0))
        return tp_error_set(err, "", 0, 0, "hit: dynamic step %g: expected 0..1",
                            hit->dynamic_step);
    if (!(hit->tempo_bpm >= 20.0 && hit->tempo_bpm <= 400.0))
        return tp_error_set(err, "", 0, 0, "hit: tempo %g bpm: expected 20 to 400",
                            hit->tempo_bpm);
    if (!isfinite(hit->impact_s) && !(hit->impact_s < 0))
        return tp_error_set(err, "", 0, 0, "hit: the impact time is not finite");
    return 0;
}

void tp_sim_apply_stance(struct tp_simulation *sim)
{
    struct engine *e = sim->engine;
    const struct tp_hit *s = &sim->stance;
    const struct tp_gesture_unit *unit =
        sim->stance_on ? tp_gesture_db_find(sim->config.db, e->grip, s->variation, s->location,
                                            e->performer)
                       : NULL;
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        struct tp_stroke stroke = {.hand = (enum tp_hand)h,
                                   .unit = unit,
                                   .tempo_bpm = s->tempo_bpm,
                                   .dynamic = s->dynamic,
                                   .target_r = tp_location_radius(s->location),
                                   .note = -1,
                                   .from_top = 1};
        if (tp_planner_set_stance(e->planner, (enum tp_hand)h, unit ? &stroke : NULL, NULL) !=
            0)
            tp_planner_set_stance(e->planner, (enum tp_hand)h, NULL, NULL);
        tp_engine_hand_over(e, (enum tp_hand)h);
    }
}

int tp_simulation_set_stance(struct tp_simulation *sim, int on, enum tp_variation variation,
                             enum tp_location location, enum tp_dynamic dynamic,
                             double tempo_bpm, struct tp_error *err)
{
    struct tp_hit stance = {.variation = variation,
                            .location = location,
                            .dynamic = dynamic,
                            .tempo_bpm = tempo_bpm,
                            .hand = TP_RIGHT};
    if (on && check_hit(&stance, err) != 0)
        return -1;
    if (on && !tp_gesture_db_find(sim->config.db, sim->engine->grip, variation, location,
                                  sim->engine->performer))
        return tp_error_set(err, "", 0, 0, "ready: the gesture database has no %s %s %s unit",
                            tp_grip_name(sim->engine->grip), tp_variation_name(variation),
                            tp_location_name(location));
    int same = sim->stance_on == (on != 0) &&
               (!on || from_stance(sim, variation, location, dynamic, tempo_bpm));
    sim->stance_on = on != 0;
    if (on)
        sim->stance = stance;
    if (!same)
        tp_sim_apply_stance(sim);
    return 0;
}

int tp_simulation_stance(const struct tp_simulation *sim)
{
    return sim->stance_on;
}

/* The shortest time stroke needs after before, its hand's previous one (the
 * playable-stroke rule, planner.h). */
static double needed_gap_s(const struct tp_simulation *sim, const struct tp_stroke *before,
                           const struct tp_stroke *stroke)
{
    return fmax(tp_planner_shortest_gap_s(sim->engine->planner, before, stroke), 0.0);
}

/* Refuses a hit whose impact comes too soon after its hand's previous
 * stroke (score or live) or too soon before its next one, saying why and
 * from when on the hand has room (its next stroke's gap after the later of
 * the two). */
static int check_room(struct tp_simulation *sim, const struct tp_hit *hit,
                      const struct tp_stroke *stroke, double impact_s, struct tp_error *err)
{
    struct engine *e = sim->engine;
    const struct stroke_record *before, *after;
    tp_live_neighbours(e, hit->hand, impact_s, &before, &after);
    double need_s = before ? needed_gap_s(sim, &before->stroke, stroke) : 0.0;
    const char *hand = tp_hand_name(hit->hand);
    if (before && impact_s - before->onset_s < need_s)
        return tp_error_set(err, "", 0, 0,
                            "too soon after the %s hand's stroke at %.3f s: a %s %s at %.0f "
                            "bpm needs %.3f s after it; the hand is free from %.3f s (in "
                            "%.0f ms)",
                            hand, before->onset_s, tp_variation_name(hit->variation),
                            tp_dynamic_name(hit->dynamic), stroke->tempo_bpm, need_s,
                            before->onset_s + need_s,
                            (before->onset_s + need_s - e->time_s) * 1e3);
    if (after) {
        double after_needs_s = needed_gap_s(sim, stroke, &after->stroke);
        if (after->onset_s - impact_s < after_needs_s) {
            double then_s = after->onset_s + needed_gap_s(sim, &after->stroke, stroke);
            return tp_error_set(err, "", 0, 0,
                                "too close before the %s hand's stroke at %.3f s, which needs "
                                "%.3f s after the stroke before it; the hand is free from "
                                "%.3f s (in %.0f ms) at the earliest",
                                hand, after->onset_s, after_needs_s, then_s,
                                (then_s - e->time_s) * 1e3);
        }
    }
    return 0;
}

int tp_simulation_hit(struct tp_simulation *sim, const struct tp_hit *hit,
                      double *planned_impact_s, struct tp_error *err)
{
    if (check_hit(hit, err) != 0 || tp_simulation_prepare_live(sim, err) != 0)
        return -1;
    struct engine *e = sim->engine;
    if (hit->drum < 0 || hit->drum >= e->set.count)
        return tp_error_set(err, "", 0, 0, "hit: drum %d of a set of %d", hit->drum + 1,
                            e->set.count);
    const struct tp_gesture_unit *unit = tp_gesture_db_find(
        sim->config.db, e->grip, hit->variation, hit->location, e->performer);
    if (!unit)
        return tp_error_set(err, "", 0, 0, "hit: the gesture database has no %s %s %s unit",
                            tp_grip_name(e->grip), tp_variation_name(hit->variation),
                            tp_location_name(hit->location));
    /* the stroke a score's note of the same words would give (a roll's
     * stroke at its hand's beat, half the roll's rate) */
    struct tp_score_note note = {.index = -1,
                                 .tempo_bpm = hit->tempo_bpm,
                                 .hand = hit->hand,
                                 .variation = hit->variation,
                                 .location = hit->location,
                                 .dynamic = hit->dynamic,
                                 .drum = hit->drum,
                                 .pitch_hz = hit->pitch_hz,
                                 .stroke = hit->stroke,
                                 .dynamic_step = hit->dynamic_step,
                                 .rate_hz = hit->rate_hz};
    struct stroke_record record, *r = &record;
    memset(r, 0, sizeof *r);
    r->stroke = tp_note_stroke(&note, unit);
    double tempo_bpm = r->stroke.tempo_bpm;
    int from_top = from_stance(sim, hit->variation, hit->location, hit->dynamic, tempo_bpm);
    double earliest = e->time_s + live_latency_s(sim, unit, hit->variation, hit->dynamic,
                                                 tempo_bpm, from_top);
    /* the torso turns to the drum from the stroke before, at its pace */
    double turned = tp_planner_turn_ready_s(e->planner, hit->hand, hit->drum,
                                            hit->variation == TP_ROLL, earliest);
    if (hit->impact_s >= 0 && hit->impact_s < turned && turned > earliest)
        return tp_error_set(err, "", 0, 0,
                            "hit: due %.0f ms before the torso can have turned to drum %d "
                            "(at %.3f s at the earliest: it turns at most %.0f rad/s)",
                            (turned - hit->impact_s) * 1e3, hit->drum + 1, turned,
                            tp_planner_turn_peak_rps());
    earliest = turned;
    double impact = hit->impact_s < 0 ? earliest : fmax(hit->impact_s, earliest);
    r->stroke.impact_s = impact;
    r->stroke.lead_s = tp_sim_live_lead_s(&sim->live, hit->variation, hit->dynamic, tempo_bpm);
    r->stroke.from_top = from_top;
    r->onset_s = impact;
    if (check_room(sim, hit, &r->stroke, impact, err) != 0 ||
        tp_live_add(e, r, hit->id, err) != 0)
        return -1;
    if (planned_impact_s)
        *planned_impact_s = impact;
    return 0;
}

void tp_simulation_use_set(struct tp_simulation *sim, const struct tp_drum_set *set)
{
    tp_engine_use_set(sim->engine, set);
}

int tp_simulation_cancel_hit(struct tp_simulation *sim, int id)
{
    struct engine *e = sim->engine;
    if (!tp_live_cancel_id(e, id))
        return 0;
    tp_live_note_strokes(e);
    tp_engine_replan(e, NULL);
    return 1;
}

int tp_simulation_live_pending(const struct tp_simulation *sim)
{
    return tp_live_unresolved(sim->engine);
}

int tp_simulation_clear_hits(struct tp_simulation *sim)
{
    struct engine *e = sim->engine;
    int cancelled = tp_live_cancel(e);
    if (cancelled > 0) {
        tp_live_note_strokes(e);
        tp_engine_replan(e, NULL);
    }
    return cancelled;
}

double tp_simulation_hand_free_s(struct tp_simulation *sim, enum tp_hand hand,
                                 enum tp_variation variation, enum tp_dynamic dynamic,
                                 double tempo_bpm)
{
    struct engine *e = sim->engine;
    const struct stroke_record *before, *after;
    tp_live_neighbours(e, hand, INFINITY, &before, &after);
    if (!before)
        return -INFINITY;
    struct tp_stroke stroke = {.hand = hand,
                               .unit = tp_gesture_db_find(sim->config.db, e->grip, variation,
                                                          TP_ONE_THIRD, e->performer),
                               .tempo_bpm = tempo_bpm,
                               .dynamic = dynamic,
                               .target_r = tp_location_radius(TP_ONE_THIRD),
                               .note = -1};
    return before->onset_s + needed_gap_s(sim, &before->stroke, &stroke);
}

int tp_simulation_set_grip(struct tp_simulation *sim, enum tp_grip grip, struct tp_error *err)
{
    if (grip != TP_GERMAN && grip != TP_FRENCH)
        return tp_error_set(err, "", 0, 0, "grip: expected german or french");
    sim->config.grip = grip;
    if (grip == sim->engine->grip) {
        sim->pending_grip = 0;
        return 0;
    }
    if (tp_engine_idle(sim->engine))
        return rebuild_engine(sim, grip, sim->engine->performer, err);
    sim->pending_grip = 1;
    sim->next_grip = grip;
    return 0;
}

int tp_simulation_set_gains(struct tp_simulation *sim, const char *joint, double ks, double kd,
                            struct tp_error *err)
{
    int dof = -1;
    for (int d = 0; d < TP_ARM_DOF && joint; d++)
        if (strcmp(joint, tp_arm_dof_name((enum tp_arm_dof)d)) == 0)
            dof = d;
    if (dof < 0)
        return tp_error_set(err, "", 0, 0,
                            "gains: unknown joint \"%s\"; expected shoulder_z, shoulder_y, "
                            "shoulder_x, elbow_flex, forearm_roll, wrist_flex, wrist_dev, "
                            "grip_y or grip_z",
                            joint ? joint : "");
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

double tp_simulation_torso_yaw_rad(const struct tp_simulation *sim)
{
    struct tp_torso_state torso;
    tp_body_read_torso(sim->engine->body, &torso);
    return torso.yaw_rad;
}

void tp_simulation_turn_axis(const struct tp_simulation *sim, double axis_m[2])
{
    const struct tp_skeleton *sk = tp_planner_skeleton(sim->engine->planner);
    axis_m[0] = sk->spine_m[0];
    axis_m[1] = sk->spine_m[1];
}

void tp_simulation_angles(const struct tp_simulation *sim,
                          double angles_rad[TP_HAND_COUNT][TP_ARM_DOF])
{
    for (int h = 0; h < TP_HAND_COUNT; h++)
        tp_body_read_angles(sim->engine->body, (enum tp_hand)h, angles_rad[h]);
}

void tp_simulation_pose(const struct tp_simulation *sim, struct tp_arm_pose pose[TP_HAND_COUNT])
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
