/* osc_sender.c — the daemon's sender thread (serve.h): the step loop's
 * outgoing records turned into OSC messages (/impact, /contact/end, /tip,
 * /pose, /status, /hit/planned, /score/loaded, /drum, /error) and sent to a
 * command's sender or to every subscriber; the scores and bodies the loop
 * retires freed here, off the loop.
 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

#include "serve.h"

static void add_pair_f(lo_message message, const char *key, double value)
{
    lo_message_add_string(message, key);
    lo_message_add_float(message, (float)value);
}

static void add_pair_i(lo_message message, const char *key, long value)
{
    lo_message_add_string(message, key);
    lo_message_add_int32(message, (int32_t)value);
}

static void add_pair_s(lo_message message, const char *key, const char *value)
{
    lo_message_add_string(message, key);
    lo_message_add_string(message, value);
}

/* The live set in /status: drums N, setup, then for each drum
 * drum "I:SIZE:PITCH", its pitch_hz and how long until its pedal has moved. */
static void add_drums(lo_message message, const struct tp_osc_drums *drums, double time_s)
{
    add_pair_i(message, "drums", drums->set.count);
    add_pair_s(message, "setup", drums->set.setup == TP_SETUP_GERMAN ? "german" : "american");
    for (int d = 0; d < drums->set.count; d++) {
        char name[24], text[48];
        snprintf(text, sizeof text, "%d:%g:%s", d + 1, drums->set.drums[d].size_in,
                 tp_pitch_name(drums->pitch_hz[d], name, sizeof name));
        add_pair_s(message, "drum", text);
        add_pair_f(message, "drum_pitch_hz", drums->pitch_hz[d]);
        add_pair_f(message, "drum_ready_in_ms",
                   drums->ready_s[d] > time_s ? (drums->ready_s[d] - time_s) * 1e3 : 0.0);
    }
}

/* /status: key value pairs, in this order (timpanistd(1)). */
static lo_message status_message(struct serve *serve, const struct tp_osc_status *status)
{
    lo_message message = lo_message_new();
    add_pair_s(message, "state", status->playing ? "playing" : "idle");
    add_pair_f(message, "time_s", status->time_s);
    add_pair_f(message, "rate_hz", status->rate_hz);
    add_pair_i(message, "steps", status->steps);
    add_pair_i(message, "steps_late", status->steps_late);
    add_pair_i(message, "steps_skipped", status->steps_skipped);
    add_pair_i(message, "steps_skipped_busy", status->steps_skipped_busy);
    add_pair_i(message, "steps_late_busy", status->steps_late_busy);
    add_pair_i(message, "steps_due", status->steps_due);
    add_pair_f(message, "late_worst_ms", status->worst_late_ms);
    add_pair_f(message, "late_p99_ms", status->p99_late_ms);
    struct tp_subscribers_figures subscribers;
    tp_subscribers_figures(&serve->daemon.subscribers, &subscribers);
    add_pair_i(message, "subscribers", subscribers.count);
    for (int i = 0; i < subscribers.count; i++)
        add_pair_s(message, "subscriber", subscribers.names[i]);
    add_pair_i(message, "sends_failed", subscribers.sends_failed);
    add_pair_i(message, "subscribers_dropped_refusing", subscribers.dropped_refusing);
    add_pair_i(message, "subscribers_lapsed", subscribers.expired);
    add_pair_i(message, "replies_withheld", tp_reply_budget_withheld(&serve->replies));
    add_pair_i(message, "commands_refused", status->commands_refused);
    add_pair_i(message, "events_dropped", status->outgoing_dropped);
    add_pair_i(message, "impacts", status->impacts);
    add_pair_i(message, "watchdog_resets", status->watchdog_resets);
    add_pair_i(message, "score_notes", status->loaded_notes);
    add_pair_i(message, "loop", status->looping);
    add_pair_i(message, "tips", status->tips_on);
    add_pair_i(message, "ready", status->ready);
    add_pair_s(message, "grip", tp_grip_name(status->grip));
    add_pair_s(message, "grip_next",
               status->grip_next >= 0 ? tp_grip_name((enum tp_grip)status->grip_next) : "none");
    add_pair_i(message, "hits_pending", status->hits_pending);
    add_pair_i(message, "hits_held", status->hits_held);
    add_pair_s(message, "variation", tp_variation_name(status->variation));
    add_pair_s(message, "location", tp_location_name(status->location));
    add_pair_s(message, "dynamic", tp_dynamic_name(status->dynamic));
    add_pair_f(message, "tempo_bpm", status->tempo_bpm);
    add_pair_i(message, "rolling", status->rolling);
    add_pair_s(message, "roll_dynamic", tp_dynamic_name(status->roll_dynamic));
    add_pair_f(message, "roll_level", status->roll_level);
    add_pair_f(message, "roll_rate_hz", status->roll_rate_hz);
    for (int v = 0; v < TP_SINGLE_VARIATION_COUNT; v++) {
        char key[64];
        snprintf(key, sizeof key, "preparation_ms_%s", tp_variation_name((enum tp_variation)v));
        add_pair_f(message, key, status->preparation_ms[v]);
        snprintf(key, sizeof key, "latency_ms_%s", tp_variation_name((enum tp_variation)v));
        add_pair_f(message, key, status->latency_ms[v]);
    }
    add_pair_i(message, "timetag_hits", status->timetag_hits);
    add_pair_f(message, "timetag_error_ms", status->timetag_error_ms);
    add_pair_f(message, "timetag_worst_ms", status->timetag_worst_ms);
    add_drums(message, &status->drums, status->time_s);
    return message;
}

static void add_point(lo_message message, const double point_m[3])
{
    for (int k = 0; k < 3; k++)
        lo_message_add_float(message, (float)point_m[k]);
}

static void send_impact(struct serve *serve, const struct tp_osc_outgoing *record)
{
    const struct tp_impact *impact = &record->u.impact;
    lo_message message = lo_message_new();
    lo_message_add_string(message, tp_hand_name(impact->hand));
    if (record->kind == TP_OSC_OUT_IMPACT) {
        lo_message_add_float(message, (float)impact->x_m);
        lo_message_add_float(message, (float)impact->y_m);
        lo_message_add_float(message, (float)impact->r);
        lo_message_add_float(message, (float)impact->theta_rad);
        lo_message_add_float(message, (float)impact->velocity_mps);
        lo_message_add_float(message, (float)impact->force_n);
        lo_message_add_int32(message, impact->note);
        lo_message_add_int32(message, impact->drum);
        lo_message_add_float(message, (float)impact->pitch_hz);
    } else {
        lo_message_add_float(message, (float)impact->contact_ms);
        lo_message_add_float(message, (float)impact->impulse_ns);
    }
    const char *address = record->kind != TP_OSC_OUT_IMPACT ? "/contact/end"
                          : impact->primary                 ? "/impact"
                                                            : "/rebound";
    tp_subscribers_send(&serve->daemon.subscribers, address, message);
    lo_message_free(message);
    tp_serve_log(serve, 2, "%s %s", address, tp_hand_name(impact->hand));
}

static void send_drum(struct serve *serve, const struct tp_osc_outgoing *record)
{
    lo_message message = lo_message_new();
    lo_message_add_int32(message, record->u.drum.index);
    lo_message_add_float(message, (float)record->u.drum.size_in);
    lo_message_add_float(message, (float)record->u.drum.pitch_hz);
    lo_message_add_float(message, (float)record->u.drum.x_m);
    lo_message_add_float(message, (float)record->u.drum.y_m);
    if (record->to.host[0])
        tp_serve_send_to(serve, &record->to, "/drum", message);
    else
        tp_subscribers_send(&serve->daemon.subscribers, "/drum", message);
    lo_message_free(message);
}

static void send_per_hand(struct serve *serve, const struct tp_osc_outgoing *record)
{
    for (int hand = 0; hand < TP_HAND_COUNT; hand++) {
        lo_message message = lo_message_new();
        lo_message_add_string(message, tp_hand_name((enum tp_hand)hand));
        if (record->kind == TP_OSC_OUT_TIPS) {
            add_point(message, record->u.tips_m[hand]);
            tp_subscribers_send(&serve->daemon.subscribers, "/tip", message);
        } else {
            const struct tp_arm_pose *pose = &record->u.pose[hand];
            add_point(message, pose->shoulder_m);
            add_point(message, pose->elbow_m);
            add_point(message, pose->wrist_m);
            add_point(message, pose->fulcrum_m);
            add_point(message, pose->tip_m);
            tp_serve_send_to(serve, &record->to, "/pose", message);
        }
        lo_message_free(message);
    }
}

static void send_reply(struct serve *serve, const struct tp_osc_outgoing *record)
{
    lo_message message;
    const char *address;
    if (record->kind == TP_OSC_OUT_STATUS) {
        message = status_message(serve, &record->u.status);
        address = "/status";
    } else if (record->kind == TP_OSC_OUT_HIT_PLANNED) {
        message = lo_message_new();
        lo_message_add_string(message, tp_hand_name(record->u.planned.hand));
        lo_message_add_float(message, (float)record->u.planned.in_ms);
        lo_message_add_float(message, (float)record->u.planned.late_ms);
        address = "/hit/planned";
    } else if (record->kind == TP_OSC_OUT_ROLL_PLANNED) {
        message = lo_message_new();
        lo_message_add_string(message, tp_hand_name(record->u.roll.hand));
        lo_message_add_float(message, (float)record->u.roll.in_ms);
        lo_message_add_float(message, (float)record->u.roll.rate_hz);
        address = "/roll/planned";
    } else if (record->kind == TP_OSC_OUT_ROLL_ENDED) {
        message = lo_message_new();
        lo_message_add_int32(message, record->u.roll.strokes);
        lo_message_add_float(message, (float)record->u.roll.in_ms);
        address = "/roll/ended";
    } else if (record->kind == TP_OSC_OUT_HIT_CLEARED) {
        message = lo_message_new();
        lo_message_add_int32(message, record->u.cleared);
        address = "/hit/cleared";
    } else {
        message = lo_message_new();
        lo_message_add_int32(message, record->u.loaded.notes);
        lo_message_add_float(message, (float)record->u.loaded.duration_s);
        address = "/score/loaded";
    }
    tp_serve_send_to(serve, &record->to, address, message);
    lo_message_free(message);
}

/* A fault (a watchdog reset): logged, and an /error to every subscriber
 * and to the sender of the command behind it when that is not one. */
static void send_fault(struct serve *serve, const struct tp_osc_outgoing *record)
{
    tp_serve_log(serve, 0, "%s", record->u.text);
    lo_message message = lo_message_new();
    lo_message_add_string(message, record->u.text);
    tp_subscribers_send(&serve->daemon.subscribers, "/error", message);
    lo_message_free(message);
    if (record->to.host[0] &&
        !tp_subscribers_has(&serve->daemon.subscribers, record->to.host, atoi(record->to.port)))
        tp_serve_reply_error(serve, &record->to, record->u.text);
}

static void deliver(struct serve *serve, const struct tp_osc_outgoing *record)
{
    switch (record->kind) {
    case TP_OSC_OUT_IMPACT:
    case TP_OSC_OUT_CONTACT_END: send_impact(serve, record); break;
    case TP_OSC_OUT_TIPS:
    case TP_OSC_OUT_POSE: send_per_hand(serve, record); break;
    case TP_OSC_OUT_ERROR:
        if (record->to.host[0])
            tp_serve_reply_error(serve, &record->to, record->u.text);
        else
            tp_serve_log(serve, 0, "%s", record->u.text);
        break;
    case TP_OSC_OUT_FAULT: send_fault(serve, record); break;
    case TP_OSC_OUT_LOG: tp_serve_log(serve, 0, "%s", record->u.text); break;
    case TP_OSC_OUT_DRUM: send_drum(serve, record); break;
    case TP_OSC_OUT_RETIRE_SCORE:
        tp_osc_free_retired(record->u.retired.score, record->u.retired.prepared,
                            record->u.retired.body);
        break;
    default: send_reply(serve, record); break;
    }
}

/* After a stop signal, gives the step loop TP_STOP_GRACE_NS to come back;
 * a loop still inside a simulation call then is not waited for: nothing is
 * left to write, so the process ends at once with status 0. */
static void stop_if_loop_stuck(struct serve *serve, int64_t *stop_seen_ns)
{
    if (!atomic_load(&tp_serve_stop_requested) || atomic_load(&serve->daemon.loop_done))
        return;
    int64_t now_ns = tp_monotonic_ns();
    if (*stop_seen_ns == 0)
        *stop_seen_ns = now_ns;
    if (now_ns - *stop_seen_ns < TP_STOP_GRACE_NS)
        return;
    int busy = atomic_load(&serve->daemon.busy_command);
    fprintf(stderr, "timpanistd: stopped while the step loop was busy in %s\n",
            busy >= 0 ? tp_osc_address((enum tp_osc_command_kind)busy) : "a step");
    _exit(0);
}

void *tp_serve_sender_main(void *user)
{
    struct serve *serve = user;
    struct tp_osc_outgoing record;
    int64_t stop_seen_ns = 0;
    for (;;) {
        while (tp_queue_pop(serve->daemon.outgoing, &record))
            deliver(serve, &record);
        stop_if_loop_stuck(serve, &stop_seen_ns);
        if (!atomic_load(&serve->sender_running))
            break;
        struct timespec until;
        clock_gettime(CLOCK_REALTIME, &until);
        until.tv_nsec += 10 * 1000000;
        if (until.tv_nsec >= 1000000000) {
            until.tv_sec++;
            until.tv_nsec -= 1000000000;
        }
        sem_timedwait(&serve->daemon.outgoing_ready, &until);
    }
    while (tp_queue_pop(serve->daemon.outgoing, &record))
        deliver(serve, &record);
    return NULL;
}
