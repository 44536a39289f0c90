/* osc.c — `timpanistd serve`: the real-time OSC daemon (DESIGN.md, "The
 * daemon's command line" and "OSC address space"), a thin shell around the
 * engine of simulation.h: live hits and scores in, the impact features of
 * the paper's Figure 1 out, over OSC (liblo).
 *
 * Four threads:
 *  - the OSC thread (liblo's server thread, osc_dispatch.c) checks every
 *    message against the address table of osc_protocol.c, answers /ping and
 *    every /error itself, keeps the subscribers, reads and parses scores, and
 *    passes the rest through a lock-free queue to the step loop, or, for what
 *    needs preparing (a score's planning, a body for another grip) and
 *    whatever follows it meanwhile, to
 *  - the preparation thread (osc_worker.c), which prepares and passes them
 *    on to the step loop in the order they came, so that the OSC thread
 *    keeps answering;
 *  - the step loop (this thread, osc_loop.c), which steps the simulation at
 *    --rate against CLOCK_MONOTONIC and pushes what it has to say into a
 *    second lock-free queue for
 *  - the sender thread, which turns those records into OSC messages, sends
 *    them to a command's sender or to every subscriber, and frees the scores
 *    the loop retires.
 */
#include <arpa/inet.h>
#include <errno.h>
#include <math.h>
#include <netdb.h>
#include <pthread.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "gesture_db.h"
#include "osc_daemon.h"
#include "osc_dispatch.h"
#include "osc_worker.h"
#include "score.h"
#include "shells.h"

#define TP_OSC_OUTGOING_QUEUE 2048   /* records waiting for the sender */
#define TP_OSC_WORKER_QUEUE 256      /* commands waiting for the preparation thread */
/* The engine's lowest rate; above 10 kHz the loop's sleeps are too short
 * to keep. */
#define TP_OSC_RATE_MIN_HZ TP_SIMULATION_RATE_MIN_HZ
#define TP_OSC_RATE_MAX_HZ 10000.0
/* How long after SIGINT / SIGTERM the step loop may stay inside one long
 * simulation call (a score's planning, a grip change) before the process
 * exits without waiting for it: the stop takes at most about this long. */
#define TP_STOP_GRACE_NS (80 * 1000000LL)

struct serve_options {
    char port[TP_OSC_PORT_TEXT_MAX];
    char bind[TP_OSC_HOST_MAX];
    char data_dir[4096];
    char scores_dir[4096];
    double rate_hz;
    int verbose;
};

/* Everything the threads share, and what only the OSC thread uses. */
struct serve {
    struct tp_osc_daemon daemon;
    struct serve_options options;
    struct tp_gesture_db db;
    const char **performer_names;
    struct tp_performer_names performers;
    struct tp_simulation_config config; /* the simulation's, for preparations */
    struct tp_osc_dispatch dispatch;    /* the OSC thread's handling of a message */
    struct tp_osc_worker *worker;       /* its stages 2 and 3 for what needs preparing */
    lo_server_thread osc_thread;
    lo_server server;
    pthread_t sender;
    atomic_int sender_running;
    int channels_made, threads_started;
};

/* Set by SIGINT and SIGTERM; a signal handler can reach nothing else (a
 * lock-free atomic, so that the other threads may read it too). */
static atomic_int tp_serve_stop_requested;

static void on_stop_signal(int signal_number)
{
    (void)signal_number;
    atomic_store(&tp_serve_stop_requested, 1);
}

static void log_line(const struct serve *serve, int level, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static void log_line(const struct serve *serve, int level, const char *fmt, ...)
{
    if (serve->options.verbose < level)
        return;
    char line[512];
    va_list args;
    va_start(args, fmt);
    vsnprintf(line, sizeof line, fmt, args);
    va_end(args);
    fprintf(stderr, "timpanistd: %s\n", line);
}

/* ---- the command line ---------------------------------------------------- */

static void print_help(const char *program, const char *data_dir)
{
    char addresses[4096];
    tp_osc_describe(addresses, sizeof addresses);
    printf("usage: %s [serve] [--port N] [--bind ADDR] [--data DIR] [--scores DIR]\n"
           "                  [--rate HZ] [--verbose | -v | -vv]\n\n"
           "The virtual timpanist, live: steps the simulation in real time and talks OSC\n"
           "over UDP.\n\n"
           "  --port N       UDP port to listen on (default 9000; 0 picks a free one)\n"
           "  --bind ADDR    address to listen on (default 127.0.0.1: this machine only)\n"
           "  --data DIR     data directory: gestures/ and scores/ (now %s)\n"
           "  --scores DIR   where /score/load may read (default DATA/scores)\n"
           "  --rate HZ      physics steps per second (default 1000, %g..%g)\n"
           "  --verbose, -v  log commands to stderr; -vv logs every message\n"
           "  --help         this text\n\n"
           "OSC in:\n%s\n"
           "OSC out: /impact s hand f x f y f r f theta f velocity f force i note,\n"
           "  /contact/end s hand f contact_ms f impulse, /tip s hand f x f y f z,\n"
           "  /pose s hand f*15 (shoulder, elbow, wrist, fulcrum, tip xyz), /pong,\n"
           "  /status (key value pairs), /hit/planned s hand f in_ms f late_ms,\n"
           "  /score/loaded i notes f seconds, /error s message.\n\n"
           "Looping: each round of a looping score begins where the last one's last\n"
           "event ends; once a /tempo was sent, rounds after the first play with the\n"
           "score's first tempo set to it (times scaled alike).\n\n"
           "Exit status: 0 stopped by SIGINT/SIGTERM, 1 runtime failure, 2 bad usage or\n"
           "bad input. See timpanistd(1).\n",
           program, data_dir, TP_OSC_RATE_MIN_HZ, TP_OSC_RATE_MAX_HZ, addresses);
}

static int copy_option(char *out, size_t size, const char *value, const char *name)
{
    if (!value || strlen(value) >= size || value[0] == '\0') {
        fprintf(stderr, "timpanistd: error: %s needs a value (at most %zu bytes)\n", name,
                size - 1);
        return -1;
    }
    memcpy(out, value, strlen(value) + 1);
    return 0;
}

static int check_options(const struct serve_options *options)
{
    char *end = NULL;
    long port = strtol(options->port, &end, 10);
    if (*end != '\0' || port < 0 || port > 65535) {
        fprintf(stderr, "timpanistd: error: --port %s: expected 0..65535\n", options->port);
        return -1;
    }
    if (!(options->rate_hz >= TP_OSC_RATE_MIN_HZ && options->rate_hz <= TP_OSC_RATE_MAX_HZ)) {
        fprintf(stderr, "timpanistd: error: --rate %g: expected %g..%g Hz\n", options->rate_hz,
                TP_OSC_RATE_MIN_HZ, TP_OSC_RATE_MAX_HZ);
        return -1;
    }
    return 0;
}

/* Returns 0 to serve, 1 when --help was answered, -1 on bad usage. */
static int parse_options(int argc, char **argv, const struct tp_cli *cli,
                         struct serve_options *options)
{
    memset(options, 0, sizeof *options);
    snprintf(options->port, sizeof options->port, "9000");
    snprintf(options->bind, sizeof options->bind, "127.0.0.1");
    snprintf(options->data_dir, sizeof options->data_dir, "%s", cli->data_dir);
    options->rate_hz = 1000.0;
    options->verbose = cli->verbose;
    int first = argc > 0 && strcmp(argv[0], "serve") == 0;
    for (int i = first; i < argc; i++) {
        const char *arg = argv[i], *value = i + 1 < argc ? argv[i + 1] : NULL;
        int status = 0;
        if (strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0) {
            print_help(cli->program, options->data_dir);
            return 1;
        } else if (strcmp(arg, "--verbose") == 0 || strcmp(arg, "-v") == 0) {
            options->verbose++;
            continue;
        } else if (strcmp(arg, "-vv") == 0) {
            options->verbose += 2;
            continue;
        } else if (strcmp(arg, "--port") == 0) {
            status = copy_option(options->port, sizeof options->port, value, arg);
        } else if (strcmp(arg, "--bind") == 0) {
            status = copy_option(options->bind, sizeof options->bind, value, arg);
        } else if (strcmp(arg, "--data") == 0) {
            status = copy_option(options->data_dir, sizeof options->data_dir, value, arg);
        } else if (strcmp(arg, "--scores") == 0) {
            status = copy_option(options->scores_dir, sizeof options->scores_dir, value, arg);
        } else if (strcmp(arg, "--rate") == 0) {
            char *end = NULL;
            options->rate_hz = value ? strtod(value, &end) : NAN;
            status = value && *end == '\0' ? 0 : -1;
        } else {
            fprintf(stderr, "timpanistd: error: unknown option '%s' (see --help)\n", arg);
            return -1;
        }
        if (status != 0) {
            if (strcmp(arg, "--rate") == 0)
                fprintf(stderr, "timpanistd: error: --rate needs a number of Hz\n");
            return -1;
        }
        i++;
    }
    if (!options->scores_dir[0]) {
        if (strlen(options->data_dir) + sizeof "/scores" > sizeof options->scores_dir) {
            fprintf(stderr, "timpanistd: error: --data path too long\n");
            return -1;
        }
        memcpy(options->scores_dir, options->data_dir, strlen(options->data_dir));
        strcat(options->scores_dir, "/scores");
    }
    return check_options(options);
}

/* ---- replies from the OSC thread ----------------------------------------- */

static void sender_of(lo_message message, struct tp_osc_reply_to *from)
{
    lo_address source = lo_message_get_source(message);
    const char *host = source ? lo_address_get_hostname(source) : NULL;
    const char *port = source ? lo_address_get_port(source) : NULL;
    snprintf(from->host, sizeof from->host, "%s", host ? host : "");
    snprintf(from->port, sizeof from->port, "%s", port ? port : "");
}

/* Sends message to `to` from the daemon's socket. */
static void send_to(lo_server server, const struct tp_osc_reply_to *to, const char *address,
                    lo_message message)
{
    if (!to->host[0] || !to->port[0])
        return;
    lo_address target = lo_address_new(to->host, to->port);
    if (!target)
        return;
    lo_send_message_from(target, server, address, message);
    lo_address_free(target);
}

static void reply_error(struct serve *serve, const struct tp_osc_reply_to *to,
                        const char *text)
{
    log_line(serve, 1, "refused from %s:%s: %s", to->host, to->port, text);
    lo_message message = lo_message_new();
    lo_message_add_string(message, text);
    send_to(serve->server, to, "/error", message);
    lo_message_free(message);
}

static void reply_pong(struct serve *serve, const struct tp_osc_reply_to *to)
{
    lo_message message = lo_message_new();
    send_to(serve->server, to, "/pong", message);
    lo_message_free(message);
}

/* ---- the OSC thread -------------------------------------------------------- */

static void dispatch_error(void *user, const struct tp_osc_reply_to *to, const char *text)
{
    reply_error(user, to, text);
}

static void dispatch_pong(void *user, const struct tp_osc_reply_to *to)
{
    reply_pong(user, to);
}

static void dispatch_log(void *user, const char *text)
{
    log_line(user, 1, "%s", text);
}

static int stop_was_asked(void *user)
{
    (void)user;
    return atomic_load(&tp_serve_stop_requested);
}

static const struct tp_cancel tp_serve_cancel = {.cancelled = stop_was_asked, .user = NULL};

/* The OSC thread's part of the daemon (osc_dispatch.h), for on_message. */
static void dispatch_init(struct serve *serve)
{
    serve->dispatch = (struct tp_osc_dispatch){
        .daemon = &serve->daemon,
        .scores_dir = serve->options.scores_dir,
        .performers = &serve->performers,
        .config = &serve->config,
        .cancel = &tp_serve_cancel,
        .asked_grip = serve->config.grip,
        .loaded_grip = serve->config.grip,
        .loaded_performer = serve->config.performer,
        .verbose = serve->options.verbose,
        .replies = {.error = dispatch_error, .pong = dispatch_pong, .log = dispatch_log,
                    .user = serve},
    };
}

/* Passes a command to the preparation thread (osc_worker.h), stamped with
 * its arrival; "busy" when its queue is full. */
static void hand_to_worker(struct serve *serve, const struct tp_osc_loop_command *record,
                           const char *address, lo_message message,
                           const struct tp_osc_reply_to *from)
{
    struct tp_osc_job job = {.record = *record, .timetag = lo_message_get_timestamp(message),
                             .from = *from};
    job.record.osc.text = NULL;
    job.record.received_mono_s = tp_monotonic_s();
    snprintf(job.address, sizeof job.address, "%s", address);
    if (tp_osc_worker_submit(serve->worker, &job) == 0)
        return;
    atomic_fetch_add(&serve->daemon.commands_refused, 1);
    tp_osc_free_retired(record->score, NULL, NULL);
    char text[96];
    snprintf(text, sizeof text, "busy: %d commands already being prepared, try again",
             TP_OSC_WORKER_QUEUE);
    reply_error(serve, from, text);
}

static int on_message(const char *address, const char *types, lo_arg **argv, int argc,
                      lo_message message, void *user)
{
    struct serve *serve = user;
    struct tp_osc_reply_to from;
    sender_of(message, &from);
    log_line(serve, 2, "from %s:%s %s %s", from.host, from.port, address, types);
    struct tp_osc_loop_command record;
    if (!tp_osc_dispatch_accept(&serve->dispatch, address, types, argv, argc,
                                lo_message_length(message, address), &from, &record))
        return 0;
    log_line(serve, 1, "from %s:%s %s", from.host, from.port, address);
    if (tp_osc_worker_needed(&record) || tp_osc_worker_busy(serve->worker))
        hand_to_worker(serve, &record, address, message, &from);
    else
        tp_osc_dispatch_queue(&serve->dispatch, &record, lo_message_get_timestamp(message),
                              &from);
    return 0;
}

/* liblo reports each datagram it cannot read here, with no user pointer:
 * counted in statics (like the stop signal) and logged once a second at
 * most, so that a flood of garbage does not flood the log. */
static atomic_long tp_serve_unreadable;
static atomic_llong tp_serve_unreadable_logged_ns;
#define TP_UNREADABLE_LOG_EVERY_NS 1000000000LL

/* text's first bytes, those that are not printable ASCII as '?'. */
static void printable(char *out, size_t size, const char *text)
{
    size_t n = 0;
    for (; text && text[n] && n + 1 < size; n++)
        out[n] = text[n] >= 0x20 && text[n] < 0x7f ? text[n] : '?';
    out[n] = '\0';
}

static void on_liblo_error(int number, const char *message, const char *where)
{
    long count = atomic_fetch_add(&tp_serve_unreadable, 1) + 1;
    long long now_ns = tp_monotonic_ns();
    long long last_ns = atomic_load(&tp_serve_unreadable_logged_ns);
    if ((last_ns != 0 && now_ns - last_ns < TP_UNREADABLE_LOG_EVERY_NS) ||
        !atomic_compare_exchange_strong(&tp_serve_unreadable_logged_ns, &last_ns, now_ns))
        return;
    char place[48];
    printable(place, sizeof place, where);
    fprintf(stderr, "timpanistd: OSC error %d: %s%s%s (%ld unreadable datagrams so far)\n",
            number, message ? message : "", where ? " in " : "", place, count);
}

/* ---- the sender thread ----------------------------------------------------- */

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
    add_pair_f(message, "late_worst_ms", status->worst_late_ms);
    add_pair_f(message, "late_p99_ms", status->p99_late_ms);
    add_pair_i(message, "subscribers", tp_subscribers_count(&serve->daemon.subscribers));
    add_pair_i(message, "sends_failed", tp_subscribers_sends_failed(&serve->daemon.subscribers));
    add_pair_i(message, "commands_refused", status->commands_refused);
    add_pair_i(message, "events_dropped", status->outgoing_dropped);
    add_pair_i(message, "impacts", status->impacts);
    add_pair_i(message, "watchdog_resets", status->watchdog_resets);
    add_pair_i(message, "score_notes", status->loaded_notes);
    add_pair_i(message, "loop", status->looping);
    add_pair_i(message, "tips", status->tips_on);
    add_pair_s(message, "grip", tp_grip_name(status->grip));
    add_pair_s(message, "variation", tp_variation_name(status->variation));
    add_pair_s(message, "location", tp_location_name(status->location));
    add_pair_s(message, "dynamic", tp_dynamic_name(status->dynamic));
    add_pair_f(message, "tempo_bpm", status->tempo_bpm);
    for (int v = 0; v < TP_VARIATION_COUNT; v++) {
        char key[64];
        snprintf(key, sizeof key, "preparation_ms_%s", tp_variation_name((enum tp_variation)v));
        add_pair_f(message, key, status->preparation_ms[v]);
        snprintf(key, sizeof key, "latency_ms_%s", tp_variation_name((enum tp_variation)v));
        add_pair_f(message, key, status->latency_ms[v]);
    }
    add_pair_i(message, "timetag_hits", status->timetag_hits);
    add_pair_f(message, "timetag_error_ms", status->timetag_error_ms);
    add_pair_f(message, "timetag_worst_ms", status->timetag_worst_ms);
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
    } else {
        lo_message_add_float(message, (float)impact->contact_ms);
        lo_message_add_float(message, (float)impact->impulse_ns);
    }
    const char *address = record->kind == TP_OSC_OUT_IMPACT ? "/impact" : "/contact/end";
    tp_subscribers_send(&serve->daemon.subscribers, NULL, address, message);
    lo_message_free(message);
    log_line(serve, 2, "%s %s", address, tp_hand_name(impact->hand));
}

static void send_per_hand(struct serve *serve, const struct tp_osc_outgoing *record)
{
    for (int hand = 0; hand < TP_HAND_COUNT; hand++) {
        lo_message message = lo_message_new();
        lo_message_add_string(message, tp_hand_name((enum tp_hand)hand));
        if (record->kind == TP_OSC_OUT_TIPS) {
            add_point(message, record->u.tips_m[hand]);
            tp_subscribers_send(&serve->daemon.subscribers, NULL, "/tip", message);
        } else {
            const struct tp_arm_pose *pose = &record->u.pose[hand];
            add_point(message, pose->shoulder_m);
            add_point(message, pose->elbow_m);
            add_point(message, pose->wrist_m);
            add_point(message, pose->fulcrum_m);
            add_point(message, pose->tip_m);
            send_to(serve->server, &record->to, "/pose", message);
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
    } else {
        message = lo_message_new();
        lo_message_add_int32(message, record->u.loaded.notes);
        lo_message_add_float(message, (float)record->u.loaded.duration_s);
        address = "/score/loaded";
    }
    send_to(serve->server, &record->to, address, message);
    lo_message_free(message);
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
            reply_error(serve, &record->to, record->u.text);
        else
            log_line(serve, 0, "%s", record->u.text);
        break;
    case TP_OSC_OUT_LOG: log_line(serve, 0, "%s", record->u.text); break;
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

static void *sender_main(void *user)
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

/* ---- start and stop -------------------------------------------------------- */

/* A UDP socket bound to options->bind:options->port; fd or -1. */
static int bind_socket(struct serve *serve)
{
    struct addrinfo hints = {.ai_family = AF_INET, .ai_socktype = SOCK_DGRAM,
                             .ai_flags = AI_PASSIVE | AI_NUMERICSERV};
    struct addrinfo *found = NULL;
    int status = getaddrinfo(serve->options.bind, serve->options.port, &hints, &found);
    if (status != 0) {
        log_line(serve, 0, "error: --bind %s: %s", serve->options.bind, gai_strerror(status));
        return -1;
    }
    int fd = socket(found->ai_family, found->ai_socktype, found->ai_protocol);
    if (fd < 0 || bind(fd, found->ai_addr, found->ai_addrlen) != 0) {
        log_line(serve, 0, "error: cannot listen on %s:%s: %s", serve->options.bind,
                 serve->options.port, strerror(errno));
        if (fd >= 0)
            close(fd);
        fd = -1;
    }
    freeaddrinfo(found);
    return fd;
}

static int bound_port(int fd)
{
    struct sockaddr_in address;
    socklen_t length = sizeof address;
    if (getsockname(fd, (struct sockaddr *)&address, &length) != 0)
        return -1;
    return ntohs(address.sin_port);
}

/* liblo 0.31 binds every unicast server to all interfaces, so the server is
 * made on a throwaway port and its socket is then replaced (dup2) by one
 * bound to --bind before its thread starts. Returns the port, or -1. */
static int open_osc(struct serve *serve)
{
    int fd = bind_socket(serve);
    if (fd < 0)
        return -1;
    serve->osc_thread = lo_server_thread_new(NULL, on_liblo_error);
    if (!serve->osc_thread) {
        close(fd);
        log_line(serve, 0, "error: cannot start the OSC server");
        return -1;
    }
    serve->server = lo_server_thread_get_server(serve->osc_thread);
    int liblo_fd = lo_server_get_socket_fd(serve->server);
    int port = bound_port(fd);
    if (dup2(fd, liblo_fd) < 0 || port < 0) {
        close(fd);
        log_line(serve, 0, "error: cannot take over the OSC socket: %s", strerror(errno));
        return -1;
    }
    close(fd);
    lo_server_enable_queue(serve->server, 0, 1);
    lo_server_max_msg_size(serve->server, 65536);
    lo_server_add_method(serve->server, NULL, NULL, on_message, serve);
    return port;
}

static int load_engine(struct serve *serve)
{
    char dir[4200];
    struct tp_error err;
    char formatted[600];
    snprintf(dir, sizeof dir, "%s/gestures", serve->options.data_dir);
    if (tp_gesture_db_load(dir, &serve->db, &err) != 0) {
        fprintf(stderr, "%s\n", tp_error_format(&err, formatted, sizeof formatted));
        return 2;
    }
    serve->performer_names = calloc((size_t)serve->db.performer_count + 1, sizeof(char *));
    if (!serve->performer_names)
        return 1;
    tp_gesture_db_performer_names(&serve->db, serve->performer_names);
    serve->performers.names = serve->performer_names;
    serve->performers.count = serve->db.performer_count;
    struct tp_simulation_config config;
    tp_simulation_config_default(&config, &serve->db);
    config.rate_hz = serve->options.rate_hz;
    serve->config = config;
    dispatch_init(serve);
    serve->daemon.sim = tp_simulation_new(&config, &err);
    if (!serve->daemon.sim || tp_simulation_prepare_live(serve->daemon.sim, &err) != 0) {
        fprintf(stderr, "%s\n", tp_error_format(&err, formatted, sizeof formatted));
        return 1;
    }
    tp_simulation_skip_at_rest(serve->daemon.sim, 1);
    return 0;
}

static int make_channels(struct serve *serve)
{
    struct tp_osc_daemon *daemon = &serve->daemon;
    daemon->commands = tp_queue_new(TP_OSC_COMMAND_QUEUE, sizeof(struct tp_osc_loop_command));
    daemon->outgoing = tp_queue_new(TP_OSC_OUTGOING_QUEUE, sizeof(struct tp_osc_outgoing));
    if (!daemon->commands || !daemon->outgoing || sem_init(&daemon->outgoing_ready, 0, 0) != 0)
        return -1;
    tp_subscribers_init(&daemon->subscribers);
    atomic_init(&daemon->commands_refused, 0);
    atomic_init(&daemon->outgoing_dropped, 0);
    daemon->stop = &tp_serve_stop_requested;
    atomic_init(&daemon->busy_command, -1);
    atomic_init(&daemon->loop_done, 0);
    atomic_init(&daemon->body_grip, (int)tp_simulation_grip(daemon->sim));
    atomic_init(&daemon->body_performer, serve->config.performer);
    daemon->clock.rate_hz = serve->options.rate_hz;
    tp_osc_live_init(&daemon->live, serve->config.performer);
    serve->channels_made = 1;
    return 0;
}

/* Starts the sender, preparation and OSC threads with SIGINT and SIGTERM
 * blocked, so that the signals reach the step loop's thread. */
static int start_threads(struct serve *serve)
{
    sigset_t stop_signals, previous;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, &previous);
    atomic_store(&serve->sender_running, 1);
    int status = pthread_create(&serve->sender, NULL, sender_main, serve);
    if (status == 0 &&
        (!(serve->worker = tp_osc_worker_start(&serve->dispatch, TP_OSC_WORKER_QUEUE)) ||
         lo_server_thread_start(serve->osc_thread) != 0)) {
        tp_osc_worker_stop(serve->worker);
        serve->worker = NULL;
        atomic_store(&serve->sender_running, 0);
        pthread_join(serve->sender, NULL);
        status = -1;
    }
    pthread_sigmask(SIG_SETMASK, &previous, NULL);
    if (status != 0)
        atomic_store(&serve->sender_running, 0);
    serve->threads_started = status == 0;
    struct sigaction action = {.sa_handler = on_stop_signal};
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, NULL);
    sigaction(SIGTERM, &action, NULL);
    return status == 0 ? 0 : -1;
}

static void stop_threads(struct serve *serve)
{
    lo_server_thread_stop(serve->osc_thread);
    tp_osc_worker_stop(serve->worker);
    serve->worker = NULL;
    atomic_store(&serve->sender_running, 0);
    sem_post(&serve->daemon.outgoing_ready);
    pthread_join(serve->sender, NULL);
}

static void free_all(struct serve *serve)
{
    struct tp_osc_daemon *daemon = &serve->daemon;
    struct tp_osc_loop_command command;
    if (serve->osc_thread)
        lo_server_thread_free(serve->osc_thread);
    if (serve->channels_made) {
        tp_subscribers_destroy(&daemon->subscribers);
        sem_destroy(&daemon->outgoing_ready);
    }
    while (daemon->commands && tp_queue_pop(daemon->commands, &command)) {
        tp_osc_free_retired(command.score, command.prepared, command.body);
    }
    tp_osc_free_retired(daemon->live.loaded, daemon->live.loaded_prepared,
                        daemon->live.pending_body);
    tp_queue_free(daemon->commands);
    tp_queue_free(daemon->outgoing);
    if (daemon->sim)
        tp_simulation_free(daemon->sim);
    tp_osc_dispatch_free(&serve->dispatch);
    tp_gesture_db_free(&serve->db);
    free(serve->performer_names);
}

static int serve_until_stopped(struct serve *serve)
{
    int port = open_osc(serve);
    if (port < 0 || start_threads(serve) != 0)
        return 1;
    log_line(serve, 0, "listening on %s:%d, stepping at %g Hz", serve->options.bind, port,
             serve->options.rate_hz);
    tp_osc_loop_run(&serve->daemon);
    const struct tp_loop_clock *clock = &serve->daemon.clock;
    log_line(serve, 0, "stopped after %ld steps: %ld late, %ld skipped, worst %.3f ms",
             clock->step, clock->steps_late, clock->steps_skipped, clock->worst_late_s * 1e3);
    return 0;
}

int tp_serve_command(int argc, char **argv, struct tp_cli *cli)
{
    static struct serve serve;
    memset(&serve, 0, sizeof serve);
    int parsed = parse_options(argc, argv, cli, &serve.options);
    if (parsed != 0)
        return parsed > 0 ? 0 : 2;
    atomic_store(&tp_serve_stop_requested, 0);
    atomic_store(&tp_serve_unreadable, 0);
    atomic_store(&tp_serve_unreadable_logged_ns, 0);
    int status = load_engine(&serve);
    if (status == 0 && make_channels(&serve) != 0) {
        log_line(&serve, 0, "error: out of memory");
        status = 1;
    }
    if (status == 0)
        status = serve_until_stopped(&serve);
    if (serve.threads_started)
        stop_threads(&serve);
    free_all(&serve);
    return status;
}
