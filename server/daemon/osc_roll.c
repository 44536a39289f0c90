/* osc_roll.c — the live roll (/roll), on the step loop.
 *
 * A roll is a run of live hits of the variation roll: the engine's roll
 * strokes (the gesture database's roll units, played at their hand's beat,
 * half the roll's rate, as a score's roll is: planner.h, tp_note_stroke), on
 * one drum at its roll rate (tp_roll_rate_hz, as a score's roll without
 * `rate N`), the hands alternating from the right (or from the hand free
 * sooner after strokes already planned). Each stroke is queued
 * when its impact is at most its preparation time and ROLL_AHEAD_PERIODS
 * periods away, so that the planner knows it while the same hand's stroke
 * before it is still under way (the hand goes from one stroke into the
 * next, as in a score's roll) and no more are waiting than that.
 *
 * /roll 0 ends the roll after the stroke in flight, the next to land
 * (within one stroke period, on its way down): the strokes queued after it
 * are cancelled, so that no stroke starts after the reply, and the other
 * hand, on its way up for its next stroke, goes back to rest.
 *
 * /dynamic while rolling moves the strokes' dynamic to the new one at
 * ROLL_SWELL_STEPS_PER_S dynamics per second, by the same in-between
 * dynamics (tp_stroke.dynamic_step) a score's hairpin uses.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "osc_daemon.h"
#include "score.h"

/* Strokes known ahead of the one in preparation, in periods of the roll. */
#define ROLL_AHEAD_PERIODS 2.0

/* How fast a roll's dynamic follows /dynamic: dynamics per second. pp to ff
 * takes 1 s, about 7 strokes on a low drum and 10 on a high one, so that
 * each stroke is at most about two thirds of a dynamic louder than the one
 * before (an even swell, not a step), while a change of one dynamic is
 * heard within 0.2 s, two or three strokes. */
#define ROLL_SWELL_STEPS_PER_S 5.0

/* The dynamic of a stroke at t_s: the last stroke's, moved towards the
 * roll's dynamic by at most ROLL_SWELL_STEPS_PER_S over the time between. */
static double level_at(const struct tp_osc_roll *roll, double t_s)
{
    double most = ROLL_SWELL_STEPS_PER_S * fmax(t_s - roll->level_s, 0.0);
    double change = (double)roll->dynamic - roll->level;
    return roll->level + fmax(-most, fmin(most, change));
}

/* A level as a dynamic and the way to the next louder one. */
static void split_level(double level, enum tp_dynamic *dynamic, double *step)
{
    int whole = (int)floor(level);
    if (whole < TP_PP)
        whole = TP_PP;
    if (whole >= TP_FF) {
        *dynamic = TP_FF;
        *step = 0.0;
        return;
    }
    *dynamic = (enum tp_dynamic)whole;
    *step = fmin(fmax(level - whole, 0.0), 1.0);
}

static double roll_latency_s(const struct tp_osc_daemon *daemon)
{
    const struct tp_osc_roll *roll = &daemon->live.roll;
    return fmax(tp_simulation_roll_latency_s(daemon->sim, roll->dynamic, roll->rate_hz), 0.0);
}

static struct tp_osc_pending_hit *pending_of(struct tp_osc_live *live, int id)
{
    struct tp_osc_pending_hit *pending = &live->pending[id % TP_LIVE_STROKES_MAX];
    return pending->id == id ? pending : NULL;
}

/* Queues the roll's next stroke (as soon as possible for the first). */
static int queue_stroke(struct tp_osc_daemon *daemon, double *planned_s, struct tp_error *err)
{
    struct tp_osc_live *live = &daemon->live;
    struct tp_osc_roll *roll = &live->roll;
    double now = tp_osc_now_s(daemon);
    double level = roll->next_s < 0 ? (double)roll->dynamic : level_at(roll, roll->next_s);
    struct tp_hit hit = {.hand = roll->hand,
                         .variation = TP_ROLL,
                         .location = roll->location,
                         .tempo_bpm = live->tempo_bpm,
                         .impact_s = roll->next_s,
                         .drum = roll->drum,
                         .pitch_hz = roll->pitch_hz,
                         .rate_hz = roll->rate_hz,
                         .stroke = roll->stroke};
    split_level(level, &hit.dynamic, &hit.dynamic_step);
    struct tp_osc_pending_hit *pending = tp_osc_pending_new(live);
    if (!pending)
        return tp_error_set(err, "", 0, 0,
                            "%d live strokes are already waiting or under way (the most there "
                            "may be)",
                            TP_LIVE_STROKES_MAX);
    hit.id = pending->id;
    if (tp_simulation_hit(daemon->sim, &hit, planned_s, err) != 0) {
        pending->id = -1;
        return -1;
    }
    *pending = (struct tp_osc_pending_hit){.id = hit.id,
                                           .hand = hit.hand,
                                           .variation = TP_ROLL,
                                           .drum = hit.drum,
                                           .received_s = now,
                                           .wanted_mono_s = NAN,
                                           .planned_s = *planned_s,
                                           .reply = roll->reply};
    live->pending_count++;
    roll->queued[roll->queued_count] = hit.id;
    roll->queued_s[roll->queued_count++] = *planned_s;
    roll->level = level;
    roll->level_s = *planned_s;
    roll->next_s = *planned_s + 1.0 / roll->rate_hz;
    roll->hand = (enum tp_hand)(roll->hand ^ 1);
    roll->stroke++;
    return 0;
}

static void reply_roll(struct tp_osc_daemon *daemon, const struct tp_osc_reply_to *to,
                       enum tp_osc_outgoing_kind kind, double at_s, int strokes)
{
    const struct tp_osc_roll *roll = &daemon->live.roll;
    struct tp_osc_outgoing record = {.kind = kind, .to = *to};
    record.u.roll.hand = roll->hand;
    record.u.roll.in_ms = fmax(at_s - tp_osc_now_s(daemon), 0.0) * 1e3;
    record.u.roll.rate_hz = roll->rate_hz;
    record.u.roll.strokes = strokes;
    tp_osc_push_outgoing(daemon, &record);
}

/* Why a roll cannot start now, or NULL. */
static const char *cannot_start(const struct tp_osc_live *live)
{
    if (live->playing)
        return "a score is playing: send /score/stop first";
    if (live->pending_body)
        return "a grip change waits for the strokes before it: roll once it is done";
    return NULL;
}

/* The drum, location and dynamic of a /roll 1; 0, or -1 with err. */
static int take_words(struct tp_osc_daemon *daemon, const struct tp_osc_hit *asked,
                      struct tp_error *err)
{
    struct tp_osc_live *live = &daemon->live;
    struct tp_osc_roll *roll = &live->roll;
    int drum = 0;
    double pitch_hz = 0;
    struct tp_osc_hit words = *asked;
    if (roll->on && words.drum.by == TP_OSC_DRUM_NONE)
        words.drum = (struct tp_osc_drum_choice){TP_OSC_DRUM_NUMBER, roll->drum + 1};
    if (tp_osc_drums_for_hit(daemon, &words, tp_osc_now_s(daemon), &drum, &pitch_hz, err) != 0)
        return -1;
    roll->drum = drum;
    roll->pitch_hz = pitch_hz;
    roll->rate_hz = tp_roll_rate_hz(pitch_hz);
    if (asked->location >= 0 || !roll->on)
        roll->location =
            asked->location >= 0 ? (enum tp_location)asked->location : live->location;
    if (asked->dynamic >= 0 || !roll->on)
        roll->dynamic = asked->dynamic >= 0 ? (enum tp_dynamic)asked->dynamic : live->dynamic;
    return 0;
}

/* The first stroke: of the hand that can begin soonest after the strokes
 * already planned (a /hit just before the roll, say), with the other hand
 * free one period later; as soon as possible when both are free. */
static void first_stroke(struct tp_osc_daemon *daemon)
{
    struct tp_osc_roll *roll = &daemon->live.roll;
    double free_s[TP_HAND_COUNT];
    for (int h = 0; h < TP_HAND_COUNT; h++)
        free_s[h] = tp_simulation_hand_free_s(daemon->sim, (enum tp_hand)h, TP_ROLL,
                                              roll->dynamic, daemon->live.tempo_bpm);
    double period_s = 1.0 / roll->rate_hz;
    double right_s = fmax(free_s[TP_RIGHT], free_s[TP_LEFT] - period_s);
    double left_s = fmax(free_s[TP_LEFT], free_s[TP_RIGHT] - period_s);
    roll->hand = left_s < right_s ? TP_LEFT : TP_RIGHT;
    double at_s = fmin(left_s, right_s);
    roll->next_s = at_s > tp_osc_now_s(daemon) ? at_s : -1.0;
}

static void start(struct tp_osc_daemon *daemon, const struct tp_osc_loop_command *command)
{
    struct tp_osc_roll *roll = &daemon->live.roll;
    struct tp_error err;
    const char *why = cannot_start(&daemon->live);
    if (why) {
        tp_osc_push_message(daemon, &command->reply, "/roll", why);
        return;
    }
    struct tp_osc_roll before = *roll;
    if (take_words(daemon, &command->osc.hit, &err) != 0) {
        *roll = before;
        tp_osc_push_error(daemon, &command->reply, "/roll", &err);
        return;
    }
    roll->reply = command->reply;
    daemon->live.motion_sender = command->reply;
    if (roll->on) { /* a change: from the next stroke queued on */
        reply_roll(daemon, &command->reply, TP_OSC_OUT_ROLL_PLANNED, roll->next_s, 0);
        return;
    }
    roll->stroke = 0;
    roll->queued_count = 0;
    first_stroke(daemon);
    enum tp_hand first_hand = roll->hand;
    roll->level = (double)roll->dynamic;
    roll->level_s = tp_osc_now_s(daemon);
    double first_s = 0;
    if (queue_stroke(daemon, &first_s, &err) != 0) {
        tp_osc_push_error(daemon, &command->reply, "/roll", &err);
        return;
    }
    roll->on = 1;
    struct tp_osc_outgoing record = {.kind = TP_OSC_OUT_ROLL_PLANNED, .to = command->reply};
    record.u.roll.hand = first_hand;
    record.u.roll.in_ms = (first_s - tp_osc_now_s(daemon)) * 1e3;
    record.u.roll.rate_hz = roll->rate_hz;
    tp_osc_push_outgoing(daemon, &record);
}

/* Forgets the queued stroke at place i. */
static void unqueue(struct tp_osc_roll *roll, int i)
{
    roll->queued_count--;
    memmove(roll->queued + i, roll->queued + i + 1, (roll->queued_count - i) * sizeof(int));
    memmove(roll->queued_s + i, roll->queued_s + i + 1,
            (roll->queued_count - i) * sizeof(double));
}

static void stop(struct tp_osc_daemon *daemon, const struct tp_osc_loop_command *command)
{
    struct tp_osc_live *live = &daemon->live;
    struct tp_osc_roll *roll = &live->roll;
    if (!roll->on) {
        reply_roll(daemon, &command->reply, TP_OSC_OUT_ROLL_ENDED, 0.0, 0);
        return;
    }
    int strokes = roll->stroke;
    for (int i = roll->queued_count - 1; i >= 1; i--) {
        struct tp_osc_pending_hit *pending = pending_of(live, roll->queued[i]);
        if (tp_simulation_cancel_hit(daemon->sim, roll->queued[i]) && pending)
            tp_osc_pending_end(live, pending);
        unqueue(roll, i);
        strokes--;
    }
    roll->on = 0;
    double last_s = roll->queued_count > 0 ? roll->queued_s[roll->queued_count - 1] : 0.0;
    reply_roll(daemon, &command->reply, TP_OSC_OUT_ROLL_ENDED, last_s, strokes);
}

void tp_osc_roll_command(struct tp_osc_daemon *daemon,
                         const struct tp_osc_loop_command *command)
{
    if (command->osc.on)
        start(daemon, command);
    else
        stop(daemon, command);
}

void tp_osc_roll_dynamic(struct tp_osc_daemon *daemon, enum tp_dynamic dynamic)
{
    struct tp_osc_roll *roll = &daemon->live.roll;
    if (roll->on)
        roll->dynamic = dynamic;
}

void tp_osc_roll_stroke_done(struct tp_osc_live *live, int id)
{
    struct tp_osc_roll *roll = &live->roll;
    for (int i = 0; i < roll->queued_count; i++)
        if (roll->queued[i] == id) {
            unqueue(roll, i);
            return;
        }
}

void tp_osc_roll_forget(struct tp_osc_live *live)
{
    live->roll.on = 0;
    live->roll.queued_count = 0;
}

void tp_osc_roll_after_step(struct tp_osc_daemon *daemon)
{
    struct tp_osc_roll *roll = &daemon->live.roll;
    double now = tp_osc_now_s(daemon);
    /* a stroke the engine never reported on (its event lost) is let go */
    while (roll->queued_count > 0 && roll->queued_s[0] + 1.0 < now)
        unqueue(roll, 0);
    if (!roll->on)
        return;
    double ahead_s = roll_latency_s(daemon) + ROLL_AHEAD_PERIODS / roll->rate_hz;
    while (roll->on && roll->queued_count < TP_OSC_ROLL_QUEUED_MAX &&
           roll->next_s - now <= ahead_s) {
        struct tp_error err;
        double planned_s = 0;
        if (queue_stroke(daemon, &planned_s, &err) == 0)
            continue;
        roll->on = 0;
        char text[sizeof err.msg + 80];
        snprintf(text, sizeof text, "stroke %d: %s; the roll ended", roll->stroke, err.msg);
        tp_osc_push_message(daemon, &roll->reply, "/roll", text);
    }
}
