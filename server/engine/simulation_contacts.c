/* simulation_contacts.c — contacts attached to notes. A contact's note is
 * the hand's stroke whose impact is nearest its onset (within
 * NOTE_WINDOW_S); the first contact of a stroke is its primary, the later
 * ones are rebounds (primary 0). A stray contact, further from every
 * impact, is a rebound of the hand's latest stroke (note -1 and primary 0
 * only before any stroke).
 */
#include "simulation_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The hand's stroke (a reference, tp_engine_record) whose impact is nearest
 * t_s, within NOTE_WINDOW_S, or -1. */
static int nearest_stroke(struct engine *e, enum tp_hand hand, double t_s)
{
    int best = -1;
    double best_gap = NOTE_WINDOW_S;
    for (int i = 0; i < tp_engine_record_count(e); i++) {
        int ref = tp_engine_record_ref(e, i);
        const struct stroke_record *r = tp_engine_record(e, ref);
        if (!r)
            continue;
        double gap = fabs(r->onset_s - t_s);
        if (r->stroke.hand == hand && gap < best_gap) {
            best = ref;
            best_gap = gap;
        }
    }
    return best;
}

/* The hand's stroke with the latest impact due at or before t_s, or -1. */
static int latest_stroke(struct engine *e, enum tp_hand hand, double t_s)
{
    int best = -1;
    double best_onset_s = -INFINITY;
    for (int i = 0; i < tp_engine_record_count(e); i++) {
        int ref = tp_engine_record_ref(e, i);
        const struct stroke_record *r = tp_engine_record(e, ref);
        if (r && r->stroke.hand == hand && r->onset_s <= t_s && r->onset_s > best_onset_s) {
            best = ref;
            best_onset_s = r->onset_s;
        }
    }
    return best;
}

/* The tuning of the drum a contact is on: its stroke's note's pitch when the
 * stroke was on that drum, else the drum's first tuning. */
static double contact_pitch_hz(const struct engine *e, const struct tp_contact_report *c,
                               const struct stroke_record *r)
{
    if (r && r->stroke.drum == c->drum && r->stroke.pitch_hz > 0)
        return r->stroke.pitch_hz;
    return tp_drum_pitch_hz(e->drum, c->drum);
}

static void fill_impact(const struct tp_contact_report *c, int note, int hit, int primary,
                        struct tp_impact *out)
{
    out->time_s = c->onset_s;
    out->hand = c->hand;
    out->note = note;
    out->hit = hit;
    out->primary = primary;
    out->x_m = c->x_m;
    out->y_m = c->y_m;
    out->r = c->r;
    out->theta_rad = c->theta_rad;
    out->velocity_mps = c->velocity_mps;
    out->force_n = c->force_n;
    out->contact_ms = c->contact_ms;
    out->impulse_ns = c->impulse_ns;
    out->drum = c->drum + 1;
}

void tp_engine_contact(struct engine *e, const struct tp_contact_report *c)
{
    enum tp_hand h = c->hand;
    struct tp_event event;
    memset(&event, 0, sizeof event);
    if (c->kind == TP_CONTACT_PEAK) {
        int ref = nearest_stroke(e, h, c->onset_s);
        struct stroke_record *near = tp_engine_record(e, ref);
        e->contact_primary[h] = near && !near->struck;
        if (!near)
            ref = latest_stroke(e, h, c->onset_s);
        e->contact_stroke[h] = ref;
        if (e->contact_primary[h]) {
            near->struck = 1;
            near->struck_s = c->onset_s;
            near->struck_force_n = c->force_n;
        }
        event.kind = TP_EVENT_IMPACT;
    } else {
        event.kind = TP_EVENT_CONTACT_END;
    }
    int ref = e->contact_stroke[h];
    struct stroke_record *r = tp_engine_record(e, ref);
    if (c->kind == TP_CONTACT_PEAK && r && !e->contact_primary[h] && r->struck &&
        !(r->rebound_s > 0))
        r->rebound_s = c->onset_s - r->struck_s;
    fill_impact(c, r ? r->stroke.note : -1, r ? tp_engine_record_id(e, ref) : -1,
                e->contact_primary[h], &event.impact);
    event.impact.pitch_hz = contact_pitch_hz(e, c, r);
    event.impact.stroke = r ? r->stroke.stroke : 0; /* a live roll's too */
    double centre_m[2], radius_m;
    tp_drum_head_place(e->drum, c->drum, centre_m, &radius_m);
    event.impact.drum_x_m = centre_m[0];
    event.impact.drum_y_m = centre_m[1];
    tp_engine_push_event(e, &event);
}
