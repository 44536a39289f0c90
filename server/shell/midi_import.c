/* midi_import.c — tp_midi_import: the part of midi_read.c laid out as the
 * score's events (midi_import.h), and written as text.
 *
 * The timeline: an event begins at every note-on and at every tempo change
 * between two notes (a rest then fills the note's time after the change,
 * since a score's event keeps the tempo of its onset); an event longer than
 * a score's 64 beats goes on in rests. The last note lasts until its
 * note-off.
 */
#include "midi_import.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "midi_drums.h"
#include "midi_tremolo.h"
#include "score.h"

#define MAX_EVENT_BEATS 64.0
#define TEMPO_MIN_BPM 30.0
#define TEMPO_MAX_BPM 300.0

struct event {
    long pulse;
    double beats;
    double bpm;
    double onset_s;
    int note; /* its note's index, -1 for a rest */
};

struct timeline {
    struct event *events;
    int count, capacity;
    int *event_of; /* [note] its event */
};

/* ---- the timeline ---------------------------------------------------------- */

static double tempo_at(const struct tp_midi_part *p, long pulse)
{
    double bpm = p->tempos[0].bpm;
    for (int i = 0; i < p->tempo_count && p->tempos[i].pulse <= pulse; i++)
        bpm = p->tempos[i].bpm;
    return bpm;
}

static int where_error(const struct tp_midi_part *p, long pulse, const char *path,
                       struct tp_error *err, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));

static int where_error(const struct tp_midi_part *p, long pulse, const char *path,
                       struct tp_error *err, const char *fmt, ...)
{
    int bar;
    double beat;
    char what[160];
    va_list args;
    va_start(args, fmt);
    vsnprintf(what, sizeof what, fmt, args);
    va_end(args);
    tp_midi_bar_beat(p, pulse, &bar, &beat);
    return tp_error_set(err, path, 0, 0, "bar %d beat %.4g: %s", bar, beat, what);
}

static void key_name(int key, char *buf, size_t size)
{
    static const char *const names[] = {"C",  "Db", "D",  "Eb", "E",  "F",
                                        "Gb", "G",  "Ab", "A",  "Bb", "B"};
    key &= 127;
    snprintf(buf, size, "%s%d", names[key % 12], key / 12 - 1);
}

static int push_event(struct timeline *tl, long pulse, double beats, double bpm, int note)
{
    if (tl->count == tl->capacity) {
        int wanted = tl->capacity ? tl->capacity * 2 : 256;
        struct event *more = realloc(tl->events, (size_t)wanted * sizeof *more);
        if (!more)
            return -1;
        tl->events = more;
        tl->capacity = wanted;
    }
    double onset = TP_MIDI_START_S;
    if (tl->count > 0) {
        const struct event *e = &tl->events[tl->count - 1];
        onset = e->onset_s + 60.0 * e->beats / e->bpm;
    }
    tl->events[tl->count++] = (struct event){pulse, beats, bpm, onset, note};
    return 0;
}

/* One point of the timeline: its note (or a rest) for `pulses`, in events of
 * at most 64 beats. */
static int push_point(struct timeline *tl, const struct tp_midi_part *p, long pulse,
                      long pulses, int note)
{
    double bpm = tempo_at(p, pulse);
    double beats = (double)pulses / p->ppqn;
    if (note >= 0)
        tl->event_of[note] = tl->count;
    do {
        double now = beats > MAX_EVENT_BEATS ? MAX_EVENT_BEATS : beats;
        if (push_event(tl, pulse, now, bpm, note))
            return -1;
        note = -1;
        beats -= now;
    } while (beats > 1e-9);
    return 0;
}

/* 1 when note i sounds with the note before it (a chord). */
static int with_previous(const struct tp_midi_part *p, int i)
{
    return i > 0 && p->notes[i].pulse == p->notes[i - 1].pulse;
}

/* Two notes at once are a double stop (`both`); the same key twice, or
 * three notes, cannot be played. */
static int check_chords(const struct tp_midi_part *p, const char *path, struct tp_error *err)
{
    for (int i = 1; i < p->note_count; i++) {
        if (!with_previous(p, i))
            continue;
        char a[16], b[16], c[16];
        key_name(p->notes[i - 1].key, a, sizeof a);
        key_name(p->notes[i].key, b, sizeof b);
        if (p->notes[i].key == p->notes[i - 1].key)
            return where_error(p, p->notes[i].pulse, path, err,
                               "%s twice at once: one drum, one note (take one track or "
                               "channel with --track, --channel)",
                               a);
        if (i + 1 < p->note_count && with_previous(p, i + 1)) {
            key_name(p->notes[i + 1].key, c, sizeof c);
            return where_error(p, p->notes[i].pulse, path, err,
                               "%s, %s and %s at once: a timpanist plays at most two notes "
                               "at once, one a hand (take one track or channel with "
                               "--track, --channel)",
                               a, b, c);
        }
    }
    return 0;
}

static int check_part(const struct tp_midi_part *p, const char *path, struct tp_error *err)
{
    if (check_chords(p, path, err) < 0)
        return -1;
    for (int i = 0; i < p->tempo_count; i++) {
        double bpm = p->tempos[i].bpm;
        long at = p->tempos[i].pulse;
        int used = at <= p->notes[p->note_count - 1].pulse &&
                   (i + 1 == p->tempo_count || p->tempos[i + 1].pulse > p->notes[0].pulse);
        if (used && (bpm < TEMPO_MIN_BPM || bpm > TEMPO_MAX_BPM))
            return where_error(p, at > p->notes[0].pulse ? at : p->notes[0].pulse, path, err,
                               "tempo %.2f bpm: a score's tempo is %g to %g bpm", bpm,
                               TEMPO_MIN_BPM, TEMPO_MAX_BPM);
    }
    return 0;
}

static long last_note_pulses(const struct tp_midi_part *p)
{
    const struct tp_midi_note *n = &p->notes[p->note_count - 1];
    long pulses = n->end_pulse - n->pulse;
    long most = (long)(MAX_EVENT_BEATS * p->ppqn);
    return pulses <= 0 ? p->ppqn : pulses > most ? most : pulses;
}

static int build_timeline(const struct tp_midi_part *p, struct timeline *tl)
{
    tl->event_of = malloc((size_t)p->note_count * sizeof *tl->event_of);
    if (!tl->event_of)
        return -1;
    int t = 0;
    for (int i = 0; i < p->note_count; i++) {
        long at = p->notes[i].pulse;
        if (with_previous(p, i)) { /* a chord: one event */
            tl->event_of[i] = tl->event_of[i - 1];
            continue;
        }
        int n = i + 1 < p->note_count && with_previous(p, i + 1) ? i + 2 : i + 1;
        long next = n < p->note_count ? p->notes[n].pulse : -1;
        while (t < p->tempo_count && p->tempos[t].pulse <= at)
            t++;
        long until = next;
        if (next >= 0 && t < p->tempo_count && p->tempos[t].pulse < next)
            until = p->tempos[t].pulse;
        if (push_point(tl, p, at, next < 0 ? last_note_pulses(p) : until - at, i))
            return -1;
        while (next >= 0 && until < next) { /* the tempo changes before the next note */
            long from = until;
            while (t < p->tempo_count && p->tempos[t].pulse <= from)
                t++;
            until = t < p->tempo_count && p->tempos[t].pulse < next ? p->tempos[t].pulse : next;
            if (push_point(tl, p, from, until - from, -1))
                return -1;
        }
    }
    return 0;
}

/* ---- the drums ---------------------------------------------------------------- */

static int choose_drums(const struct tp_midi_part *p, const struct timeline *tl,
                        struct tp_drums_plan *plan, const char *path, struct tp_error *err)
{
    struct tp_drums_note *notes = malloc((size_t)p->note_count * sizeof *notes);
    if (!notes)
        return tp_error_set(err, path, 0, 0, "out of memory");
    for (int i = 0; i < p->note_count; i++) {
        int e = tl->event_of[i];
        const struct event *next = e + 1 < tl->count ? &tl->events[e + 1] : NULL;
        double end = tl->events[e].onset_s + 60.0 * tl->events[e].beats / tl->events[e].bpm;
        notes[i] = (struct tp_drums_note){p->notes[i].key, tl->events[e].onset_s,
                                          next ? next->onset_s : end};
    }
    struct tp_drums_failure failure;
    int status = tp_drums_choose(notes, p->note_count, plan, &failure);
    free(notes);
    if (status == 0)
        return 0;
    const struct tp_midi_note *n = &p->notes[failure.note];
    char name[16], wanted[64] = "";
    key_name(n->key, name, sizeof name);
    if (failure.out_of_range)
        return where_error(p, n->pulse, path, err,
                           "%s (%.1f Hz) is outside every drum's range (32-inch C#2 to "
                           "20-inch C4)",
                           name, tp_key_hz(n->key));
    for (int i = failure.note > 4 ? failure.note - 4 : 0; i < failure.note; i++) {
        char k[16];
        key_name(p->notes[i].key, k, sizeof k);
        snprintf(wanted + strlen(wanted), sizeof wanted - strlen(wanted), "%s ", k);
    }
    return where_error(p, n->pulse, path, err,
                       "no set of up to five drums can be tuned to %s in time (after %s"
                       "the pedals need more time than the music leaves)",
                       name, wanted);
}

/* ---- the text ----------------------------------------------------------------- */

struct text {
    char *s;
    size_t length, capacity;
    int failed;
};

static void add(struct text *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static void add(struct text *t, const char *fmt, ...)
{
    for (;;) {
        va_list args;
        va_start(args, fmt);
        size_t room = t->capacity - t->length;
        char *at = t->s ? t->s + t->length : NULL; /* nothing yet: only measure */
        int n = t->failed ? 0 : vsnprintf(at, room, fmt, args);
        va_end(args);
        if (t->failed || (size_t)n < room) {
            t->length += (size_t)n;
            return;
        }
        size_t wanted = (t->capacity + (size_t)n) * 2;
        char *more = realloc(t->s, wanted);
        if (!more) {
            t->failed = 1;
            return;
        }
        t->s = more;
        t->capacity = wanted;
    }
}

/* The dynamic of a velocity: the nearest of the velocities notation
 * programs play the marks at (pp 33, p 49, mp 64, mf 80, f 96, ff 112). */
static const char *dynamic_of(int velocity)
{
    static const int at[] = {33, 49, 64, 80, 96, 112};
    static const char *const names[] = {"pp", "p", "mp", "mf", "f", "ff"};
    int best = 0;
    for (int i = 1; i < 6; i++)
        if (abs(velocity - at[i]) <= abs(velocity - at[best]))
            best = i;
    return names[best];
}

static void write_header(struct text *t, const struct tp_midi_part *p, const char *path,
                         const struct tp_midi_select *s, const struct tp_drums_plan *plan)
{
    add(t, "# %s: MIDI format %d, %d track%s, %d pulses a quarter note\n", path, p->format,
        p->track_count, p->track_count == 1 ? "" : "s", p->ppqn);
    if (s->track)
        add(t, "# track %d", s->track);
    else
        add(t, "# every track");
    if (s->channel)
        add(t, ", channel %d; %d notes\n", s->channel, p->note_count);
    else
        add(t, ", every channel but %d (drums); %d notes\n", TP_MIDI_DRUM_CHANNEL,
            p->note_count);
    add(t, "# written by timpanistd import; the first note sounds at %g s\n", TP_MIDI_START_S);
    add(t, "drums");
    for (int d = 0; d < plan->count; d++) {
        char name[16];
        key_name(plan->first_key[d], name, sizeof name);
        add(t, " %g:%s", plan->size_in[d], name);
    }
    add(t, "\nsetup american\nstart %g\n", TP_MIDI_START_S);
}

struct writer {
    const struct tp_midi_part *part;
    const struct timeline *tl;
    const struct tp_drums_plan *plan;
    const struct tp_tremolo *runs;
    int run_count, next_run;
    int next_retune;
    int bar;
    double bpm;
    const char *dynamic;
    double rate_hz; /* the `rate` in force, 0 for none (the drum's default) */
};

/* The `tune` lines due after note i (its drum's last note at the old pitch). */
static void write_retunes(struct text *t, struct writer *w, int i)
{
    while (w->next_retune < w->plan->retune_count &&
           w->plan->retunes[w->next_retune].after <= i) {
        const struct tp_drums_retune *r = &w->plan->retunes[w->next_retune++];
        char name[16];
        key_name(r->key, name, sizeof name);
        add(t, "tune %d %s\n", r->drum + 1, name);
    }
}

/* Note i, or the chord of notes i and i + 1 as a double stop. */
static void write_note(struct text *t, struct writer *w, int i, double beats)
{
    const struct tp_midi_note *n = &w->part->notes[i];
    int chord = i + 1 < w->part->note_count && with_previous(w->part, i + 1);
    int velocity = chord && n[1].velocity > n->velocity ? n[1].velocity : n->velocity;
    const char *dynamic = dynamic_of(velocity);
    if (!w->dynamic || strcmp(dynamic, w->dynamic) != 0)
        add(t, "dynamic %s\n", dynamic);
    w->dynamic = dynamic;
    char name[16], other[16];
    key_name(n->key, name, sizeof name);
    if (chord) {
        key_name(n[1].key, other, sizeof other);
        add(t, "both legato one_third %.10g %s+%s\n", beats, name, other);
    } else
        add(t, "auto legato one_third %.10g %s\n", beats, name);
    write_retunes(t, w, chord ? i + 1 : i);
}

static double key_hz(int key)
{
    return 440.0 * pow(2.0, (key - 69) / 12.0);
}

/* A tremolo as a roll: its notes, from event e on, as strokes at their mean
 * interval (beats), then a rest for what is left of the last note's time. */
struct roll_plan {
    int strokes;
    double interval_beats;
    double rest_beats;
};

/* The tremolo starting at event e as a roll; strokes 0 when there is none,
 * or it cannot be one (a rest or a tempo change inside it, a rate beyond a
 * roll's, or its last note cut short by the next). */
static struct roll_plan plan_roll(const struct writer *w, int e)
{
    const struct event *ev = w->tl->events;
    struct roll_plan none = {0, 0.0, 0.0};
    if (ev[e].note < 0 || w->next_run >= w->run_count ||
        w->runs[w->next_run].first != ev[e].note)
        return none;
    int count = w->runs[w->next_run].count;
    if (w->tl->event_of[ev[e].note + count - 1] != e + count - 1)
        return none;
    double beats = 0.0;
    for (int k = 0; k < count; k++) {
        if (ev[e + k].bpm != ev[e].bpm)
            return none;
        beats += k + 1 < count ? ev[e + k].beats : 0.0;
    }
    double interval = beats / (count - 1), rest = ev[e + count - 1].beats - interval;
    int last = e + count == w->tl->count;
    double rate_hz = ev[e].bpm / (60.0 * interval);
    if ((!last && rest < -1e-9) || rate_hz < TP_ROLL_RATE_MIN_HZ ||
        rate_hz > TP_ROLL_RATE_MAX_HZ)
        return none;
    return (struct roll_plan){count, interval, rest > 1e-9 ? rest : 0.0};
}

/* A `rate` line when the roll's strokes in duration_s are not what the rate
 * in force (or the drum's default) gives. */
static void write_rate(struct text *t, struct writer *w, int strokes, double duration_s,
                       int key)
{
    double in_force = w->rate_hz > 0 ? w->rate_hz : tp_roll_rate_hz(key_hz(key));
    double exact = duration_s * in_force;
    if ((exact < 2.5 ? 2 : (int)lround(exact)) == strokes)
        return;
    w->rate_hz = strokes / duration_s;
    add(t, "rate %.10g\n", w->rate_hz);
}

/* The roll's dynamic: its first note's, or a hairpin to its last note's. */
static void roll_dynamic(int first_velocity, int last_velocity, char *buf, size_t size)
{
    const char *from = dynamic_of(first_velocity), *to = dynamic_of(last_velocity);
    enum tp_dynamic a = TP_MF, b = TP_MF;
    tp_dynamic_parse(from, &a);
    tp_dynamic_parse(to, &b);
    if (a == b)
        snprintf(buf, size, "%s", from);
    else
        snprintf(buf, size, "%s%c%s", from, a < b ? '<' : '>', to);
}

/* The tremolo at event e as an `auto roll`; returns the events written. */
static int write_roll(struct text *t, struct writer *w, int e, const struct roll_plan *roll)
{
    const struct event *ev = &w->tl->events[e];
    const struct tp_midi_note *first = &w->part->notes[ev->note];
    double beats = roll->interval_beats * roll->strokes;
    char name[16], dynamic[16];
    key_name(first->key, name, sizeof name);
    add(t, "# a tremolo of %d notes of %s: a roll\n", roll->strokes, name);
    write_rate(t, w, roll->strokes, 60.0 * beats / ev->bpm, first->key);
    roll_dynamic(first->velocity, first[roll->strokes - 1].velocity, dynamic, sizeof dynamic);
    add(t, "auto roll one_third %s %.10g %s\n", dynamic, beats, name);
    if (roll->rest_beats > 0.0)
        add(t, "rest %.10g\n", roll->rest_beats);
    write_retunes(t, w, ev->note + roll->strokes - 1);
    w->next_run++;
    return roll->strokes;
}

/* Writes event e (and a tremolo's after it); returns the events written. */
static int write_event(struct text *t, struct writer *w, int index)
{
    const struct event *e = &w->tl->events[index];
    int bar;
    double beat;
    tp_midi_bar_beat(w->part, e->pulse, &bar, &beat);
    if (bar != w->bar)
        add(t, "# bar %d\n", bar);
    w->bar = bar;
    if (e->bpm != w->bpm)
        add(t, "tempo %.10g\n", e->bpm);
    w->bpm = e->bpm;
    struct roll_plan roll = plan_roll(w, index);
    if (roll.strokes > 0)
        return write_roll(t, w, index, &roll);
    if (w->next_run < w->run_count && e->note >= 0 && w->runs[w->next_run].first == e->note) {
        char name[16];
        key_name(w->part->notes[e->note].key, name, sizeof name);
        add(t, "# a tremolo of %d notes of %s, note by note (a rest or a tempo change in it)\n",
            w->runs[w->next_run++].count, name);
    }
    if (e->note >= 0)
        write_note(t, w, e->note, e->beats);
    else
        add(t, "rest %.10g\n", e->beats);
    return 1;
}

static int by_after(const void *a, const void *b)
{
    const struct tp_drums_retune *x = a, *y = b;
    return x->after != y->after ? (x->after < y->after ? -1 : 1) : x->drum - y->drum;
}

static int write_score(const struct tp_midi_part *p, const struct timeline *tl,
                       const struct tp_drums_plan *plan, const char *path,
                       const struct tp_midi_select *s, char **out)
{
    int *keys = malloc((size_t)p->note_count * sizeof *keys);
    double *onsets = malloc((size_t)p->note_count * sizeof *onsets);
    struct tp_tremolo *runs =
        malloc((size_t)(p->note_count / TP_TREMOLO_MIN_NOTES + 1) * sizeof *runs);
    struct text t = {0};
    if (keys && onsets && runs) {
        for (int i = 0; i < p->note_count; i++) {
            keys[i] = p->notes[i].key;
            onsets[i] = tl->events[tl->event_of[i]].onset_s;
        }
        struct writer w = {.part = p, .tl = tl, .plan = plan, .runs = runs};
        w.run_count = tp_tremolo_find(keys, onsets, p->note_count, runs);
        qsort(plan->retunes, (size_t)plan->retune_count, sizeof *plan->retunes, by_after);
        write_header(&t, p, path, s, plan);
        for (int e = 0; e < tl->count;)
            e += write_event(&t, &w, e);
    } else
        t.failed = 1;
    free(keys);
    free(onsets);
    free(runs);
    if (t.failed || !t.s) {
        free(t.s);
        return -1;
    }
    *out = t.s;
    return 0;
}

int tp_midi_import(const unsigned char *bytes, size_t size, const char *path,
                   const struct tp_midi_select *select, char **text, struct tp_error *err)
{
    struct tp_midi_part part;
    if (tp_midi_read(bytes, size, path, select, &part, err))
        return -1;
    struct timeline tl = {0};
    struct tp_drums_plan plan = {0};
    int status = check_part(&part, path, err);
    if (status == 0 && build_timeline(&part, &tl))
        status = tp_error_set(err, path, 0, 0, "out of memory");
    if (status == 0)
        status = choose_drums(&part, &tl, &plan, path, err);
    if (status == 0 && write_score(&part, &tl, &plan, path, select, text))
        status = tp_error_set(err, path, 0, 0, "out of memory");
    tp_drums_plan_free(&plan);
    free(tl.events);
    free(tl.event_of);
    tp_midi_part_free(&part);
    return status;
}

/* ---- the input of check and render -------------------------------------------- */

int tp_input_read(const char *path, unsigned char **bytes, size_t *size, struct tp_error *err)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return tp_error_set(err, path, 0, 0, "cannot open: %s", strerror(errno));
    unsigned char *buf = NULL;
    size_t used = 0, capacity = 0;
    for (;;) {
        if (used == capacity) {
            size_t wanted = capacity ? capacity * 2 : 65536;
            unsigned char *more =
                wanted > TP_INPUT_MAX_BYTES + 1u ? NULL : realloc(buf, wanted + 1);
            if (!more) {
                free(buf);
                fclose(f);
                return tp_error_set(err, path, 0, 0, "larger than %u MiB",
                                    TP_INPUT_MAX_BYTES >> 20);
            }
            buf = more;
            capacity = wanted;
        }
        size_t n = fread(buf + used, 1, capacity - used, f);
        used += n;
        if (n == 0)
            break;
    }
    int failed = ferror(f);
    fclose(f);
    if (failed) {
        free(buf);
        return tp_error_set(err, path, 0, 0, "cannot read: %s", strerror(errno));
    }
    buf[used] = '\0';
    *bytes = buf;
    *size = used;
    return 0;
}

/* 1 when the file begins with a MIDI header. */
static int file_is_midi(const char *path)
{
    unsigned char head[4];
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    size_t n = fread(head, 1, sizeof head, f);
    fclose(f);
    return tp_midi_looks_like(head, n);
}

int tp_input_load(const char *path, const struct tp_performer_names *performers,
                  struct tp_score *score, struct tp_error *err)
{
    if (!file_is_midi(path))
        return tp_score_load(path, performers, score, err);
    unsigned char *bytes;
    size_t size;
    if (tp_input_read(path, &bytes, &size, err))
        return -1;
    struct tp_midi_select every = {0, 0};
    char *text = NULL;
    int status = tp_midi_import(bytes, size, path, &every, &text, err);
    free(bytes);
    if (status == 0)
        status = tp_score_parse(text, path, performers, score, err);
    free(text);
    return status;
}
