/* osc_loop.c — the daemon's real-time step loop (server/doc/architecture.md, "The daemon"):
 * the simulation of simulation.h stepped at a fixed rate against
 * CLOCK_MONOTONIC, the live end of the paper's Figure 1.
 *
 * In: commands from the OSC thread (a lock-free queue), applied between
 * steps. Out: impacts, contact ends, tips, poses and replies as records for
 * the sender thread (a second lock-free queue). Nothing here allocates,
 * locks, blocks or does I/O: a score's strokes and every body come prepared
 * from the OSC side and are swapped in (planning the prepared strokes is
 * linear in the notes). The loop never builds a body or measures a body's
 * live leads itself: a /grip or /score/play whose body did not come with
 * it is refused with /error rather than stall the steps.
 *
 * Simulated time t falls at CLOCK_MONOTONIC origin + t (osc_clock.h), which
 * is how a bundle's timetag becomes an impact time.
 */
#include "osc_daemon.h"

#include <math.h>
#include <stdio.h>
#include <time.h>
#include <stdlib.h>
#include <string.h>

#include "score.h"

/* Commands applied before one step at most, so that a burst cannot stall
 * it, and of them /hit commands (each plans a stroke: tens of us). */
#define TP_OSC_COMMANDS_PER_STEP 32
#define TP_OSC_HITS_PER_STEP 4
/* A command whose own work (the CPU time of the loop's thread, not the
 * time the system gave other threads meanwhile) holds the loop longer than
 * this is logged: the simulation plans a score or rebuilds the body in it,
 * and the clock then skips ahead. */
#define TP_OSC_SLOW_COMMAND_S 0.01
/* A looping score's next round is planned this long before its first
 * onset: more than a stroke's preparation (about 0.66 s, /status). */
#define TP_OSC_LOOP_LOOKAHEAD_S 1.5
/* While absurd gains (/gains) make the watchdog reset the body at every
 * step, one log line a second says so, with the count, instead of a line a
 * millisecond that would fill the outgoing queue. */
#define TP_OSC_WATCHDOG_LOG_EVERY_S 1.0
/* A stall that made the clock skip steps counts as the loop's own when the
 * step before it used this much CPU time (half the stall that skips): the
 * rest are the scheduler's, which kept the thread waiting to run. */
#define TP_OSC_BUSY_STEP_NS ((int64_t)(TP_LOOP_STALL_S * 0.5e9))
/* The /tip stream's rate (server/doc/osc.md: 100 Hz). */
#define TP_OSC_TIP_RATE_HZ 100.0
/* How far ahead and how far in the past a /hit's timetag may be, s
 * (timpanistd(1)): further ahead is refused rather than kept for hours, and
 * a hit more than a second late is no longer the one that was asked for. */
#define TP_OSC_HIT_AHEAD_MAX_S 60.0
#define TP_OSC_HIT_LATE_MAX_S 1.0
/* A timetagged hit whose impact lands further than this from its timetag
 * (in wall-clock time: after a stall that skipped steps, say) is reported
 * to its sender. */
#define TP_OSC_HIT_ERROR_REPORT_MS 2.0

void tp_osc_live_init(struct tp_osc_live *live, int performer)
{
    memset(live, 0, sizeof *live);
    live->performer = performer;
    live->body_performer = performer;
    live->grip = TP_GERMAN;
    live->variation = TP_LEGATO;
    live->location = TP_ONE_THIRD;
    live->dynamic = TP_MF;
    live->tempo_bpm = 90.0;
    for (int v = 0; v < TP_VARIATION_COUNT; v++)
        live->latency_ms[v] = -1.0;
    for (int i = 0; i < TP_LIVE_STROKES_MAX; i++)
        live->pending[i].id = -1;
    tp_osc_drums_init(&live->drums);
}

void tp_osc_push_outgoing(struct tp_osc_daemon *daemon, const struct tp_osc_outgoing *record)
{
    if (tp_queue_push(daemon->outgoing, record) != 0) {
        atomic_fetch_add_explicit(&daemon->outgoing_dropped, 1, memory_order_relaxed);
        return;
    }
    sem_post(&daemon->outgoing_ready);
}

void tp_osc_push_error(struct tp_osc_daemon *daemon, const struct tp_osc_reply_to *to,
                       const char *address, const struct tp_error *err)
{
    struct tp_osc_outgoing record = {.kind = TP_OSC_OUT_ERROR, .to = *to};
    char formatted[sizeof record.u.text - 32];
    if (!err->file[0] && err->line == 0)
        snprintf(formatted, sizeof formatted, "%s", err->msg);
    else
        tp_error_format(err, formatted, sizeof formatted);
    snprintf(record.u.text, sizeof record.u.text, "%.24s: %s", address, formatted);
    tp_osc_push_outgoing(daemon, &record);
}

void tp_osc_push_message(struct tp_osc_daemon *daemon, const struct tp_osc_reply_to *to,
                         const char *address, const char *message)
{
    struct tp_error err;
    tp_error_set(&err, "", 0, 0, "%s", message);
    tp_osc_push_error(daemon, to, address, &err);
}

void tp_osc_free_retired(struct tp_score *score, struct tp_prepared_score *prepared,
                         struct tp_prepared_body *body)
{
    tp_prepared_score_free(prepared);
    if (score) {
        tp_score_free(score);
        free(score);
    }
    tp_prepared_body_free(body);
}

/* Hands what the loop no longer needs to the sender thread to free. */
static void retire(struct tp_osc_daemon *daemon, struct tp_score *score,
                   struct tp_prepared_score *prepared, struct tp_prepared_body *body)
{
    if (!score && !prepared && !body)
        return;
    struct tp_osc_outgoing record = {.kind = TP_OSC_OUT_RETIRE_SCORE};
    record.u.retired.score = score;
    record.u.retired.prepared = prepared;
    record.u.retired.body = body;
    if (tp_queue_push(daemon->outgoing, &record) == 0) {
        sem_post(&daemon->outgoing_ready);
        return;
    }
    tp_osc_free_retired(score, prepared, body);
}

static double now_s(const struct tp_osc_daemon *daemon)
{
    return tp_simulation_time_s(daemon->sim);
}

static double monotonic_to_sim_s(const struct tp_osc_daemon *daemon, double mono_s)
{
    return mono_s - (double)daemon->clock.origin_ns * 1e-9;
}

static double sim_to_monotonic_s(const struct tp_osc_daemon *daemon, double sim_s)
{
    return sim_s + (double)daemon->clock.origin_ns * 1e-9;
}

/* A free slot of the pending hits and a fresh id for it (the engine holds
 * as many live strokes as there are slots, so one is free whenever the
 * engine takes a hit). */
static struct tp_osc_pending_hit *new_pending(struct tp_osc_live *live)
{
    for (int i = 0; i < TP_LIVE_STROKES_MAX; i++) {
        int slot = (int)((live->hit_serial + i) % TP_LIVE_STROKES_MAX);
        if (live->pending[slot].id >= 0)
            continue;
        long serial =
            (live->hit_serial + i) / TP_LIVE_STROKES_MAX % (INT32_MAX / TP_LIVE_STROKES_MAX);
        live->hit_serial += i + 1;
        live->pending[slot].id = (int)(serial * TP_LIVE_STROKES_MAX + slot);
        return &live->pending[slot];
    }
    return NULL;
}

static void end_pending(struct tp_osc_live *live, struct tp_osc_pending_hit *pending);

struct tp_osc_pending_hit *tp_osc_pending_new(struct tp_osc_live *live)
{
    return new_pending(live);
}

void tp_osc_pending_end(struct tp_osc_live *live, struct tp_osc_pending_hit *pending)
{
    end_pending(live, pending);
}

double tp_osc_now_s(const struct tp_osc_daemon *daemon)
{
    return now_s(daemon);
}

static struct tp_osc_pending_hit *find_pending(struct tp_osc_live *live, int id)
{
    if (id < 0)
        return NULL;
    struct tp_osc_pending_hit *pending = &live->pending[id % TP_LIVE_STROKES_MAX];
    return pending->id == id ? pending : NULL;
}

static void end_pending(struct tp_osc_live *live, struct tp_osc_pending_hit *pending)
{
    pending->id = -1;
    live->pending_count--;
}

/* Refuses a timetag too far ahead or behind; 0 when it may be played. */
static int check_timetag(struct tp_osc_daemon *daemon,
                         const struct tp_osc_loop_command *command)
{
    if (isnan(command->wanted_mono_s))
        return 0;
    double ahead_s = command->wanted_mono_s - tp_monotonic_s();
    char text[160];
    if (ahead_s > TP_OSC_HIT_AHEAD_MAX_S)
        snprintf(text, sizeof text, "timetag %.1f s ahead: at most %.0f s ahead", ahead_s,
                 TP_OSC_HIT_AHEAD_MAX_S);
    else if (ahead_s < -TP_OSC_HIT_LATE_MAX_S)
        snprintf(text, sizeof text, "timetag %.1f s in the past: at most %.0f s late", -ahead_s,
                 TP_OSC_HIT_LATE_MAX_S);
    else
        return 0;
    tp_osc_push_message(daemon, &command->reply, "/hit", text);
    return -1;
}

/* Holds a /hit until the /grip's body waiting for the hits before it is
 * swapped in; 1 when held (or refused as too many), 0 to play it now. */
static int hold_for_grip(struct tp_osc_daemon *daemon,
                         const struct tp_osc_loop_command *command)
{
    struct tp_osc_live *live = &daemon->live;
    if (!live->pending_body || live->playing)
        return 0;
    if (live->held_count == TP_OSC_HELD_HITS_MAX) {
        char text[200];
        snprintf(text, sizeof text,
                 "%d hits already wait for the grip to change (after the %d hits before "
                 "it): send /hit/clear to cancel them",
                 TP_OSC_HELD_HITS_MAX, live->pending_count);
        tp_osc_push_message(daemon, &command->reply, "/hit", text);
        return 1;
    }
    live->held[(live->held_first + live->held_count++) % TP_OSC_HELD_HITS_MAX] = *command;
    return 1;
}

static void reply_planned(struct tp_osc_daemon *daemon,
                          const struct tp_osc_loop_command *command, enum tp_hand hand,
                          double planned_s, double late_s)
{
    struct tp_osc_outgoing record = {.kind = TP_OSC_OUT_HIT_PLANNED, .to = command->reply};
    record.u.planned.hand = hand;
    record.u.planned.in_ms = (planned_s - now_s(daemon)) * 1e3;
    record.u.planned.late_ms = late_s * 1e3;
    tp_osc_push_outgoing(daemon, &record);
}

static void loop_hit(struct tp_osc_daemon *daemon, const struct tp_osc_loop_command *command)
{
    struct tp_osc_live *live = &daemon->live;
    const struct tp_osc_hit *asked = &command->osc.hit;
    live->motion_sender = command->reply;
    if (live->roll.on) {
        tp_osc_push_message(daemon, &command->reply, "/hit",
                            "a roll is playing: /roll 0 ends it (no single hit comes between "
                            "its strokes)");
        return;
    }
    if (check_timetag(daemon, command) != 0 || hold_for_grip(daemon, command))
        return;
    struct tp_hit hit = {
        .hand = asked->hand,
        .variation =
            asked->variation < 0 ? live->variation : (enum tp_variation)asked->variation,
        .location = asked->location < 0 ? live->location : (enum tp_location)asked->location,
        .dynamic = asked->dynamic < 0 ? live->dynamic : (enum tp_dynamic)asked->dynamic,
        .tempo_bpm = live->tempo_bpm,
        .impact_s = -1.0,
    };
    int timed = !isnan(command->wanted_mono_s);
    if (timed) /* a timetag before the simulation's time 0 is as soon as possible */
        hit.impact_s = fmax(monotonic_to_sim_s(daemon, command->wanted_mono_s), 0.0);
    double planned_s = 0;
    struct tp_error err;
    if (tp_osc_drums_for_hit(daemon, asked, timed ? hit.impact_s : now_s(daemon), &hit.drum,
                             &hit.pitch_hz, &err) != 0) {
        tp_osc_push_error(daemon, &command->reply, "/hit", &err);
        return;
    }
    struct tp_osc_pending_hit *pending = new_pending(live);
    hit.id = pending ? pending->id : -1;
    if (!pending || tp_simulation_hit(daemon->sim, &hit, &planned_s, &err) != 0) {
        if (pending)
            pending->id = -1;
        else
            tp_error_set(&err, "", 0, 0,
                         "%d live strokes are already waiting or under way (the most there "
                         "may be): wait for them to play or clear them",
                         TP_LIVE_STROKES_MAX);
        tp_osc_push_error(daemon, &command->reply, "/hit", &err);
        return;
    }
    double late_s =
        timed ? fmax(0.0, sim_to_monotonic_s(daemon, planned_s) - command->wanted_mono_s) : 0.0;
    *pending = (struct tp_osc_pending_hit){
        .id = hit.id,
        .hand = hit.hand,
        .variation = hit.variation,
        .drum = hit.drum,
        .received_s = monotonic_to_sim_s(daemon, command->received_mono_s),
        .wanted_mono_s = command->wanted_mono_s,
        .planned_s = planned_s,
        .on_time = timed && late_s < 1e-4,
        .reply = command->reply,
    };
    live->pending_count++;
    reply_planned(daemon, command, hit.hand, planned_s, late_s);
}

static int same_sender(const struct tp_osc_reply_to *a, const struct tp_osc_reply_to *b)
{
    return strcmp(a->host, b->host) == 0 && strcmp(a->port, b->port) == 0;
}

/* One /error to each sender of the pending hits marked `cancelled`, saying
 * how many of theirs went and why; unmarks them. */
static void tell_cancelled(struct tp_osc_daemon *daemon, char *cancelled, const char *why)
{
    struct tp_osc_live *live = &daemon->live;
    for (int i = 0; i < TP_LIVE_STROKES_MAX; i++) {
        if (!cancelled[i])
            continue;
        const struct tp_osc_pending_hit *first = &live->pending[i];
        int count = 0;
        for (int j = i; j < TP_LIVE_STROKES_MAX; j++)
            if (cancelled[j] && same_sender(&live->pending[j].reply, &first->reply)) {
                cancelled[j] = 0;
                count++;
            }
        char text[160];
        snprintf(text, sizeof text, "%d of your hits still to come cancelled by %s", count,
                 why);
        tp_osc_push_message(daemon, &first->reply, "/hit", text);
    }
}

int tp_osc_loop_clear_hits(struct tp_osc_daemon *daemon, const char *why)
{
    struct tp_osc_live *live = &daemon->live;
    tp_simulation_clear_hits(daemon->sim);
    tp_osc_roll_forget(live);
    char cancelled[TP_LIVE_STROKES_MAX] = {0};
    int cleared = live->pending_count + live->held_count;
    for (int i = 0; i < TP_LIVE_STROKES_MAX; i++)
        cancelled[i] = live->pending[i].id >= 0;
    tell_cancelled(daemon, cancelled, why);
    for (int i = 0; i < TP_LIVE_STROKES_MAX; i++)
        if (live->pending[i].id >= 0)
            end_pending(live, &live->pending[i]);
    for (; live->held_count > 0; live->held_count--) {
        const struct tp_osc_loop_command *held = &live->held[live->held_first];
        live->held_first = (live->held_first + 1) % TP_OSC_HELD_HITS_MAX;
        char text[160];
        snprintf(text, sizeof text, "a hit waiting for the grip to change cancelled by %s",
                 why);
        tp_osc_push_message(daemon, &held->reply, "/hit", text);
    }
    return cleared;
}

static void loop_hit_clear(struct tp_osc_daemon *daemon,
                           const struct tp_osc_loop_command *command)
{
    struct tp_osc_outgoing record = {.kind = TP_OSC_OUT_HIT_CLEARED, .to = command->reply};
    record.u.cleared = tp_osc_loop_clear_hits(daemon, "/hit/clear");
    tp_osc_push_outgoing(daemon, &record);
}

/* The command's score becomes the loaded one (the one it replaces is
 * retired unless it is playing). */
static void replace_loaded(struct tp_osc_daemon *daemon,
                           const struct tp_osc_loop_command *command)
{
    struct tp_osc_live *live = &daemon->live;
    if (live->loaded != live->playing)
        retire(daemon, live->loaded, live->loaded_prepared, NULL);
    live->loaded = command->score;
    live->loaded_prepared = command->prepared;
    live->loaded_has_body = command->score_brings_body;
}

static void loop_score_loaded(struct tp_osc_daemon *daemon,
                              const struct tp_osc_loop_command *command)
{
    replace_loaded(daemon, command);
    struct tp_osc_outgoing record = {.kind = TP_OSC_OUT_SCORE_LOADED, .to = command->reply};
    record.u.loaded.notes = command->score->note_count;
    record.u.loaded.duration_s = command->score->end_s;
    tp_osc_push_outgoing(daemon, &record);
    tp_osc_drums_score_loaded(daemon, command->score);
}

/* Stops the score being played and lets go of it: the simulation is told
 * to stop before the score is freed, so that it cannot read it again. */
static void stop_playing(struct tp_osc_daemon *daemon)
{
    struct tp_osc_live *live = &daemon->live;
    if (!live->playing)
        return;
    tp_simulation_stop_score(daemon->sim);
    if (live->playing != live->loaded)
        retire(daemon, live->playing, live->playing_prepared, NULL);
    live->playing = NULL;
    live->playing_prepared = NULL;
}

static int start_score(struct tp_osc_daemon *daemon, struct tp_error *err)
{
    struct tp_osc_live *live = &daemon->live;
    double offset_s = now_s(daemon);
    if (tp_simulation_play_prepared(daemon->sim, live->loaded_prepared, offset_s, err) != 0)
        return -1;
    if (live->playing && live->playing != live->loaded)
        retire(daemon, live->playing, live->playing_prepared, NULL);
    live->playing = live->loaded;
    live->playing_prepared = live->loaded_prepared;
    tp_osc_drums_score_plays(daemon, live->playing);
    live->score_offset_s = offset_s;
    live->next_onset_s = offset_s + live->loaded->end_s;
    return 0;
}

/* Does the simulated body fit the loaded score's grip and performer? */
static int body_fits_loaded(const struct tp_osc_daemon *daemon)
{
    const struct tp_osc_live *live = &daemon->live;
    if (live->loaded->note_count <= 0)
        return 1;
    enum tp_grip grip;
    int performer;
    tp_prepared_score_grip(live->loaded_prepared, &grip, &performer);
    return grip == tp_simulation_grip(daemon->sim) && performer == live->body_performer;
}

/* Plays the loaded score, or the fresh copy of it that came with the
 * /score/play (with a body of its own) when the simulated body is of
 * another grip or performer. Refused rather than built here when no body
 * fits. */
static void loop_score_play(struct tp_osc_daemon *daemon,
                            const struct tp_osc_loop_command *command)
{
    struct tp_osc_live *live = &daemon->live;
    live->motion_sender = command->reply;
    if (command->score)
        replace_loaded(daemon, command);
    if (!live->loaded) {
        tp_osc_push_message(daemon, &command->reply, "/score/play",
                            "no score loaded: send /score/load or /score/text first");
        return;
    }
    int fits = body_fits_loaded(daemon);
    if (!fits && !live->loaded_has_body) {
        tp_osc_push_message(daemon, &command->reply, "/score/play",
                            "the body changed meanwhile: send /score/play again");
        return;
    }
    enum tp_grip grip = tp_simulation_grip(daemon->sim);
    int performer = live->body_performer;
    if (live->loaded->note_count > 0)
        tp_prepared_score_grip(live->loaded_prepared, &grip, &performer);
    struct tp_error err;
    tp_osc_loop_clear_hits(daemon, "/score/play");
    if (start_score(daemon, &err) != 0) {
        tp_osc_push_error(daemon, &command->reply, "/score/play", &err);
        return;
    }
    live->body_performer = performer;
    if (!fits)
        live->loaded_has_body = 0; /* it now holds the body swapped out */
}

/* Plans the looping score's next round to begin where the last one ends,
 * at the /tempo tempo once one was sent (the round's first tempo becomes
 * it, the rest scaled alike). */
static void queue_round(struct tp_osc_daemon *daemon)
{
    struct tp_osc_live *live = &daemon->live;
    const struct tp_score *score = live->playing;
    double scale = live->tempo_sent && score->note_count > 0
                       ? score->notes[0].tempo_bpm / live->tempo_bpm
                       : 1.0;
    double length_s = (score->end_s - score->start_s) * scale;
    struct tp_error err;
    if (!(length_s > 0)) {
        tp_error_set(&err, "", 0, 0, "a score of no length cannot loop");
    } else if (tp_simulation_queue_prepared(daemon->sim, live->playing_prepared,
                                            live->next_onset_s, scale, &err) == 0) {
        live->score_offset_s = live->next_onset_s - score->start_s * scale;
        live->next_onset_s += length_s;
        return;
    }
    tp_osc_push_message(daemon, &(struct tp_osc_reply_to){"", ""}, "/score/loop", err.msg);
    stop_playing(daemon);
}

/* Loops the playing score ahead of its end, or ends it once its last
 * motion is over. */
static void loop_score_progress(struct tp_osc_daemon *daemon)
{
    struct tp_osc_live *live = &daemon->live;
    if (!live->playing)
        return;
    double t = now_s(daemon);
    if (live->looping && live->playing == live->loaded) {
        if (t >= live->next_onset_s - TP_OSC_LOOP_LOOKAHEAD_S)
            queue_round(daemon);
        return;
    }
    if (t >= live->next_onset_s && tp_simulation_score_end_s(daemon->sim) < t)
        stop_playing(daemon);
}

static void fill_status(struct tp_osc_daemon *daemon, struct tp_osc_status *status)
{
    const struct tp_osc_live *live = &daemon->live;
    const struct tp_loop_clock *clock = &daemon->clock;
    struct tp_simulation_stats stats;
    tp_simulation_stats(daemon->sim, &stats);
    memset(status, 0, sizeof *status);
    status->playing = live->playing != NULL;
    status->looping = live->looping;
    status->tips_on = live->tips_on;
    status->ready = tp_simulation_stance(daemon->sim);
    status->time_s = now_s(daemon);
    status->rate_hz = clock->rate_hz;
    status->steps = clock->step;
    status->steps_late = clock->steps_late;
    status->steps_skipped = clock->steps_skipped;
    status->steps_skipped_busy = live->steps_skipped_busy;
    status->steps_late_busy = live->steps_late_busy;
    status->steps_due =
        (long)((double)(tp_monotonic_ns() - daemon->started_ns) * 1e-9 * clock->rate_hz);
    status->worst_late_ms = clock->worst_late_s * 1e3;
    status->p99_late_ms = tp_loop_clock_quantile_s(clock, 0.99) * 1e3;
    status->commands_refused = atomic_load(&daemon->commands_refused);
    status->outgoing_dropped = atomic_load(&daemon->outgoing_dropped);
    status->impacts = live->impacts;
    status->watchdog_resets = stats.watchdog_resets;
    status->loaded_notes = live->loaded ? live->loaded->note_count : 0;
    status->grip = tp_simulation_grip(daemon->sim);
    status->grip_next = live->pending_body ? (int)live->grip : -1;
    status->hits_pending = live->pending_count;
    status->hits_held = live->held_count;
    status->variation = live->variation;
    status->location = live->location;
    status->dynamic = live->dynamic;
    status->tempo_bpm = live->tempo_bpm;
    for (int v = 0; v < TP_SINGLE_VARIATION_COUNT; v++) {
        status->preparation_ms[v] =
            1e3 * tp_simulation_hit_latency_s(daemon->sim, (enum tp_variation)v, live->dynamic,
                                              live->tempo_bpm);
        status->latency_ms[v] = live->latency_ms[v];
    }
    status->timetag_hits = live->timetag_hits;
    status->timetag_error_ms = live->timetag_error_ms;
    status->timetag_worst_ms = live->timetag_worst_ms;
    status->drums = live->drums;
    status->rolling = live->roll.on;
    status->roll_dynamic = live->roll.on ? live->roll.dynamic : live->dynamic;
    status->roll_level = live->roll.on ? live->roll.level : (double)live->dynamic;
    status->roll_rate_hz = live->roll.on ? live->roll.rate_hz : 0.0;
}

static void loop_status(struct tp_osc_daemon *daemon, const struct tp_osc_loop_command *command)
{
    struct tp_osc_outgoing record = {.kind = TP_OSC_OUT_STATUS, .to = command->reply};
    fill_status(daemon, &record.u.status);
    tp_osc_push_outgoing(daemon, &record);
}

static void loop_pose(struct tp_osc_daemon *daemon, const struct tp_osc_loop_command *command)
{
    struct tp_osc_outgoing record = {.kind = TP_OSC_OUT_POSE, .to = command->reply};
    tp_simulation_pose(daemon->sim, record.u.pose);
    tp_osc_push_outgoing(daemon, &record);
}

/* Swaps a /grip's body in once the hands are idle and no score plays (a
 * score keeps the body it started with to its end); the old one goes to
 * the sender thread to be freed. */
static void loop_body_swap(struct tp_osc_daemon *daemon)
{
    struct tp_osc_live *live = &daemon->live;
    if (!live->pending_body || live->playing ||
        !tp_simulation_swap_body(daemon->sim, live->pending_body))
        return;
    retire(daemon, NULL, NULL, live->pending_body);
    live->pending_body = NULL;
    live->body_performer = live->performer;
    while (live->held_count > 0) {
        struct tp_osc_loop_command held = live->held[live->held_first];
        live->held_first = (live->held_first + 1) % TP_OSC_HELD_HITS_MAX;
        live->held_count--;
        loop_hit(daemon, &held);
    }
}

/* The ready stance as /live/ready asked, at the live defaults (after any of
 * them changed). */
static void update_stance(struct tp_osc_daemon *daemon,
                          const struct tp_osc_loop_command *command)
{
    struct tp_osc_live *live = &daemon->live;
    struct tp_error err;
    if (tp_simulation_set_stance(daemon->sim, live->ready, live->variation, live->location,
                                 live->dynamic, live->tempo_bpm, &err) != 0) {
        live->ready = tp_simulation_stance(daemon->sim);
        tp_osc_push_error(daemon, &command->reply, "/live/ready", &err);
    }
}

static void loop_settings(struct tp_osc_daemon *daemon,
                          const struct tp_osc_loop_command *command)
{
    struct tp_osc_live *live = &daemon->live;
    const struct tp_osc_command *osc = &command->osc;
    struct tp_error err;
    switch (osc->kind) {
    case TP_OSC_GRIP:
        if (command->body) {
            retire(daemon, NULL, NULL, live->pending_body);
            live->pending_body = command->body;
            live->grip = osc->grip;
            loop_body_swap(daemon); /* at once when idle: a /hit after it plays with it */
        } else if (osc->grip == tp_simulation_grip(daemon->sim) &&
                   live->body_performer == live->performer) {
            live->grip = osc->grip;
        } else {
            tp_osc_push_message(daemon, &command->reply, "/grip",
                                "the body changed meanwhile: send /grip again");
        }
        break;
    case TP_OSC_VARIATION: live->variation = osc->variation; break;
    case TP_OSC_LOCATION: live->location = osc->location; break;
    case TP_OSC_DYNAMIC:
        live->dynamic = osc->dynamic;
        tp_osc_roll_dynamic(daemon, osc->dynamic);
        break;
    case TP_OSC_TEMPO:
        live->tempo_bpm = osc->tempo_bpm;
        live->tempo_sent = 1;
        break;
    case TP_OSC_LIVE_READY: live->ready = osc->on; break;
    case TP_OSC_SCORE_LOOP: live->looping = osc->on; break;
    case TP_OSC_TIPS: live->tips_on = osc->on; break;
    case TP_OSC_GAINS:
        live->motion_sender = command->reply;
        if (tp_simulation_set_gains(daemon->sim, osc->joint, osc->ks, osc->kd, &err) != 0)
            tp_osc_push_error(daemon, &command->reply, "/gains", &err);
        break;
    case TP_OSC_GAINS_AUTO: tp_simulation_auto_gains(daemon->sim); break;
    default: break;
    }
    if (live->ready || osc->kind == TP_OSC_LIVE_READY)
        update_stance(daemon, command);
}

static void loop_command(struct tp_osc_daemon *daemon,
                         const struct tp_osc_loop_command *command)
{
    switch (command->osc.kind) {
    case TP_OSC_HIT: loop_hit(daemon, command); break;
    case TP_OSC_ROLL: tp_osc_roll_command(daemon, command); break;
    case TP_OSC_HIT_CLEAR: loop_hit_clear(daemon, command); break;
    case TP_OSC_SCORE_LOAD:
    case TP_OSC_SCORE_TEXT: loop_score_loaded(daemon, command); break;
    case TP_OSC_SCORE_PLAY: loop_score_play(daemon, command); break;
    case TP_OSC_SCORE_STOP:
        daemon->live.motion_sender = command->reply;
        tp_osc_loop_clear_hits(daemon, "/score/stop");
        stop_playing(daemon);
        break;
    case TP_OSC_STATUS: loop_status(daemon, command); break;
    case TP_OSC_POSE: loop_pose(daemon, command); break;
    case TP_OSC_DRUMS: tp_osc_drums_set(daemon, command); break;
    case TP_OSC_TUNE: tp_osc_drums_tune(daemon, command); break;
    case TP_OSC_SUBSCRIBE: {
        struct tp_osc_reply_to to;
        snprintf(to.host, sizeof to.host, "%s", command->osc.host);
        snprintf(to.port, sizeof to.port, "%d", command->osc.port);
        tp_osc_drums_announce(daemon, &to);
        break;
    }
    default: loop_settings(daemon, command); break;
    }
}

/* A live hit's first contact: its latency, and its timing error in
 * wall-clock time when it was timetagged (a stall that skipped steps moved
 * the clock's origin since it was planned: the impact is late by that much,
 * which its sender is told). */
static void note_live_impact(struct tp_osc_daemon *daemon, const struct tp_impact *impact)
{
    struct tp_osc_live *live = &daemon->live;
    struct tp_osc_pending_hit *pending = find_pending(live, impact->hit);
    if (!pending || !impact->primary)
        return;
    if (pending->variation == TP_ROLL)
        tp_osc_roll_stroke_done(live, pending->id);
    live->latency_ms[pending->variation] = (impact->time_s - pending->received_s) * 1e3;
    if (pending->on_time) {
        double error_ms =
            (sim_to_monotonic_s(daemon, impact->time_s) - pending->wanted_mono_s) * 1e3;
        live->timetag_hits++;
        live->timetag_error_ms = error_ms;
        if (fabs(error_ms) > fabs(live->timetag_worst_ms))
            live->timetag_worst_ms = error_ms;
        if (fabs(error_ms) > TP_OSC_HIT_ERROR_REPORT_MS) {
            char text[200];
            snprintf(text, sizeof text,
                     "the %s hand's impact landed %.1f ms %s its timetag (%ld steps skipped "
                     "so far: the daemon was stalled or stopped)",
                     tp_hand_name(impact->hand), fabs(error_ms),
                     error_ms > 0 ? "after" : "before", daemon->clock.steps_skipped);
            tp_osc_push_message(daemon, &pending->reply, "/hit", text);
        }
    }
    end_pending(live, pending);
}

/* A live hit the engine will not play: its sender is told why. */
static void note_unplayed(struct tp_osc_daemon *daemon, const struct tp_event *event)
{
    struct tp_osc_pending_hit *pending = find_pending(&daemon->live, event->impact.hit);
    if (!pending)
        return;
    char text[240];
    int rolled = pending->variation == TP_ROLL;
    snprintf(text, sizeof text, "the %s hand's %s planned for %.3f s was not played: %s",
             tp_hand_name(pending->hand), rolled ? "roll stroke" : "hit", pending->planned_s,
             event->message);
    tp_osc_push_message(daemon, &pending->reply, rolled ? "/roll" : "/hit", text);
    if (rolled)
        tp_osc_roll_stroke_done(&daemon->live, pending->id);
    end_pending(&daemon->live, pending);
}

/* A watchdog reset reported (an /error to every subscriber and to the
 * sender of the last command that moved the body, and a log line) at once,
 * or, within TP_OSC_WATCHDOG_LOG_EVERY_S of the last report, counted for
 * the next (watchdog_flush); returns 0 when it is only counted. */
static int watchdog_log(struct tp_osc_live *live, const struct tp_event *event, double t_s,
                        struct tp_osc_outgoing *record)
{
    live->watchdog_unlogged++;
    if (live->watchdog_logged && t_s - live->watchdog_logged_s < TP_OSC_WATCHDOG_LOG_EVERY_S)
        return 0;
    record->kind = TP_OSC_OUT_FAULT;
    record->to = live->motion_sender;
    if (live->watchdog_unlogged > 1)
        snprintf(record->u.text, sizeof record->u.text,
                 "watchdog: %s (and %ld more resets since %.3f s)", event->message,
                 live->watchdog_unlogged - 1, live->watchdog_logged_s);
    else
        snprintf(record->u.text, sizeof record->u.text, "watchdog: %s", event->message);
    live->watchdog_logged = 1;
    live->watchdog_logged_s = t_s;
    live->watchdog_unlogged = 0;
    return 1;
}

/* The resets only counted, reported once TP_OSC_WATCHDOG_LOG_EVERY_S has
 * passed, so that every one is told. */
static void watchdog_flush(struct tp_osc_daemon *daemon)
{
    struct tp_osc_live *live = &daemon->live;
    double t_s = now_s(daemon);
    if (live->watchdog_unlogged == 0 ||
        t_s - live->watchdog_logged_s < TP_OSC_WATCHDOG_LOG_EVERY_S)
        return;
    struct tp_osc_outgoing record = {.kind = TP_OSC_OUT_FAULT, .to = live->motion_sender};
    snprintf(record.u.text, sizeof record.u.text,
             "watchdog: %ld more body resets to the ready pose since %.3f s",
             live->watchdog_unlogged, live->watchdog_logged_s);
    live->watchdog_logged_s = t_s;
    live->watchdog_unlogged = 0;
    tp_osc_push_outgoing(daemon, &record);
}

/* One pending hit a step is looked at: one the engine never reported on
 * (its event lost to a full event queue) is let go 5 s after its impact. */
static void sweep_pending(struct tp_osc_daemon *daemon)
{
    struct tp_osc_live *live = &daemon->live;
    struct tp_osc_pending_hit *pending =
        &live->pending[daemon->clock.step % TP_LIVE_STROKES_MAX];
    if (pending->id >= 0 && pending->planned_s + 5.0 < now_s(daemon) &&
        tp_simulation_live_pending(daemon->sim) < live->pending_count)
        end_pending(live, pending);
}

static void loop_events(struct tp_osc_daemon *daemon)
{
    struct tp_event event;
    while (tp_simulation_next_event(daemon->sim, &event)) {
        struct tp_osc_outgoing record = {.to = {"", ""}};
        switch (event.kind) {
        case TP_EVENT_IMPACT:
            daemon->live.impacts++;
            note_live_impact(daemon, &event.impact);
            record.kind = TP_OSC_OUT_IMPACT;
            record.u.impact = event.impact;
            break;
        case TP_EVENT_CONTACT_END:
            record.kind = TP_OSC_OUT_CONTACT_END;
            record.u.impact = event.impact;
            break;
        case TP_EVENT_HIT_UNPLAYED: note_unplayed(daemon, &event); continue;
        default:
            if (!watchdog_log(&daemon->live, &event, now_s(daemon), &record))
                continue;
            break;
        }
        tp_osc_push_outgoing(daemon, &record);
    }
}

static void loop_tips(struct tp_osc_daemon *daemon, long tip_every_steps)
{
    if (!daemon->live.tips_on || daemon->clock.step % tip_every_steps != 0)
        return;
    struct tp_osc_outgoing record = {.kind = TP_OSC_OUT_TIPS, .to = {"", ""}};
    tp_simulation_tips(daemon->sim, record.u.tips_m[TP_LEFT], record.u.tips_m[TP_RIGHT]);
    tp_osc_push_outgoing(daemon, &record);
}

/* The CPU time this thread has used, ns. */
static int64_t thread_cpu_ns(void)
{
    struct timespec now;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
    return (int64_t)now.tv_sec * 1000000000 + now.tv_nsec;
}

/* Applies the commands waiting, a bounded number, until a stop is asked. */
static void loop_commands(struct tp_osc_daemon *daemon)
{
    struct tp_osc_loop_command command;
    int hits = 0;
    for (int i = 0; i < TP_OSC_COMMANDS_PER_STEP && !atomic_load(daemon->stop); i++) {
        const struct tp_osc_loop_command *next = tp_queue_peek(daemon->commands);
        if (!next || (next->osc.kind == TP_OSC_HIT && hits++ == TP_OSC_HITS_PER_STEP))
            break;
        tp_queue_pop(daemon->commands, &command);
        int64_t start_ns = tp_monotonic_ns();
        int64_t start_cpu_ns = thread_cpu_ns();
        atomic_store_explicit(&daemon->busy_command, (int)command.osc.kind,
                              memory_order_relaxed);
        loop_command(daemon, &command);
        atomic_store_explicit(&daemon->busy_command, -1, memory_order_relaxed);
        double own_s = (double)(thread_cpu_ns() - start_cpu_ns) * 1e-9;
        if (own_s <= TP_OSC_SLOW_COMMAND_S)
            continue;
        double took_s = (double)(tp_monotonic_ns() - start_ns) * 1e-9;
        struct tp_osc_outgoing record = {.kind = TP_OSC_OUT_LOG};
        snprintf(record.u.text, sizeof record.u.text,
                 "%s held the step loop for %.0f ms (%.0f ms of its own work)",
                 tp_osc_address(command.osc.kind), took_s * 1e3, own_s * 1e3);
        tp_osc_push_outgoing(daemon, &record);
    }
}

/* Waits for the next step. own_backlog_ns is how late the loop's own work
 * alone would have made this step (the CPU time of the steps before beyond
 * their periods, run from their deadlines without a pause): a step that
 * begins a full period late with a backlog of a period or more was made
 * late by the loop itself (steps_late_busy), and so were the steps skipped
 * then; steps skipped after a step that used the CPU for
 * TP_OSC_BUSY_STEP_NS or more are counted in steps_skipped_busy. */
static void wait_for_step(struct tp_osc_daemon *daemon, int64_t *own_backlog_ns,
                          int64_t last_step_cpu_ns)
{
    struct tp_loop_clock *clock = &daemon->clock;
    long skipped_before = clock->steps_skipped;
    double lateness_s = tp_loop_clock_wait(clock);
    long skipped = clock->steps_skipped - skipped_before;
    if (lateness_s * clock->rate_hz >= 1.0 &&
        (double)*own_backlog_ns * 1e-9 * clock->rate_hz >= 1.0)
        daemon->live.steps_late_busy += 1 + skipped;
    if (last_step_cpu_ns >= TP_OSC_BUSY_STEP_NS)
        daemon->live.steps_skipped_busy += skipped;
    *own_backlog_ns -= (int64_t)((double)skipped * 1e9 / clock->rate_hz);
    if (*own_backlog_ns < 0)
        *own_backlog_ns = 0;
}

void tp_osc_loop_apply(struct tp_osc_daemon *daemon, const struct tp_osc_loop_command *command)
{
    loop_command(daemon, command);
}

void tp_osc_loop_after_step(struct tp_osc_daemon *daemon)
{
    loop_events(daemon);
    watchdog_flush(daemon);
    sweep_pending(daemon);
    loop_score_progress(daemon);
    tp_osc_roll_after_step(daemon);
    tp_osc_drums_after_step(daemon);
}

void tp_osc_loop_run(struct tp_osc_daemon *daemon)
{
    long tip_every_steps = lround(daemon->clock.rate_hz / TP_OSC_TIP_RATE_HZ);
    if (tip_every_steps < 1)
        tip_every_steps = 1;
    tp_loop_clock_start(&daemon->clock, daemon->clock.rate_hz);
    daemon->started_ns = daemon->clock.origin_ns;
    int64_t period_ns = (int64_t)(1e9 / daemon->clock.rate_hz);
    int64_t own_backlog_ns = 0, last_step_cpu_ns = 0;
    while (!atomic_load(daemon->stop)) {
        wait_for_step(daemon, &own_backlog_ns, last_step_cpu_ns);
        int64_t step_start_cpu_ns = thread_cpu_ns();
        loop_commands(daemon);
        loop_body_swap(daemon);
        atomic_store_explicit(&daemon->body_grip, (int)tp_simulation_grip(daemon->sim),
                              memory_order_relaxed);
        atomic_store_explicit(&daemon->body_performer, daemon->live.body_performer,
                              memory_order_relaxed);
        tp_simulation_step(daemon->sim);
        loop_tips(daemon, tip_every_steps);
        tp_osc_loop_after_step(daemon);
        last_step_cpu_ns = thread_cpu_ns() - step_start_cpu_ns;
        own_backlog_ns = own_backlog_ns + last_step_cpu_ns - period_ns;
        if (own_backlog_ns < 0)
            own_backlog_ns = 0;
    }
    tp_osc_loop_clear_hits(daemon, "the daemon's stop");
    stop_playing(daemon);
    atomic_store(&daemon->loop_done, 1);
}
