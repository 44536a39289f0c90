/* midi_drums.c — tp_drums_choose: every set of the five sizes is tried; in
 * each, a note plays on the drum tuned to its pitch, else on a drum not
 * played yet (its first tuning), else on the drum whose pitch is wanted
 * again the latest (Belady 1966, "A study of replacement algorithms for a
 * virtual-storage computer", IBM Systems Journal 5) among those whose pedal
 * can move in time; every choice of which new drum takes a first tuning is
 * tried (at most 5! a set) (tp_pedal_time_s from the event after the drum's last
 * note). The set with the fewest retunings wins; then the fewer drums; then
 * the set the performer reaches today (an odd number with a 26-inch drum in
 * the middle: server/doc/score-format.md).
 */
#include "midi_drums.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define SIZES 5
static const double sizes_in[SIZES] = {32.0, 29.0, 26.0, 23.0, 20.0};
#define PEDAL_MARGIN_S 1e-6 /* ready this much before the note, against rounding */

double tp_key_hz(int key)
{
    return 440.0 * pow(2.0, (key - 69) / 12.0);
}

struct trial {
    int count;
    double size_in[TP_DRUM_SET_MAX];
    int key[TP_DRUM_SET_MAX]; /* current tuning, -1 before the drum's first note */
    int first_key[TP_DRUM_SET_MAX];
    int last_note[TP_DRUM_SET_MAX];
    int *drum_of;
    struct tp_drums_retune *retunes;
    int retune_count;
    int failed_note; /* -1 when every note was placed */
    /* the first tunings tried: at the j-th drum tuned for the first time,
     * choice[j] of the options[j] drums not played yet that hold the key */
    int choice[TP_DRUM_SET_MAX], options[TP_DRUM_SET_MAX], decisions;
};

static int in_range(const struct trial *t, int d, int key)
{
    return tp_drum_in_range(t->size_in[d], tp_key_hz(key));
}

/* The earliest the drum's pedal could bring it to key. */
static double ready_s(const struct trial *t, int d, int key, const struct tp_drums_note *notes)
{
    const struct tp_drums_note *last = &notes[t->last_note[d]];
    return last->next_onset_s + tp_pedal_time_s(tp_key_hz(t->key[d]), tp_key_hz(key));
}

/* The drum to retune for note i, or -1: the one whose pitch is wanted again
 * the latest (never: the latest of all), of those that can be ready. */
static int drum_to_retune(const struct trial *t, int i, const struct tp_drums_note *notes,
                          const int *next_same, int count)
{
    int best = -1, best_next = -1;
    for (int d = 0; d < t->count; d++) {
        if (t->key[d] < 0 || !in_range(t, d, notes[i].key))
            continue;
        if (ready_s(t, d, notes[i].key, notes) > notes[i].onset_s - PEDAL_MARGIN_S)
            continue;
        int next = next_same[t->last_note[d]];
        if (next < 0)
            next = count;
        if (next > best_next) {
            best = d;
            best_next = next;
        }
    }
    return best;
}

static int place_note(struct trial *t, int i, const struct tp_drums_note *notes,
                      const int *next_same, int count)
{
    int key = notes[i].key;
    for (int d = 0; d < t->count; d++)
        if (t->key[d] == key)
            return d;
    int fresh[TP_DRUM_SET_MAX], fresh_count = 0;
    for (int d = 0; d < t->count; d++)
        if (t->key[d] < 0 && in_range(t, d, key))
            fresh[fresh_count++] = d;
    if (fresh_count > 0) {
        int j = t->decisions++;
        t->options[j] = fresh_count;
        int d = fresh[t->choice[j] < fresh_count ? t->choice[j] : 0];
        t->first_key[d] = key;
        return d;
    }
    int d = drum_to_retune(t, i, notes, next_same, count);
    if (d >= 0)
        t->retunes[t->retune_count++] = (struct tp_drums_retune){t->last_note[d], d, key};
    return d;
}

static void run_trial(struct trial *t, const struct tp_drums_note *notes, int count,
                      const int *next_same)
{
    t->retune_count = 0;
    t->failed_note = -1;
    t->decisions = 0;
    for (int d = 0; d < t->count; d++)
        t->key[d] = t->first_key[d] = -1;
    for (int i = 0; i < count; i++) {
        int d = place_note(t, i, notes, next_same, count);
        if (d < 0) {
            t->failed_note = i;
            return;
        }
        t->key[d] = notes[i].key;
        t->last_note[d] = i;
        t->drum_of[i] = d;
    }
}

/* The next choice of first tunings after the trial's; 0 when it was the last. */
static int next_choice(struct trial *t)
{
    for (int j = t->decisions - 1; j >= 0; j--)
        if (t->choice[j] + 1 < t->options[j]) {
            t->choice[j]++;
            for (int k = j + 1; k < TP_DRUM_SET_MAX; k++)
                t->choice[k] = 0;
            return 1;
        }
    return 0;
}

static int reachable(const struct trial *t)
{
    return t->count % 2 == 1 && t->size_in[t->count / 2] == 26.0;
}

/* 1 when trial a is better than b (b may have failed). */
static int better(const struct trial *a, const struct trial *b)
{
    if (b->failed_note >= 0)
        return 1;
    if (a->retune_count != b->retune_count)
        return a->retune_count < b->retune_count;
    if (a->count != b->count)
        return a->count < b->count;
    return reachable(a) && !reachable(b);
}

static int *next_same_key(const struct tp_drums_note *notes, int count)
{
    int *next = malloc((size_t)count * sizeof *next);
    int later[128];
    if (!next)
        return NULL;
    for (int k = 0; k < 128; k++)
        later[k] = -1;
    for (int i = count - 1; i >= 0; i--) {
        next[i] = later[notes[i].key & 127];
        later[notes[i].key & 127] = i;
    }
    return next;
}

static int out_of_every_range(int key)
{
    for (int s = 0; s < SIZES; s++)
        if (tp_drum_in_range(sizes_in[s], tp_key_hz(key)))
            return 0;
    return 1;
}

static void take_set(struct trial *t, unsigned mask)
{
    t->count = 0;
    for (int s = 0; s < SIZES; s++)
        if (mask & (1u << s))
            t->size_in[t->count++] = sizes_in[s];
}

static int alloc_trial(struct trial *t, int count)
{
    t->drum_of = malloc((size_t)count * sizeof *t->drum_of);
    t->retunes = malloc((size_t)count * sizeof *t->retunes);
    return t->drum_of && t->retunes ? 0 : -1;
}

static void free_trial(struct trial *t)
{
    free(t->drum_of);
    free(t->retunes);
}

static void swap_trials(struct trial *a, struct trial *b)
{
    struct trial keep = *a;
    *a = *b;
    *b = keep;
}

static void fill_plan(const struct trial *best, struct tp_drums_plan *plan)
{
    plan->count = best->count;
    for (int d = 0; d < best->count; d++) {
        plan->size_in[d] = best->size_in[d];
        plan->first_key[d] = best->first_key[d];
    }
    plan->drum_of = best->drum_of;
    plan->retunes = best->retunes;
    plan->retune_count = best->retune_count;
}

int tp_drums_choose(const struct tp_drums_note *notes, int count, struct tp_drums_plan *plan,
                    struct tp_drums_failure *failure)
{
    memset(plan, 0, sizeof *plan);
    *failure = (struct tp_drums_failure){0, 0};
    for (int i = 0; i < count; i++)
        if (out_of_every_range(notes[i].key)) {
            *failure = (struct tp_drums_failure){i, 1};
            return -1;
        }
    int *next_same = next_same_key(notes, count);
    struct trial best = {.failed_note = -1}, trial = {0};
    best.failed_note = count + 1; /* none yet */
    int latest_failure = -1, status = -1;
    if (next_same && alloc_trial(&best, count) == 0 && alloc_trial(&trial, count) == 0) {
        for (unsigned mask = 1; mask < (1u << SIZES); mask++) {
            take_set(&trial, mask);
            memset(trial.choice, 0, sizeof trial.choice);
            do {
                run_trial(&trial, notes, count, next_same);
                if (trial.failed_note > latest_failure)
                    latest_failure = trial.failed_note;
                if (trial.failed_note < 0 && better(&trial, &best)) {
                    swap_trials(&trial, &best);
                    trial.count = best.count;
                    memcpy(trial.size_in, best.size_in, sizeof trial.size_in);
                    memcpy(trial.choice, best.choice, sizeof trial.choice);
                    memcpy(trial.options, best.options, sizeof trial.options);
                    trial.decisions = best.decisions;
                }
            } while (next_choice(&trial));
        }
        status = best.failed_note < 0 ? 0 : -1;
    }
    free(next_same);
    free_trial(&trial);
    if (status == 0) {
        fill_plan(&best, plan);
        return 0;
    }
    free_trial(&best);
    failure->note = latest_failure > 0 ? latest_failure : 0;
    return -1;
}

void tp_drums_plan_free(struct tp_drums_plan *plan)
{
    free(plan->drum_of);
    free(plan->retunes);
    memset(plan, 0, sizeof *plan);
}
