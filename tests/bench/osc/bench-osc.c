/* bench-osc — measures timpanistd serve over loopback OSC (issue: the
 * daemon's benchmarks). Prints figures, never pass/fail.
 *
 * Usage: bench-osc PORT ping N          /ping -> /pong round trips: p50, p99, max
 *        bench-osc PORT hits N          /hit -> /impact per variation, N hits each
 *        bench-osc PORT timetag N       N hits in bundles timetagged 1 s ahead: the
 *                                       /impact's arrival minus the timetag
 *        bench-osc PORT flood RATE S    RATE messages/s for S seconds
 *        bench-osc PORT scores N NOTES  N rounds of /score/text (NOTES notes), /score/play,
 *                                       /score/stop and a /grip change
 *        bench-osc PORT grip-ping N     N /grip changes (french, german, ...), each
 *                                       followed by 400 ms of /ping every 5 ms: the
 *                                       round trips while a body is being built
 *        bench-osc PORT ready N [CSV]   /hit -> /impact at mf and pp, without and with
 *                                       /live/ready 1: N hits each at random intervals,
 *                                       p50, p95, p99, max; with CSV, the /tip stream of
 *                                       the session written there (time,hand,x,y,z)
 *        bench-osc PORT session PREFIX  a short live session for the ready stance's
 *                                       figure: hits from the ready pose, then from
 *                                       the stance at mf and at pp; PREFIX-tips.csv
 *                                       (time,hand,x,y,z) and PREFIX-marks.csv
 *                                       (time,hand,what: hit, impact, ready, dynamic)
 *        bench-osc PORT status KEY...   prints those /status values (KEY* a prefix)
 */
#include <lo/lo.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static const char *const variations[] = {"legato", "tenuto", "accent", "vertical_accent",
                                         "staccato"};

struct receiver {
    lo_server server;
    FILE *tips;  /* /tip messages written here when not NULL */
    FILE *marks; /* /impact messages and what was sent, when not NULL */
    double tips_from_s;
    char last[64];     /* address of the last message received */
    char status[4096]; /* the last /status, as "key value" lines */
};

static double now_s(void)
{
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    return (double)now.tv_sec + now.tv_nsec * 1e-9;
}

static int on_any(const char *address, const char *types, lo_arg **argv, int argc,
                  lo_message message, void *user)
{
    (void)message;
    struct receiver *r = user;
    snprintf(r->last, sizeof r->last, "%s", address);
    if (r->tips && strcmp(address, "/tip") == 0 && strcmp(types, "sfff") == 0)
        fprintf(r->tips, "%.4f,%s,%.5f,%.5f,%.5f\n", now_s() - r->tips_from_s,
                (const char *)argv[0], argv[1]->f, argv[2]->f, argv[3]->f);
    if (r->marks && strcmp(address, "/impact") == 0 && types[0] == 's')
        fprintf(r->marks, "%.4f,%s,impact\n", now_s() - r->tips_from_s, (const char *)argv[0]);
    if (strcmp(address, "/status") != 0)
        return 0;
    size_t used = 0;
    r->status[0] = '\0';
    for (int i = 0; i + 1 < argc && used < sizeof r->status; i += 2) {
        const char *key = (const char *)argv[i];
        float f;
        int32_t n;
        if (types[i + 1] == 'f') {
            memcpy(&f, argv[i + 1], sizeof f);
            used +=
                (size_t)snprintf(r->status + used, sizeof r->status - used, "%s %g\n", key, f);
        } else if (types[i + 1] == 'i') {
            memcpy(&n, argv[i + 1], sizeof n);
            used +=
                (size_t)snprintf(r->status + used, sizeof r->status - used, "%s %d\n", key, n);
        } else
            used += (size_t)snprintf(r->status + used, sizeof r->status - used, "%s %s\n", key,
                                     (const char *)argv[i + 1]);
    }
    return 0;
}

/* Receives until `address` arrives or timeout_s passes; returns its arrival or -1. */
static double wait_for(struct receiver *r, const char *address, double timeout_s)
{
    double end_s = now_s() + timeout_s;
    r->last[0] = '\0';
    while (now_s() < end_s) {
        int left_ms = (int)((end_s - now_s()) * 1e3) + 1;
        if (lo_server_recv_noblock(r->server, left_ms) > 0 && strcmp(r->last, address) == 0)
            return now_s();
    }
    return -1;
}

static int compare(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double quantile(double *sorted, int n, double q)
{
    int index = (int)(q * (n - 1) + 0.5);
    return sorted[index];
}

static void bench_ping(struct receiver *r, lo_address daemon, int n)
{
    double *rtt_us = malloc(sizeof(double) * (size_t)n);
    int got = 0;
    for (int i = 0; i < n; i++) {
        double start_s = now_s();
        lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/ping", "");
        double arrival_s = wait_for(r, "/pong", 1.0);
        if (arrival_s > 0)
            rtt_us[got++] = (arrival_s - start_s) * 1e6;
    }
    qsort(rtt_us, (size_t)got, sizeof(double), compare);
    if (got)
        printf("ping round trip: %d of %d answered, p50 %.0f us, p99 %.0f us, max %.0f us\n",
               got, n, quantile(rtt_us, got, 0.5), quantile(rtt_us, got, 0.99),
               rtt_us[got - 1]);
    else
        printf("ping round trip: no answer\n");
    free(rtt_us);
}

static void bench_hits(struct receiver *r, lo_address daemon, int n)
{
    lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/subscribe", "i",
                 lo_server_get_port(r->server));
    for (int v = 0; v < 5; v++) {
        double sum_ms = 0, worst_ms = 0;
        int got = 0;
        for (int i = 0; i < n; i++) {
            double start_s = now_s();
            lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/hit", "ss", "R", variations[v]);
            double arrival_s = wait_for(r, "/impact", 5.0);
            if (arrival_s < 0)
                continue;
            double ms = (arrival_s - start_s) * 1e3;
            sum_ms += ms;
            worst_ms = ms > worst_ms ? ms : worst_ms;
            got++;
            wait_for(r, "/never", 0.6);
        }
        if (got)
            printf("hit -> impact %-16s mean %.1f ms, max %.1f ms (%d hits)\n", variations[v],
                   sum_ms / got, worst_ms, got);
        else
            printf("hit -> impact %-16s no impact\n", variations[v]);
    }
    lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/unsubscribe", "i",
                 lo_server_get_port(r->server));
}

static double wall_s(void)
{
    struct timespec now;
    clock_gettime(CLOCK_REALTIME, &now);
    return (double)now.tv_sec + now.tv_nsec * 1e-9;
}

static void bench_timetag(struct receiver *r, lo_address daemon, int n)
{
    lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/subscribe", "i",
                 lo_server_get_port(r->server));
    double sum_ms = 0, worst_ms = 0;
    int got = 0;
    for (int i = 0; i < n; i++) {
        double tag_s = wall_s() + 1.0;
        lo_timetag tag = {(uint32_t)((long long)tag_s + 2208988800LL),
                          (uint32_t)((tag_s - (double)(long long)tag_s) * 4294967296.0)};
        lo_bundle bundle = lo_bundle_new(tag);
        lo_message message = lo_message_new();
        lo_message_add_string(message, i % 2 ? "L" : "R");
        lo_bundle_add_message(bundle, "/hit", message);
        lo_send_bundle_from(daemon, r->server, bundle);
        lo_bundle_free_recursive(bundle);
        if (wait_for(r, "/impact", 3.0) < 0)
            continue;
        double ms = (wall_s() - tag_s) * 1e3;
        sum_ms += ms;
        worst_ms = fabs(ms) > fabs(worst_ms) ? ms : worst_ms;
        got++;
        wait_for(r, "/never", 0.3);
    }
    if (got)
        printf("timetagged hit: /impact arrives %.2f ms after the timetag on average, worst "
               "%.2f ms (%d hits; the peak force is known a few ms after the onset)\n",
               sum_ms / got, worst_ms, got);
    lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/unsubscribe", "i",
                 lo_server_get_port(r->server));
}

/* RATE messages a second, paced every millisecond: settings and pings. */
static void bench_flood(struct receiver *r, lo_address daemon, double rate, double seconds)
{
    long total = (long)(rate * seconds), sent = 0;
    double start_s = now_s();
    while (sent < total) {
        long due = (long)((now_s() - start_s) * rate);
        for (; sent < due && sent < total; sent++) {
            if (sent % 3 == 0)
                lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/tempo", "f",
                             90.0f + (float)(sent % 20));
            else if (sent % 3 == 1)
                lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/dynamic", "s", "mf");
            else
                lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/ping", "");
        }
        while (lo_server_recv_noblock(r->server, 0) > 0) {
        }
        struct timespec pause = {0, 500000};
        nanosleep(&pause, NULL);
    }
    printf("flood: %ld messages in %.2f s (%.0f messages/s)\n", sent, now_s() - start_s,
           sent / (now_s() - start_s));
}

/* A score of `notes` alternating strokes, eighth notes at 120 bpm. */
static void score_text(char *text, size_t size, int notes)
{
    size_t used = (size_t)snprintf(text, size, "start 0.3\ntempo 120\n");
    for (int n = 0; n < notes && used < size; n++)
        used += (size_t)snprintf(text + used, size - used, "%s %s one_third 0.5\n",
                                 n % 2 ? "L" : "R", variations[n % 5]);
}

/* Loads and plays a score `rounds` times, stops it, and changes the grip
 * while the hands are idle: the work the step loop must not do itself. */
static void bench_scores(struct receiver *r, lo_address daemon, int rounds, int notes)
{
    static char text[32768];
    score_text(text, sizeof text, notes);
    double start_s = now_s();
    for (int k = 0; k < rounds; k++) {
        lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/score/text", "s", text);
        wait_for(r, "/score/loaded", 5.0);
        lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/score/play", "");
        wait_for(r, "/none", 0.4);
        lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/score/stop", "");
        wait_for(r, "/none", 1.2);
        lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/grip", "s",
                     k % 2 ? "german" : "french");
        wait_for(r, "/none", 1.6);
    }
    printf("scores: %d rounds of a %d-note score played and stopped, and a grip change, "
           "in %.2f s\n",
           rounds, notes, now_s() - start_s);
}

/* /ping round trips while /grip changes make the daemon build bodies. */
static void bench_grip_ping(struct receiver *r, lo_address daemon, int changes)
{
    int capacity = changes * 80 + 1, got = 0, lost = 0;
    double *rtt_ms = malloc(sizeof(double) * (size_t)capacity);
    for (int k = 0; k < changes; k++) {
        lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/grip", "s",
                     k % 2 ? "german" : "french");
        double end_s = now_s() + 0.4;
        while (now_s() < end_s && got < capacity) {
            double start_s = now_s();
            lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/ping", "");
            double arrival_s = wait_for(r, "/pong", 1.0);
            if (arrival_s > 0)
                rtt_ms[got++] = (arrival_s - start_s) * 1e3;
            else
                lost++;
            struct timespec pause = {0, 5000000};
            nanosleep(&pause, NULL);
        }
    }
    qsort(rtt_ms, (size_t)got, sizeof(double), compare);
    if (got)
        printf(
            "ping while /grip builds bodies: %d answered, %d lost, p50 %.3f ms, p99 %.3f ms, "
            "max %.3f ms (%d grip changes)\n",
            got, lost, quantile(rtt_ms, got, 0.5), quantile(rtt_ms, got, 0.99), rtt_ms[got - 1],
            changes);
    else
        printf("ping while /grip builds bodies: no answer\n");
    free(rtt_ms);
}

/* N hits, hands alternating, each sent 0.3 to 0.8 s (uniformly at random)
 * after the previous one's impact: the /hit -> /impact times, ms. */
static int timed_hits(struct receiver *r, lo_address daemon, int n, double *ms)
{
    int got = 0;
    for (int i = 0; i < n; i++) {
        wait_for(r, "/never", 0.3 + 0.5 * (double)rand() / RAND_MAX);
        lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/subscribe", "i",
                     lo_server_get_port(r->server)); /* renews the 10 s lease */
        double start_s = now_s();
        lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/hit", "s", i % 2 ? "L" : "R");
        double arrival_s = wait_for(r, "/impact", 5.0);
        if (arrival_s > 0)
            ms[got++] = (arrival_s - start_s) * 1e3;
    }
    qsort(ms, (size_t)got, sizeof(double), compare);
    return got;
}

static void bench_ready(struct receiver *r, lo_address daemon, int n, const char *csv)
{
    static const char *const dynamics[] = {"mf", "pp"};
    double *ms = malloc(sizeof(double) * (size_t)n);
    if (csv && !(r->tips = fopen(csv, "w")))
        perror(csv);
    if (r->tips)
        fprintf(r->tips, "time,hand,x,y,z\n");
    r->tips_from_s = now_s();
    lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/subscribe", "i",
                 lo_server_get_port(r->server));
    lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/tips", "i", r->tips ? 1 : 0);
    srand(16);
    for (int ready = 0; ready <= 1; ready++)
        for (int d = 0; d < 2; d++) {
            lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/dynamic", "s", dynamics[d]);
            lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/live/ready", "i", ready);
            wait_for(r, "/never", 1.0); /* the sticks move to the stance's height */
            int got = timed_hits(r, daemon, n, ms);
            if (got)
                printf("hit -> impact %s ready %d: p50 %.1f ms, p95 %.1f ms, p99 %.1f ms, max "
                       "%.1f ms (%d of %d hits)\n",
                       dynamics[d], ready, quantile(ms, got, 0.5), quantile(ms, got, 0.95),
                       quantile(ms, got, 0.99), ms[got - 1], got, n);
            else
                printf("hit -> impact %s ready %d: no impact\n", dynamics[d], ready);
            fflush(stdout);
        }
    lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/live/ready", "i", 0);
    lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/tips", "i", 0);
    lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/unsubscribe", "i",
                 lo_server_get_port(r->server));
    if (r->tips)
        fclose(r->tips);
    r->tips = NULL;
    free(ms);
}

static void session_send(struct receiver *r, lo_address daemon, const char *address,
                         const char *value, const char *what)
{
    lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/subscribe", "i",
                 lo_server_get_port(r->server));
    if (strcmp(address, "/live/ready") == 0)
        lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, address, "i", atoi(value));
    else
        lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, address, "s", value);
    fprintf(r->marks, "%.4f,%s,%s\n", now_s() - r->tips_from_s, value, what);
}

static void bench_session(struct receiver *r, lo_address daemon, const char *prefix)
{
    /* what is sent, and how long after it the next thing is, s */
    static const struct {
        const char *address, *value, *what;
        double wait_s;
    } steps[] = {
        {"/hit", "right", "hit", 1.2},      {"/hit", "left", "hit", 1.2},
        {"/live/ready", "1", "ready", 1.0}, {"/hit", "right", "hit", 0.6},
        {"/hit", "left", "hit", 0.6},       {"/hit", "right", "hit", 0.8},
        {"/dynamic", "pp", "dynamic", 1.0}, {"/hit", "right", "hit", 0.6},
        {"/hit", "left", "hit", 0.8},       {"/live/ready", "0", "ready", 1.0},
    };
    char path[512];
    snprintf(path, sizeof path, "%s-tips.csv", prefix);
    r->tips = fopen(path, "w");
    snprintf(path, sizeof path, "%s-marks.csv", prefix);
    r->marks = fopen(path, "w");
    if (!r->tips || !r->marks) {
        perror(path);
        exit(1);
    }
    fprintf(r->tips, "time,hand,x,y,z\n");
    fprintf(r->marks, "time,hand,what\n");
    r->tips_from_s = now_s();
    lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/subscribe", "i",
                 lo_server_get_port(r->server));
    lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/dynamic", "s", "mf");
    lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/tips", "i", 1);
    wait_for(r, "/never", 0.5);
    for (size_t i = 0; i < sizeof steps / sizeof steps[0]; i++) {
        session_send(r, daemon, steps[i].address, steps[i].value, steps[i].what);
        wait_for(r, "/never", steps[i].wait_s);
    }
    lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/tips", "i", 0);
    lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/dynamic", "s", "mf");
    lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/unsubscribe", "i",
                 lo_server_get_port(r->server));
    fclose(r->tips);
    fclose(r->marks);
    r->tips = r->marks = NULL;
}

static void print_status(struct receiver *r, lo_address daemon, int argc, char **argv)
{
    lo_send_from(daemon, r->server, LO_TT_IMMEDIATE, "/status", "");
    if (wait_for(r, "/status", 2.0) < 0) {
        printf("status: no answer\n");
        return;
    }
    for (int k = 0; k < argc; k++) {
        size_t length = strlen(argv[k]);
        int prefix = length > 0 && argv[k][length - 1] == '*';
        length -= (size_t)prefix;
        for (const char *line = r->status; *line;) {
            const char *end = strchr(line, '\n');
            if (strncmp(line, argv[k], length) == 0 && (prefix || line[length] == ' '))
                printf("%.*s\n", (int)(end - line), line);
            line = end + 1;
        }
    }
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(
            stderr,
            "usage: bench-osc PORT ping N | hits N | timetag N | flood RATE S | "
            "scores N NOTES | grip-ping N | ready N [CSV] | session PREFIX | status KEY...\n");
        return 2;
    }
    struct receiver r = {0};
    r.server = lo_server_new(NULL, NULL);
    lo_address daemon = lo_address_new("127.0.0.1", argv[1]);
    if (!r.server || !daemon)
        return 1;
    lo_server_add_method(r.server, NULL, NULL, on_any, &r);
    if (strcmp(argv[2], "ping") == 0 && argc > 3)
        bench_ping(&r, daemon, atoi(argv[3]));
    else if (strcmp(argv[2], "hits") == 0 && argc > 3)
        bench_hits(&r, daemon, atoi(argv[3]));
    else if (strcmp(argv[2], "timetag") == 0 && argc > 3)
        bench_timetag(&r, daemon, atoi(argv[3]));
    else if (strcmp(argv[2], "scores") == 0 && argc > 4)
        bench_scores(&r, daemon, atoi(argv[3]), atoi(argv[4]));
    else if (strcmp(argv[2], "flood") == 0 && argc > 4)
        bench_flood(&r, daemon, atof(argv[3]), atof(argv[4]));
    else if (strcmp(argv[2], "grip-ping") == 0 && argc > 3)
        bench_grip_ping(&r, daemon, atoi(argv[3]));
    else if (strcmp(argv[2], "ready") == 0 && argc > 3)
        bench_ready(&r, daemon, atoi(argv[3]), argc > 4 ? argv[4] : NULL);
    else if (strcmp(argv[2], "session") == 0 && argc > 3)
        bench_session(&r, daemon, argv[3]);
    else if (strcmp(argv[2], "status") == 0)
        print_status(&r, daemon, argc - 3, argv + 3);
    lo_address_free(daemon);
    lo_server_free(r.server);
    return 0;
}
