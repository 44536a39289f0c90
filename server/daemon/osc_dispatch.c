/* osc_dispatch.c — see osc_dispatch.h. Runs on the daemon's OSC thread
 * (liblo's server thread); nothing here touches the simulation being
 * stepped, only the queue to it.
 */
#include "osc_dispatch.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "osc_paths.h"
#include "playable.h"

/* Seconds from the NTP epoch (1900) of OSC timetags to the Unix epoch. */
#define TP_NTP_UNIX_OFFSET_S 2208988800.0

static void log_command(const struct tp_osc_dispatch *dispatch, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

static void log_command(const struct tp_osc_dispatch *dispatch, const char *fmt, ...)
{
    if (dispatch->verbose < 1 || !dispatch->replies.log)
        return;
    char line[512];
    va_list args;
    va_start(args, fmt);
    vsnprintf(line, sizeof line, fmt, args);
    va_end(args);
    dispatch->replies.log(dispatch->replies.user, line);
}

static void reply_error(const struct tp_osc_dispatch *dispatch,
                        const struct tp_osc_reply_to *to, const char *text)
{
    dispatch->replies.error(dispatch->replies.user, to, text);
}

static void reply_load_error(const struct tp_osc_dispatch *dispatch,
                             const struct tp_osc_reply_to *from, const char *address,
                             const struct tp_error *err)
{
    char formatted[sizeof err->msg + sizeof err->file + 40], text[sizeof formatted + 16];
    tp_error_format(err, formatted, sizeof formatted);
    snprintf(text, sizeof text, "%s: %s", address, formatted);
    reply_error(dispatch, from, text);
}

/* ---- stage 1: what is answered here -------------------------------------- */

/* Adds or removes a subscription. Returns 1 for a new subscriber (the step
 * loop then sends it the drums: command->host is made its host), else 0. */
static int handle_subscription(struct tp_osc_dispatch *dispatch, struct tp_osc_command *command,
                               const struct tp_osc_reply_to *from)
{
    const char *host = command->host[0] ? command->host : from->host;
    struct tp_subscribers *subscribers = &dispatch->daemon->subscribers;
    struct tp_error err;
    int subscribe = command->kind == TP_OSC_SUBSCRIBE;
    int fresh = subscribe && !tp_subscribers_has(subscribers, host, command->port);
    int status;
    if (!subscribe && !dispatch->unsubscribe_others && strcmp(host, from->host) != 0)
        status = tp_error_set(&err, "", 0, 0,
                              "%.60s:%d is another host's subscription: a host may remove "
                              "only its own (it lapses unless renewed; --unsubscribe-others "
                              "allows it)",
                              host, command->port);
    else
        status = subscribe ? tp_subscribers_add(subscribers, host, command->port, &err)
                           : tp_subscribers_remove(subscribers, host, command->port, &err);
    if (status != 0) {
        char text[sizeof err.msg + 16];
        snprintf(text, sizeof text, "%s: %s", subscribe ? "/subscribe" : "/unsubscribe",
                 err.msg);
        reply_error(dispatch, from, text);
        return 0;
    }
    log_command(dispatch, "%s %s:%d", subscribe ? "subscribed" : "unsubscribed", host,
                command->port);
    if (fresh && host != command->host)
        snprintf(command->host, sizeof command->host, "%s", host);
    return fresh;
}

/* /drums: the spec parsed as a score's `drums` line (and `setup` line),
 * here on the OSC thread. Returns 0 with *set, or -1 after answering /error. */
static int parse_drums(const struct tp_osc_dispatch *dispatch,
                       const struct tp_osc_command *command, struct tp_drum_set *set,
                       const struct tp_osc_reply_to *from)
{
    static const char *const setups[] = {"american", "german"};
    char text[TP_OSC_DRUMS_SPEC_MAX + 40];
    snprintf(text, sizeof text, "drums %s\nsetup %s\n", command->text,
             setups[command->setup == TP_SETUP_GERMAN]);
    struct tp_score score;
    struct tp_error err;
    if (tp_score_parse(text, "spec", dispatch->performers, &score, &err) != 0) {
        if (err.line == 1 && err.col > 6)
            err.col -= 6; /* columns of the spec itself, without "drums " */
        reply_load_error(dispatch, from, "/drums", &err);
        return -1;
    }
    *set = score.set;
    tp_score_free(&score);
    return 0;
}

/* Reads (/score/load) or parses (/score/text) a score into a new heap score.
 * Returns NULL after answering /error. */
static struct tp_score *load_score(const struct tp_osc_dispatch *dispatch,
                                   const struct tp_osc_command *command,
                                   const struct tp_osc_reply_to *from)
{
    const char *address = command->kind == TP_OSC_SCORE_LOAD ? "/score/load" : "/score/text";
    struct tp_score *score = calloc(1, sizeof *score);
    struct tp_error err;
    char *text = NULL;
    size_t bytes = 0;
    int status = -1;
    if (!score)
        tp_error_set(&err, "", 0, 0, "out of memory");
    else if (command->kind == TP_OSC_SCORE_TEXT)
        status = tp_score_parse(command->text, "text", dispatch->performers, score, &err);
    else if (tp_score_file_read(dispatch->scores_dir, command->text, &text, &bytes, &err) == 0)
        status =
            tp_score_parse_bytes(text, bytes, command->text, dispatch->performers, score, &err);
    free(text);
    if (status == 0 &&
        tp_score_validate(score, dispatch->config->db,
                          command->kind == TP_OSC_SCORE_TEXT ? "text" : command->text,
                          &err) != 0) {
        status = -1;
        tp_score_free(score);
    }
    if (status == 0 && score->note_count > TP_OSC_SCORE_NOTES_MAX) {
        status =
            tp_error_set(&err, command->kind == TP_OSC_SCORE_TEXT ? "text" : command->text, 0,
                         0, "%d notes exceed %d", score->note_count, TP_OSC_SCORE_NOTES_MAX);
        tp_score_free(score);
    }
    if (status == 0)
        return score;
    reply_load_error(dispatch, from, address, &err);
    free(score);
    return NULL;
}

int tp_osc_dispatch_accept(struct tp_osc_dispatch *dispatch, const char *address,
                           const char *types, lo_arg **argv, int argc, size_t length_bytes,
                           const struct tp_osc_reply_to *from,
                           struct tp_osc_loop_command *record)
{
    struct tp_osc_command command;
    struct tp_error err;
    memset(record, 0, sizeof *record);
    if (length_bytes > TP_OSC_MESSAGE_MAX) {
        char text[120];
        snprintf(text, sizeof text, "%.40s: message of %zu bytes exceeds %d bytes", address,
                 length_bytes, TP_OSC_MESSAGE_MAX);
        reply_error(dispatch, from, text);
        return 0;
    }
    if (tp_osc_parse(address, types, argv, argc, &command, &err) != 0) {
        reply_error(dispatch, from, err.msg);
        return 0;
    }
    record->osc = command;
    switch (command.kind) {
    case TP_OSC_PING: dispatch->replies.pong(dispatch->replies.user, from); return 0;
    case TP_OSC_SUBSCRIBE:
    case TP_OSC_UNSUBSCRIBE:
        if (!handle_subscription(dispatch, &command, from))
            return 0;
        record->osc = command;
        return 1;
    case TP_OSC_DRUMS: return parse_drums(dispatch, &command, &record->drums, from) == 0;
    case TP_OSC_SCORE_LOAD:
    case TP_OSC_SCORE_TEXT:
        return (record->score = load_score(dispatch, &command, from)) != NULL;
    default: return 1;
    }
}

/* ---- stage 2: planning and bodies ------------------------------------------ */

/* Is the simulated body (as the loop last published it) of this grip and
 * performer, and the one /grip asked for? */
static int body_is(const struct tp_osc_dispatch *dispatch, enum tp_grip grip, int performer)
{
    const struct tp_osc_daemon *daemon = dispatch->daemon;
    return grip == dispatch->asked_grip && performer == dispatch->config->performer &&
           (int)grip == atomic_load_explicit(&daemon->body_grip, memory_order_relaxed) &&
           performer == atomic_load_explicit(&daemon->body_performer, memory_order_relaxed);
}

/* A copy of score's notes into *copy (empty on failure); its tunings stay
 * with the score, and are in its notes' pitches. */
static int copy_score(const struct tp_score *score, struct tp_score *copy)
{
    *copy = *score;
    copy->notes = NULL;
    copy->tunings = NULL;
    copy->tuning_count = 0;
    if (score->note_count <= 0)
        return 0;
    size_t bytes = (size_t)score->note_count * sizeof *score->notes;
    if (!(copy->notes = malloc(bytes))) {
        memset(copy, 0, sizeof *copy);
        return -1;
    }
    memcpy(copy->notes, score->notes, bytes);
    return 0;
}

/* The strokes of a loaded score, planned here rather than in the step loop,
 * and a body of the score's grip when it is not the one asked by /grip.
 * NULL after answering /error (and freeing the score). */
static struct tp_prepared_score *prepare_score(struct tp_osc_dispatch *dispatch,
                                               const char *address, struct tp_score *score,
                                               int *brings_body,
                                               const struct tp_osc_reply_to *from)
{
    const struct tp_simulation_config *config = dispatch->config;
    struct tp_error err;
    struct tp_prepared_score *prepared =
        tp_simulation_prepare_score(config, score, dispatch->cancel, &err);
    enum tp_grip grip = dispatch->asked_grip;
    int performer = config->performer;
    if (prepared && score->note_count > 0)
        tp_prepared_score_grip(prepared, &grip, &performer);
    struct tp_prepared_body *body = NULL;
    if (prepared && !body_is(dispatch, grip, performer) &&
        !(body = tp_simulation_prepare_body(config, grip, performer, dispatch->cancel, &err))) {
        tp_prepared_score_free(prepared);
        prepared = NULL;
    }
    if (prepared) {
        tp_prepared_score_give_body(prepared, body);
        *brings_body = body != NULL;
        dispatch->pending_grip = grip;
        dispatch->pending_performer = performer;
        return prepared;
    }
    if (!err.file[0])
        snprintf(err.file, sizeof err.file, "%s", "score");
    reply_load_error(dispatch, from, address, &err);
    tp_score_free(score);
    free(score);
    return NULL;
}

/* A new grip's body and live leads, built here (a fraction of a second)
 * rather than in the step loop; none when the grip is the one asked before
 * and the body's. */
static int prepare_grip(struct tp_osc_dispatch *dispatch, const struct tp_osc_command *command,
                        struct tp_prepared_body **body, const struct tp_osc_reply_to *from)
{
    *body = NULL;
    if (body_is(dispatch, command->grip, dispatch->config->performer))
        return 0;
    struct tp_error err;
    *body = tp_simulation_prepare_body(dispatch->config, command->grip,
                                       dispatch->config->performer, dispatch->cancel, &err);
    if (*body) {
        dispatch->asked_grip = command->grip;
        return 0;
    }
    char text[sizeof err.msg + 16];
    snprintf(text, sizeof text, "/grip: %s", err.msg);
    reply_error(dispatch, from, text);
    return -1;
}

/* A /score/play of a score whose grip or performer is not the simulated
 * body's brings a fresh copy of the score with a body of its own (the step
 * loop builds none), unless the score brought one that no /score/play has
 * used yet. Returns 0, or -1 after answering /error. */
static int prepare_play(struct tp_osc_dispatch *dispatch, struct tp_osc_loop_command *record,
                        const struct tp_osc_reply_to *from)
{
    int unused = dispatch->loaded_body_unused;
    dispatch->loaded_body_unused = 0;
    if (unused || dispatch->loaded_copy.note_count <= 0 ||
        body_is(dispatch, dispatch->loaded_grip, dispatch->loaded_performer))
        return 0;
    struct tp_score *score = calloc(1, sizeof *score);
    if (!score || copy_score(&dispatch->loaded_copy, score) != 0) {
        free(score);
        reply_error(dispatch, from, "/score/play: out of memory");
        return -1;
    }
    record->score = score;
    record->prepared =
        prepare_score(dispatch, "/score/play", score, &record->score_brings_body, from);
    if (!record->prepared) {
        record->score = NULL;
        return -1;
    }
    return 0;
}

/* Keeps a copy of a loaded score until stage 3 has queued it. */
static int keep_pending_copy(struct tp_osc_dispatch *dispatch, const char *address,
                             const struct tp_osc_loop_command *record,
                             const struct tp_osc_reply_to *from)
{
    tp_score_free(&dispatch->pending_copy);
    if (copy_score(record->score, &dispatch->pending_copy) == 0)
        return 0;
    char text[64];
    snprintf(text, sizeof text, "%s: out of memory", address);
    reply_error(dispatch, from, text);
    tp_osc_free_retired(record->score, record->prepared, NULL);
    return -1;
}

int tp_osc_dispatch_prepare(struct tp_osc_dispatch *dispatch, const char *address,
                            struct tp_osc_loop_command *record,
                            const struct tp_osc_reply_to *from)
{
    if (record->osc.kind == TP_OSC_SCORE_PLAY)
        return prepare_play(dispatch, record, from);
    if (record->score) {
        record->prepared =
            prepare_score(dispatch, address, record->score, &record->score_brings_body, from);
        if (!record->prepared) {
            record->score = NULL;
            return -1;
        }
        return keep_pending_copy(dispatch, address, record, from);
    } else if (record->osc.kind == TP_OSC_GRIP) {
        return prepare_grip(dispatch, &record->osc, &record->body, from);
    }
    return 0;
}

/* ---- stage 3: to the step loop --------------------------------------------- */

double tp_osc_timetag_to_monotonic_s(lo_timetag timetag)
{
    if (timetag.sec == 0)
        return NAN;
    struct timespec wall;
    clock_gettime(CLOCK_REALTIME, &wall);
    double wall_s = (double)wall.tv_sec + wall.tv_nsec * 1e-9;
    double tag_wall_s =
        (double)timetag.sec - TP_NTP_UNIX_OFFSET_S + timetag.frac / 4294967296.0;
    return tp_monotonic_s() + (tag_wall_s - wall_s);
}

/* The score stage 3 just queued is the loaded one from now on. */
static void remember_loaded(struct tp_osc_dispatch *dispatch, int brings_body)
{
    tp_score_free(&dispatch->loaded_copy);
    dispatch->loaded_copy = dispatch->pending_copy;
    memset(&dispatch->pending_copy, 0, sizeof dispatch->pending_copy);
    dispatch->loaded_grip = dispatch->pending_grip;
    dispatch->loaded_performer = dispatch->pending_performer;
    dispatch->loaded_body_unused = brings_body;
}

void tp_osc_dispatch_free(struct tp_osc_dispatch *dispatch)
{
    tp_score_free(&dispatch->loaded_copy);
    tp_score_free(&dispatch->pending_copy);
}

void tp_osc_dispatch_queue(struct tp_osc_dispatch *dispatch,
                           const struct tp_osc_loop_command *prepared, lo_timetag timetag,
                           const struct tp_osc_reply_to *from)
{
    struct tp_osc_daemon *daemon = dispatch->daemon;
    struct tp_osc_loop_command record = *prepared;
    record.osc.text = NULL;
    if (!(record.received_mono_s > 0))
        record.received_mono_s = tp_monotonic_s();
    record.wanted_mono_s =
        record.osc.kind == TP_OSC_HIT ? tp_osc_timetag_to_monotonic_s(timetag) : NAN;
    record.reply = *from;
    if (tp_queue_push(daemon->commands, &record) == 0) {
        if (record.prepared && record.osc.kind != TP_OSC_SCORE_PLAY)
            remember_loaded(dispatch, record.score_brings_body);
        return;
    }
    atomic_fetch_add(&daemon->commands_refused, 1);
    tp_osc_free_retired(record.score, record.prepared, record.body);
    char text[96];
    snprintf(text, sizeof text, "busy: %zu commands already waiting, try again",
             tp_queue_capacity(daemon->commands));
    reply_error(dispatch, from, text);
}
