/* osc_drums.c — the live set of drums on the step loop (osc_daemon.h):
 * /drums, /tune, the drum of a /hit, and the /drum messages that tell the
 * subscribers each drum's size, tuning and place (server/doc/osc.md).
 *
 * The set changes only while the simulation is idle (no score playing, no
 * live stroke waiting): the heads then move in O(drums), without
 * allocation. A drum's pedal takes the time a timpanist needs
 * (tp_pedal_time_s); a /hit on it before then is refused.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "osc_daemon.h"
#include "playable.h"

static double now_s(const struct tp_osc_daemon *daemon)
{
    return tp_simulation_time_s(daemon->sim);
}

/* The drums' tunings and hands' drums for a set that has just become live. */
static void drums_reset(struct tp_osc_drums *drums, const struct tp_drum_set *set, double t_s)
{
    drums->set = *set;
    int front = tp_drum_set_front(set);
    for (int d = 0; d < TP_DRUM_SET_MAX; d++) {
        drums->pitch_hz[d] = d < set->count ? set->drums[d].pitch_hz : 0.0;
        drums->ready_s[d] = t_s;
        drums->announce[d] = 0;
    }
    for (int h = 0; h < TP_HAND_COUNT; h++)
        drums->hand_drum[h] = front >= 0 ? front : 0;
}

void tp_osc_drums_init(struct tp_osc_drums *drums)
{
    struct tp_drum_set set;
    tp_drum_set_default(&set);
    memset(drums, 0, sizeof *drums);
    drums_reset(drums, &set, 0.0);
}

/* The /drum of drum d (0-based) to `to`. */
static void announce_one(struct tp_osc_daemon *daemon, const struct tp_osc_reply_to *to, int d)
{
    const struct tp_osc_drums *drums = &daemon->live.drums;
    struct tp_drum_place place[TP_DRUM_SET_MAX];
    tp_drum_set_place(&drums->set, tp_simulation_skeleton(daemon->sim)->shoulder_m[TP_RIGHT][0],
                      place);
    struct tp_osc_outgoing record = {.kind = TP_OSC_OUT_DRUM, .to = *to};
    record.u.drum.index = d + 1;
    record.u.drum.size_in = drums->set.drums[d].size_in;
    record.u.drum.pitch_hz = drums->pitch_hz[d];
    record.u.drum.x_m = place[d].x_m;
    record.u.drum.y_m = place[d].y_m;
    tp_osc_push_outgoing(daemon, &record);
}

void tp_osc_drums_announce(struct tp_osc_daemon *daemon, const struct tp_osc_reply_to *to)
{
    for (int d = 0; d < daemon->live.drums.set.count; d++)
        announce_one(daemon, to, d);
}

static const struct tp_osc_reply_to everyone = {"", ""};

/* Why the set cannot change now, or NULL when it can. */
static const char *busy_reason(const struct tp_osc_daemon *daemon, char *buf, size_t size)
{
    const struct tp_osc_live *live = &daemon->live;
    int pending = tp_simulation_live_pending(daemon->sim) + live->held_count;
    if (live->playing)
        snprintf(buf, size, "a score is playing: send /score/stop first");
    else if (pending > 0)
        snprintf(buf, size,
                 "%d live strokes are still to come: wait for them or send /hit/clear",
                 pending);
    else
        return NULL;
    return buf;
}

static int same_set(const struct tp_drum_set *a, const struct tp_drum_set *b)
{
    if (a->count != b->count || a->setup != b->setup)
        return 0;
    for (int d = 0; d < a->count; d++)
        if (a->drums[d].size_in != b->drums[d].size_in ||
            a->drums[d].pitch_hz != b->drums[d].pitch_hz)
            return 0;
    return 1;
}

/* Makes set the live one and tells every subscriber. */
static void make_live(struct tp_osc_daemon *daemon, const struct tp_drum_set *set)
{
    tp_simulation_use_set(daemon->sim, set);
    drums_reset(&daemon->live.drums, set, now_s(daemon));
    daemon->live.drums.loaded_waits = 0;
    tp_osc_drums_announce(daemon, &everyone);
}

void tp_osc_drums_set(struct tp_osc_daemon *daemon, const struct tp_osc_loop_command *command)
{
    char why[120];
    if (busy_reason(daemon, why, sizeof why)) {
        tp_osc_push_message(daemon, &command->reply, "/drums", why);
        return;
    }
    make_live(daemon, &command->drums);
}

void tp_osc_drums_score_loaded(struct tp_osc_daemon *daemon, const struct tp_score *score)
{
    struct tp_osc_drums *drums = &daemon->live.drums;
    if (score->set_line <= 0)
        return;
    drums->loaded = score->set;
    drums->loaded_waits = 1;
    tp_osc_drums_after_step(daemon);
}

void tp_osc_drums_score_plays(struct tp_osc_daemon *daemon, const struct tp_score *score)
{
    struct tp_osc_drums *drums = &daemon->live.drums;
    drums->loaded_waits = 0;
    if (same_set(&drums->set, &score->set))
        return;
    drums_reset(drums, &score->set, now_s(daemon));
    tp_osc_drums_announce(daemon, &everyone);
}

void tp_osc_drums_after_step(struct tp_osc_daemon *daemon)
{
    struct tp_osc_drums *drums = &daemon->live.drums;
    double t = now_s(daemon);
    for (int d = 0; d < drums->set.count; d++)
        if (drums->announce[d] && t >= drums->ready_s[d]) {
            drums->announce[d] = 0;
            announce_one(daemon, &everyone, d);
        }
    char why[120];
    if (drums->loaded_waits && !busy_reason(daemon, why, sizeof why))
        make_live(daemon, &drums->loaded);
}

/* The drum (0-based) a number names: its place in the set (1..count) or
 * its size in inches. Returns -1 with err when none. */
static int drum_by_number(const struct tp_drum_set *set, double number, struct tp_error *err)
{
    if (number == floor(number) && number >= 1 && number <= set->count)
        return (int)number - 1;
    for (int d = 0; d < set->count; d++)
        if (set->drums[d].size_in == number)
            return d;
    return tp_error_set(err, "", 0, 0,
                        "no drum %g in the set of %d: expected its place (1..%d) or its size "
                        "in inches",
                        number, set->count, set->count);
}

/* "D2 F2 A2" with each drum's tuning, for an error. */
static void tunings_text(const struct tp_osc_drums *drums, char *buf, size_t size)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int d = 0; d < drums->set.count && used < size; d++) {
        char name[24];
        used += (size_t)snprintf(buf + used, size - used, "%s%d: %s", d ? ", " : "", d + 1,
                                 tp_pitch_name(drums->pitch_hz[d], name, sizeof name));
    }
}

/* The drum tuned to pitch_hz (its goal, when its pedal moves), or -1 with err. */
static int drum_by_pitch(const struct tp_osc_drums *drums, double pitch_hz,
                         struct tp_error *err)
{
    for (int d = 0; d < drums->set.count; d++)
        if (tp_pitch_same(drums->pitch_hz[d], pitch_hz))
            return d;
    char name[24], tunings[160];
    tunings_text(drums, tunings, sizeof tunings);
    return tp_error_set(err, "", 0, 0, "no drum is tuned to %s (%.2f Hz): the drums are %s",
                        tp_pitch_name(pitch_hz, name, sizeof name), pitch_hz, tunings);
}

int tp_osc_drums_for_hit(struct tp_osc_daemon *daemon, const struct tp_osc_hit *hit,
                         double wanted_s, int *drum, double *pitch_hz, struct tp_error *err)
{
    struct tp_osc_drums *drums = &daemon->live.drums;
    int d = hit->drum.by == TP_OSC_DRUM_PITCH ? drum_by_pitch(drums, hit->drum.value, err)
            : hit->drum.by == TP_OSC_DRUM_NUMBER
                ? drum_by_number(&drums->set, hit->drum.value, err)
                : drums->hand_drum[hit->hand];
    if (d < 0)
        return -1;
    if (wanted_s < drums->ready_s[d]) {
        char name[24];
        return tp_error_set(err, "", 0, 0,
                            "drum %d is being retuned to %s: it is ready at %.3f s (in %.0f "
                            "ms)",
                            d + 1, tp_pitch_name(drums->pitch_hz[d], name, sizeof name),
                            drums->ready_s[d], (drums->ready_s[d] - now_s(daemon)) * 1e3);
    }
    *drum = d;
    *pitch_hz = drums->pitch_hz[d];
    drums->hand_drum[hit->hand] = d;
    return 0;
}

/* Live strokes still to come on drum d. */
static int strokes_on(const struct tp_osc_live *live, int d)
{
    int count = 0;
    for (int i = 0; i < TP_LIVE_STROKES_MAX; i++)
        count += live->pending[i].id >= 0 && live->pending[i].drum == d;
    return count;
}

void tp_osc_drums_tune(struct tp_osc_daemon *daemon, const struct tp_osc_loop_command *command)
{
    struct tp_osc_live *live = &daemon->live;
    struct tp_osc_drums *drums = &live->drums;
    const struct tp_osc_tune *tune = &command->osc.tune;
    struct tp_error err;
    int d = drum_by_number(&drums->set, tune->drum.value, &err);
    char low[24], high[24], name[24];
    double low_hz = 0, high_hz = 0;
    if (d >= 0)
        tp_drum_range_hz(drums->set.drums[d].size_in, &low_hz, &high_hz);
    if (d < 0) {
    } else if (live->playing) {
        tp_error_set(&err, "", 0, 0, "a score is playing (its tune lines tune the drums)");
        d = -1;
    } else if (!tp_drum_in_range(drums->set.drums[d].size_in, tune->pitch_hz)) {
        tp_error_set(&err, "", 0, 0,
                     "%s (%.2f Hz) is outside drum %d's range: a %g-inch drum plays %s..%s",
                     tp_pitch_name(tune->pitch_hz, name, sizeof name), tune->pitch_hz, d + 1,
                     drums->set.drums[d].size_in, tp_pitch_name(low_hz, low, sizeof low),
                     tp_pitch_name(high_hz, high, sizeof high));
        d = -1;
    } else if (live->roll.on && live->roll.drum == d) {
        tp_error_set(&err, "", 0, 0, "drum %d is rolling: send /roll 0 first", d + 1);
        d = -1;
    } else if (strokes_on(live, d) > 0) {
        tp_error_set(&err, "", 0, 0,
                     "%d live strokes are still to come on drum %d: wait for them or send "
                     "/hit/clear",
                     strokes_on(live, d), d + 1);
        d = -1;
    }
    if (d < 0) {
        tp_osc_push_error(daemon, &command->reply, "/tune", &err);
        return;
    }
    double from_s = fmax(now_s(daemon), drums->ready_s[d]);
    drums->ready_s[d] = from_s + tp_pedal_time_s(drums->pitch_hz[d], tune->pitch_hz);
    drums->pitch_hz[d] = tune->pitch_hz;
    drums->announce[d] = 1;
}
