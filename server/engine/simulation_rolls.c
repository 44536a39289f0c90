/* simulation_rolls.c — a roll's strokes struck as hard as single strokes of
 * their dynamic.
 *
 * A roll stroke is small and wrist-driven (stroke_model.h), and the stick
 * is let loose in the fingers while it rebounds (control.h): it meets the
 * head with less of the arm's mass behind it than a single stroke, and at
 * the same striking speed strikes softer, the more so the louder and the
 * faster the roll (German grip, 26-inch drum, ff: 2 % softer at 6
 * strokes/s, 8 % at 8, 12 % at 12; French, 8 strokes/s: 1 % harder). No
 * gain is tuned by hand for it. When a score with rolls is loaded, a shadow
 * engine plays, for each hand, drum and spot a roll is played on,
 * an isolated legato stroke at REFERENCE_BPM of each dynamic its roll
 * strokes use. Then it plays the score up to its last roll stroke, and
 * each roll stroke's striking speed is scaled by the ratio of its target
 * force (the single stroke's at its dynamic; a hairpin's strokes between
 * two dynamics interpolated geometrically, as their speeds are) to the
 * force it struck with: a contact's peak force is close to proportional to
 * the speed at the head (the linear spring and damper of drum.c). The
 * speeds so found are smoothed along each hand's strokes of the roll: in
 * a fast roll a stroke strikes a few per cent harder or softer than its
 * neighbours with the same plan, from how the one before left the hand,
 * and chasing that would only move the next one. Up to MATCH_PASSES
 * passes, until no speed moves by more than TRIM_TOLERANCE. Deterministic:
 * the same score gives the same speeds.
 */
#include "simulation_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The single strokes' tempo and each hand's gap between them; the passes
 * over the rolls at most, and the change of a speed's trim that ends them;
 * the strokes of a hand on either side that a stroke's trim is smoothed
 * with; the largest trim of a striking speed either way. */
#define REFERENCE_BPM 60.0
#define REFERENCE_GAP_S 2.0
#define RAISE_PASSES 3
#define MATCH_PASSES 6
#define TRIM_TOLERANCE 0.003
#define SMOOTH_HALF 2
#define MAX_TRIM 0.3
/* A run of strokes trimmed is a fault when its force errors spread more
 * than this multiple of their spread untrimmed, plus this margin (log). */
#define UNEVEN_GROWTH 1.5
#define UNEVEN_MARGIN 0.01
/* ... or when a later contact of a stroke comes this soon after it: a buzz
 * (TP_BUZZ_S) with a margin, s. */
#define CLEAR_REBOUND_S (TP_BUZZ_S + 0.005)
/* How long the shadow plays on after the last roll stroke, s. */
#define MATCH_TAIL_S 0.3

/* One single stroke that a roll stroke's force is measured against (on the
 * tuning of the first stroke that needs it: the head's spring does not
 * change with its tuning, drum.c). */
struct reference {
    enum tp_hand hand;
    int drum;
    double pitch_hz, target_r;
    enum tp_location location;
    enum tp_dynamic dynamic;
    double force_n; /* as played; 0 when it missed the head */
};

struct rolls {
    struct reference *refs;
    int ref_count;
    int *lower, *upper; /* each record's references at its dynamic and the next
                           louder one (a hairpin's step), -1 for none */
};

static int is_roll(const struct engine *e, const struct stroke_record *r)
{
    return r->stroke.unit->variation == TP_ROLL && tp_engine_simulates(e, r->stroke.hand);
}

/* The reference of a stroke at a dynamic, added if it is new. */
static int reference_of(struct rolls *rolls, const struct tp_stroke *s, enum tp_dynamic dynamic)
{
    for (int k = 0; k < rolls->ref_count; k++) {
        const struct reference *ref = &rolls->refs[k];
        if (ref->hand == s->hand && ref->drum == s->drum && ref->target_r == s->target_r &&
            ref->location == s->unit->location && ref->dynamic == dynamic)
            return k;
    }
    rolls->refs[rolls->ref_count] = (struct reference){
        s->hand, s->drum, s->pitch_hz, s->target_r, s->unit->location, dynamic, 0.0};
    return rolls->ref_count++;
}

/* Finds the references the roll strokes need; returns how many roll strokes
 * there are (0: nothing to match), or -1 when out of memory. */
static int find_references(const struct engine *e, const struct stroke_record *records,
                           int count, struct rolls *rolls)
{
    rolls->refs = calloc(2 * (size_t)count, sizeof *rolls->refs);
    rolls->lower = malloc(count * sizeof *rolls->lower);
    rolls->upper = malloc(count * sizeof *rolls->upper);
    if (!rolls->refs || !rolls->lower || !rolls->upper)
        return -1;
    int rolled = 0;
    for (int i = 0; i < count; i++) {
        const struct tp_stroke *s = &records[i].stroke;
        rolls->lower[i] = rolls->upper[i] = -1;
        if (!is_roll(e, &records[i]))
            continue;
        rolled++;
        rolls->lower[i] = reference_of(rolls, s, s->dynamic);
        if (s->dynamic_step > 0 && s->dynamic + 1 < TP_DYNAMIC_COUNT)
            rolls->upper[i] = reference_of(rolls, s, (enum tp_dynamic)(s->dynamic + 1));
    }
    return rolled;
}

/* Plays the references, each hand's REFERENCE_GAP_S apart, and keeps their
 * forces. */
static int play_references(const struct tp_simulation_config *config,
                           const struct engine *model, struct rolls *rolls,
                           const struct tp_cancel *cancel, struct tp_error *err)
{
    int n = rolls->ref_count;
    struct stroke_record *records = calloc(n, sizeof *records);
    if (!records)
        return tp_error_set(err, "", 0, 0, "out of memory matching the rolls");
    double next_s[TP_HAND_COUNT] = {1.0, 1.0 + 0.5 * REFERENCE_GAP_S};
    int status = 0;
    for (int k = 0; k < n && status == 0; k++) {
        const struct reference *ref = &rolls->refs[k];
        const struct tp_gesture_unit *unit = tp_gesture_db_find(
            config->db, model->grip, TP_LEGATO, ref->location, model->performer);
        if (!unit) {
            status = tp_error_set(err, "", 0, 0,
                                  "the gesture database has no %s legato %s unit to match "
                                  "a roll's strokes with",
                                  tp_grip_name(model->grip), tp_location_name(ref->location));
            break;
        }
        struct stroke_record *r = &records[k];
        r->stroke = (struct tp_stroke){.hand = ref->hand,
                                       .unit = unit,
                                       .impact_s = next_s[ref->hand],
                                       .tempo_bpm = REFERENCE_BPM,
                                       .dynamic = ref->dynamic,
                                       .target_r = ref->target_r,
                                       .note = k,
                                       .drum = ref->drum,
                                       .pitch_hz = ref->pitch_hz};
        r->onset_s = r->stroke.impact_s;
        next_s[ref->hand] += REFERENCE_GAP_S;
    }
    struct engine *shadow =
        status == 0 ? tp_sim_shadow_new(config, model, n, cancel, err) : NULL;
    if (status == 0 && !shadow)
        status = -1;
    if (status == 0)
        status = tp_sim_kinematic_leads(shadow, records, n, 0.0, err);
    if (status == 0)
        status = tp_sim_shadow_play(shadow, records, n, 0.0,
                                    tp_sim_last_onset_s(records, n) + MATCH_TAIL_S, err);
    for (int k = 0; k < n && status == 0; k++)
        if (shadow->strokes[k].struck)
            rolls->refs[k].force_n = shadow->strokes[k].struck_force_n;
    tp_engine_free(shadow);
    free(records);
    return status;
}

/* The force a roll stroke should strike with, N; 0 when unknown. */
static double target_force_n(const struct rolls *rolls, const struct stroke_record *r, int i)
{
    double lower = rolls->refs[rolls->lower[i]].force_n;
    if (rolls->upper[i] < 0)
        return lower;
    double upper = rolls->refs[rolls->upper[i]].force_n;
    if (!(lower > 0) || !(upper > 0))
        return 0.0;
    double step = r->stroke.dynamic_step < 1 ? r->stroke.dynamic_step : 1.0;
    return lower * pow(upper / lower, step);
}

/* A roll stroke's place in the order of note, hand and impact: a hand's
 * strokes of one roll are a run of them. */
struct place {
    int index; /* into the records */
    int note, hand;
    double onset_s;
};

static int by_note_hand_onset(const void *a, const void *b)
{
    const struct place *x = a, *y = b;
    if (x->note != y->note)
        return x->note < y->note ? -1 : 1;
    if (x->hand != y->hand)
        return x->hand < y->hand ? -1 : 1;
    if (x->onset_s != y->onset_s)
        return x->onset_s < y->onset_s ? -1 : 1;
    return x->index < y->index ? -1 : x->index > y->index;
}

static int same_run(const struct place *a, const struct place *b)
{
    return a->note == b->note && a->hand == b->hand;
}

/* The local line through the wanted trims (by place) of the strokes within
 * SMOOTH_HALF of place k of the run [first, last) of order (those struck),
 * at k; the stroke's current trim when none was struck. */
static double smoothed_trim(const struct stroke_record *records, const struct place *order,
                            const double *wanted, int first, int last, int k)
{
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    int from = k - SMOOTH_HALF < first ? first : k - SMOOTH_HALF;
    int to = k + SMOOTH_HALF + 1 > last ? last : k + SMOOTH_HALF + 1;
    for (int m = from; m < to; m++)
        if (!isnan(wanted[m])) {
            double x = m - k, y = wanted[m];
            n++;
            sx += x;
            sy += y;
            sxx += x * x;
            sxy += x * y;
        }
    if (n < 1)
        return records[order[k].index].stroke.speed_trim;
    double spread = sxx - sx * sx / n;
    double slope = n >= 2 && spread > 0 ? (sxy - sx * sy / n) / spread : 0.0;
    return (sy - slope * sx) / n;
}

/* The passes' state: the roll strokes in order, and per place in it the
 * trim its force asks for, that trim smoothed, and the most it may have. */
struct matcher {
    struct place *order;
    int rolled;
    double *wanted, *smoothed; /* by place */
    double *cap;               /* at a run's first place: the most its trims may be */
    double *good;              /* the trims it last played without a fault */
    double *spread0;           /* at a run's first place: its spread with no trim */
    int *faulty;               /* ... and whether it had a fault on the latest pass */
};

/* The end of the run that starts at place first. */
static int run_end(const struct matcher *m, int first)
{
    int last = first + 1;
    while (last < m->rolled && same_run(&m->order[first], &m->order[last]))
        last++;
    return last;
}

/* How unevenly a run struck: the standard deviation of its strokes' log
 * force errors, leaving out its first stroke (the roll's first two start
 * from rest); 0 for fewer than three strokes. */
static double run_spread(const struct matcher *m, const struct engine *shadow,
                         const struct stroke_record *records, int first, int last)
{
    double n = 0, sum = 0, squares = 0;
    for (int k = first + 1; k < last; k++) {
        int i = m->order[k].index;
        const struct stroke_record *played = &shadow->strokes[i];
        double target = records[i].target_force_n;
        if (!played->struck || !(played->struck_force_n > 0) || !(target > 0))
            continue;
        double e = log(played->struck_force_n / target);
        n++;
        sum += e;
        squares += e * e;
    }
    return n >= 2 ? sqrt(fmax(squares / n - (sum / n) * (sum / n), 0.0)) : 0.0;
}

/* Lowers the cap of each run in which a stroke buzzed (within
 * CLEAR_REBOUND_S) or did not strike,
 * or which struck more unevenly than with no trim at all (pass 0, whose
 * spread is kept), to half its largest trim (or to that trim, when it is
 * not above 0): one cap for all the run's strokes, which keeps them even.
 * Returns how many runs did. */
static int cap_faults(struct matcher *m, const struct engine *shadow,
                      const struct stroke_record *records, int pass)
{
    int faults = 0;
    for (int first = 0, last; first < m->rolled; first = last) {
        last = run_end(m, first);
        double spread = run_spread(m, shadow, records, first, last);
        if (pass == 0)
            m->spread0[first] = spread;
        int faulty = spread > UNEVEN_GROWTH * m->spread0[first] + UNEVEN_MARGIN;
        for (int k = first; k < last; k++) {
            const struct stroke_record *played = &shadow->strokes[m->order[k].index];
            faulty |= !played->struck ||
                      (played->rebound_s > 0 && played->rebound_s < CLEAR_REBOUND_S);
        }
        double most = -MAX_TRIM;
        for (int k = first; k < last; k++) {
            double trim = records[m->order[k].index].stroke.speed_trim;
            most = fmax(most, trim);
            if (!faulty)
                m->good[k] = trim;
        }
        if (faulty)
            m->cap[first] = fmin(m->cap[first], most > 0 ? 0.5 * most : most);
        m->faulty[first] = faulty;
        faults += faulty;
    }
    return faults;
}

/* The runs of roll strokes (a hand's of one roll) that still buzzed,
 * missed or struck unevenly on the last pass go back to the trims they last
 * played without (none at first: as their dynamic asks). */
static void give_up_faults(struct matcher *m, struct stroke_record *records)
{
    for (int first = 0, last; first < m->rolled; first = last) {
        last = run_end(m, first);
        for (int k = first; k < last && m->faulty[first]; k++)
            records[m->order[k].index].stroke.speed_trim = m->good[k];
    }
}

/* Each roll stroke's trim from the forces as played: the trim that would
 * have struck its target force, smoothed along its hand's strokes of the
 * roll by a local line (see the header comment), kept under the caps of
 * the strokes it was smoothed with, and not raised on the last pass, which
 * is not played again. Returns the largest change of a trim. */
static double correct_speeds(struct matcher *m, const struct engine *shadow,
                             struct stroke_record *records, int last_pass)
{
    for (int k = 0; k < m->rolled; k++) {
        int i = m->order[k].index;
        const struct stroke_record *played = &shadow->strokes[i];
        double target = records[i].target_force_n;
        m->wanted[k] = NAN;
        if (target > 0 && played->struck && played->struck_force_n > 0)
            m->wanted[k] =
                (1.0 + records[i].stroke.speed_trim) * target / played->struck_force_n - 1.0;
    }
    for (int first = 0, last; first < m->rolled; first = last) {
        last = run_end(m, first);
        for (int k = first; k < last; k++)
            m->smoothed[k] = fmin(m->cap[first],
                                  smoothed_trim(records, m->order, m->wanted, first, last, k));
    }
    double worst = 0;
    for (int k = 0; k < m->rolled; k++) {
        struct tp_stroke *stroke = &records[m->order[k].index].stroke;
        double trim = fmax(-MAX_TRIM, fmin(MAX_TRIM, m->smoothed[k]));
        if (last_pass)
            trim = fmin(trim, stroke->speed_trim);
        worst = fmax(worst, fabs(trim - stroke->speed_trim));
        stroke->speed_trim = trim;
    }
    return worst;
}

/* The last roll stroke's impact, s. */
static double last_roll_s(const struct place *order, int rolled)
{
    double last = -INFINITY;
    for (int k = 0; k < rolled; k++)
        last = fmax(last, order[k].onset_s);
    return last;
}

/* The roll strokes of records in the order of note, hand and impact, as
 * many as rolled; NULL when out of memory. */
static struct place *roll_order(const struct rolls *rolls, const struct stroke_record *records,
                                int count, int rolled)
{
    struct place *order = malloc(rolled * sizeof *order);
    if (!order)
        return NULL;
    for (int i = 0, k = 0; i < count; i++)
        if (rolls->lower[i] >= 0)
            order[k++] = (struct place){i, records[i].stroke.note, records[i].stroke.hand,
                                        records[i].onset_s};
    qsort(order, rolled, sizeof *order, by_note_hand_onset);
    return order;
}

static int match_passes(const struct tp_simulation_config *config, const struct engine *model,
                        struct place *order, int rolled, struct stroke_record *records,
                        int count, double start_s, const struct tp_cancel *cancel,
                        struct tp_error *err)
{
    struct matcher m = {.order = order,
                        .rolled = rolled,
                        .wanted = malloc(rolled * sizeof *m.wanted),
                        .smoothed = malloc(rolled * sizeof *m.smoothed),
                        .cap = malloc(rolled * sizeof *m.cap),
                        .good = calloc(rolled, sizeof *m.good),
                        .spread0 = malloc(rolled * sizeof *m.spread0),
                        .faulty = calloc(rolled, sizeof *m.faulty)};
    struct stroke_record *planned = malloc(count * sizeof *planned);
    int ready = m.wanted && m.smoothed && m.cap && m.good && m.spread0 && m.faulty && planned;
    struct engine *shadow = ready ? tp_sim_shadow_new(config, model, count, cancel, err) : NULL;
    int status = shadow ? 0 : ready ? -1 : tp_error_set(err, "", 0, 0, "out of memory");
    for (int k = 0; k < rolled && status == 0; k++)
        m.cap[k] = MAX_TRIM;
    double end_s = last_roll_s(order, rolled) + MATCH_TAIL_S;
    for (int pass = 0; pass < MATCH_PASSES && status == 0; pass++) {
        memcpy(planned, records, count * sizeof *planned);
        status = tp_sim_kinematic_leads(shadow, planned, count, start_s, err);
        if (status == 0)
            status = tp_sim_shadow_play(shadow, planned, count, start_s, end_s, err);
        if (status != 0)
            break;
        int faults = cap_faults(&m, shadow, records, pass);
        if (pass >= RAISE_PASSES && faults == 0)
            break;
        double change = correct_speeds(&m, shadow, records, pass >= RAISE_PASSES - 1);
        if (faults == 0 && change < TRIM_TOLERANCE)
            break;
        if (pass == MATCH_PASSES - 1)
            give_up_faults(&m, records);
    }
    tp_engine_free(shadow);
    free(planned);
    free(m.wanted);
    free(m.smoothed);
    free(m.cap);
    free(m.good);
    free(m.spread0);
    free(m.faulty);
    return status;
}

int tp_sim_match_rolls(const struct tp_simulation_config *config, const struct engine *model,
                       struct stroke_record *records, int count, double start_s,
                       const struct tp_cancel *cancel, struct tp_error *err)
{
    struct rolls rolls = {0};
    struct place *order = NULL;
    int rolled = find_references(model, records, count, &rolls);
    int status =
        rolled < 0 ? tp_error_set(err, "", 0, 0, "out of memory matching the rolls") : 0;
    if (rolled > 0)
        status = play_references(config, model, &rolls, cancel, err);
    for (int i = 0; i < count && rolled > 0 && status == 0; i++)
        if (rolls.lower[i] >= 0)
            records[i].target_force_n = target_force_n(&rolls, &records[i], i);
    if (rolled > 0 && status == 0 && !(order = roll_order(&rolls, records, count, rolled)))
        status = tp_error_set(err, "", 0, 0, "out of memory matching the rolls");
    if (rolled > 0 && status == 0)
        status =
            match_passes(config, model, order, rolled, records, count, start_s, cancel, err);
    free(order);
    free(rolls.refs);
    free(rolls.lower);
    free(rolls.upper);
    return status;
}
