/* simulation_prepared.c — preparation off the real-time thread (see
 * simulation.h): a score's strokes and leads, or a body of another grip
 * with its live leads, made from the configuration alone on any thread,
 * then swapped into a running simulation in O(notes) or O(1).
 */
#include "simulation_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct tp_prepared_score {
    const struct tp_score *score;
    enum tp_grip grip;
    int performer;
    struct stroke_record *records; /* impacts at the score's own times */
    int count;
    struct tp_prepared_body *body; /* a body of the score's grip, or NULL */
};

/* Keeps the score strokes whose impact is less than a second past, first in
 * the array; the contacts' strokes follow the move. */
static int keep_recent_strokes(struct engine *e)
{
    int kept = 0;
    for (int i = 0; i < e->stroke_count; i++) {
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
    e->stroke_count = kept;
    return kept;
}

int tp_simulation_queue_prepared(struct tp_simulation *sim,
                                 const struct tp_prepared_score *prepared, double first_onset_s,
                                 double time_scale, struct tp_error *err)
{
    struct engine *e = sim->engine;
    if (!(time_scale > 0 && isfinite(time_scale)) || !isfinite(first_onset_s))
        return tp_error_set(err, "", 0, 0, "loop: expected a finite onset and a scale > 0");
    if (prepared->count > 0 &&
        (prepared->grip != e->grip || prepared->performer != e->performer))
        return tp_error_set(err, "", 0, 0, "loop: the score's grip is not the body's");
    int kept = keep_recent_strokes(e);
    if (tp_engine_reserve(e, kept + prepared->count, err) != 0)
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
            e->stroke_count = kept + i;
            tp_live_note_strokes(e);
            return -1;
        }
    }
    e->stroke_count = kept + prepared->count;
    tp_live_note_strokes(e);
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
    tp_engine_free(prepared->engine);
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
    tp_engine_restart(fresh, old->time_s);
    tp_engine_use_set(fresh, &old->set);
    fresh->stats = old->stats;
    sim->engine = fresh;
    prepared->engine = old;
    sim->live = prepared->live;
    sim->live_ready = 1;
    sim->config.grip = fresh->grip;
    sim->pending_grip = 0;
    tp_sim_apply_stance(sim);
}

/* The strokes and leads of a non-empty score, as tp_simulation_play_score
 * finds them, with the score's time 0 at simulated time 0. */
static int prepare_records(const struct tp_simulation_config *config,
                           struct tp_prepared_score *p, const struct tp_cancel *cancel,
                           struct tp_error *err)
{
    const struct tp_simulation view = {.config = *config};
    struct engine *model = tp_engine_new(config, p->grip, p->performer);
    p->records = calloc(p->count, sizeof *p->records);
    int status = model && p->records
                     ? 0
                     : tp_error_set(err, "", 0, 0, "out of memory for %d notes", p->count);
    if (status == 0) {
        tp_engine_use_set(model, &p->score->set);
        status = tp_sim_score_strokes(&view, p->score, 0.0, p->records, err);
    }
    if (status == 0)
        status = tp_sim_match_rolls(config, model, p->records, p->count, 0.0, cancel, err);
    if (status == 0)
        status = tp_sim_calibrate_leads(config, model, p->records, p->count, 0.0,
                                        tp_sim_last_onset_s(p->records, p->count) + 0.5,
                                        config->lead_passes, cancel, err);
    tp_engine_free(model);
    return status;
}

struct tp_prepared_score *tp_simulation_prepare_score(const struct tp_simulation_config *config,
                                                      const struct tp_score *score,
                                                      const struct tp_cancel *cancel,
                                                      struct tp_error *err)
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

int tp_simulation_play_prepared(struct tp_simulation *sim, struct tp_prepared_score *prepared,
                                double offset_s, struct tp_error *err)
{
    if (prepared->count <= 0) {
        tp_simulation_stop_score(sim);
        return 0;
    }
    const struct engine *body = prepared->body ? prepared->body->engine : NULL;
    if ((prepared->grip != sim->engine->grip ||
         prepared->performer != sim->engine->performer) &&
        body && body->grip == prepared->grip && body->performer == prepared->performer)
        swap_body_now(sim, prepared->body);
    struct engine *e = sim->engine;
    if (prepared->grip != e->grip || prepared->performer != e->performer)
        return tp_simulation_play_score(sim, prepared->score, offset_s, err);
    if (tp_engine_reserve(e, prepared->count, err) != 0)
        return -1;
    tp_engine_use_set(e, &prepared->score->set);
    for (int i = 0; i < prepared->count; i++) {
        e->strokes[i] = prepared->records[i];
        e->strokes[i].stroke.impact_s += offset_s;
        e->strokes[i].onset_s += offset_s;
    }
    e->stroke_count = prepared->count;
    for (int h = 0; h < TP_HAND_COUNT; h++)
        e->contact_stroke[h] = -1;
    tp_live_note_strokes(e);
    int status = tp_engine_replan(e, err);
    sim->score_end_s = status == 0 ? tp_planner_end_s(e->planner) : -1;
    return status;
}

struct tp_prepared_body *tp_simulation_prepare_body(const struct tp_simulation_config *config,
                                                    enum tp_grip grip, int performer,
                                                    const struct tp_cancel *cancel,
                                                    struct tp_error *err)
{
    struct tp_prepared_body *p = calloc(1, sizeof *p);
    if (p)
        p->engine = tp_engine_new(config, grip, performer);
    if (!p || !p->engine || tp_engine_reserve(p->engine, 0, err) != 0) {
        tp_prepared_body_free(p);
        tp_error_set(err, "", 0, 0, "cannot build the body for performer %d with the %s grip",
                     performer, tp_grip_name(grip));
        return NULL;
    }
    if (tp_sim_measure_live_leads(config, p->engine, &p->live, cancel, err) != 0) {
        tp_prepared_body_free(p);
        return NULL;
    }
    return p;
}

int tp_simulation_swap_body(struct tp_simulation *sim, struct tp_prepared_body *prepared)
{
    if (!tp_engine_idle(sim->engine) || tp_live_unresolved(sim->engine) > 0)
        return 0;
    swap_body_now(sim, prepared);
    return 1;
}
