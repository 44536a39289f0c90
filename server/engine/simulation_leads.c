/* simulation_leads.c — when each stroke must be planned so that its
 * impact lands on time.
 *
 * The planner puts a unit's impact frame at impact_s - lead_s. The units
 * aim below the head (stroke_model.h), so the stick meets the head before
 * the impact frame; the servos, with their inverse-dynamics feed-forward,
 * add a tracking lag of a fraction of a millisecond. When a score is
 * loaded, each note's lead is first taken from the plan's kinematics (when
 * the planned tip reaches the head); config.lead_passes passes of a shadow
 * engine, playing the score from the same state, then correct each note's
 * lead by its primary contact's error (deterministic: the same score gives
 * the same leads). Live hits use a table of leads by variation and dynamic,
 * measured the same way, with one pass, on isolated strokes at 90 bpm
 * (tp_simulation_prepare_live). The planner plays a stroke's strike at its
 * striking speed's pace at any tempo, so the lead's kinematic part does not
 * change with the beat; what the tempo changes (the preparation, and so the
 * servos' state at the downstroke) moves the lead a little: a second, slower
 * mf stroke of each variation gives the lead's slope against the period,
 * and a live hit at another tempo takes its lead on that line.
 */
#include "simulation_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Lead calibration: passes of live calibration, the window in which the
 * planned tip is looked for, and the error that ends the passes. */
#define LIVE_CALIBRATION_PASSES 1
#define KINEMATIC_WINDOW_S 0.15
#define CALIBRATION_TOLERANCE_S 0.0002
/* Live leads are measured at this tempo, and their slope against the beat
 * period from one more mf stroke at the slower one; a hand's strokes are
 * this far apart at 90 bpm (further apart in proportion at slower tempi). */
#define LIVE_CALIBRATION_BPM 90.0
#define LIVE_SLOPE_BPM 45.0
#define LIVE_CALIBRATION_GAP_S 1.5

/* Corrects each stroke's lead by its primary contact's error; returns the
 * largest error, s. */
static double correct_leads(struct engine *shadow, struct stroke_record *records, int count)
{
    double worst = 0;
    for (int i = 0; i < count; i++) {
        const struct stroke_record *played = &shadow->strokes[i];
        if (!played->struck)
            continue;
        double error = played->struck_s - played->onset_s;
        records[i].stroke.lead_s += error;
        worst = fmax(worst, fabs(error));
    }
    return worst;
}

/* When the planned tip of a stroke first reaches the head, searched from
 * KINEMATIC_WINDOW_S before its onset (1 ms samples, interpolated); the
 * onset itself when it never does. */
static double planned_contact_s(const struct engine *e, const struct stroke_record *r)
{
    double previous_gap = INFINITY;
    for (double t = r->onset_s - KINEMATIC_WINDOW_S; t < r->onset_s + KINEMATIC_WINDOW_S;
         t += 0.001) {
        struct tp_arm_target target;
        struct tp_arm_pose pose;
        tp_planner_sample(e->planner, r->stroke.hand, t, &target);
        tp_arm_fk(&e->skeleton, r->stroke.hand, target.angle_rad, &pose);
        double gap = pose.tip_m[2] - TP_MALLET_RADIUS_M;
        if (gap <= 0 && previous_gap > 0 && isfinite(previous_gap))
            return t - 0.001 * gap / (gap - previous_gap);
        previous_gap = gap;
    }
    return r->onset_s;
}

/* First estimate of the leads from the plan alone: a unit aims below the
 * head, so its tip reaches the head before the impact frame. */
static int kinematic_leads(struct engine *shadow, struct stroke_record *records, int count,
                           struct tp_error *err)
{
    memcpy(shadow->strokes, records, count * sizeof *records);
    shadow->stroke_count = count;
    if (tp_engine_replan(shadow, err) != 0)
        return -1;
    for (int i = 0; i < count; i++)
        if (tp_engine_simulates(shadow, records[i].stroke.hand))
            records[i].stroke.lead_s +=
                planned_contact_s(shadow, &records[i]) - records[i].onset_s;
    return 0;
}

struct engine *tp_sim_shadow_new(const struct tp_simulation_config *config,
                                 const struct engine *model, int count,
                                 const struct tp_cancel *cancel, struct tp_error *err)
{
    struct engine *shadow = tp_engine_new(config, model->grip, model->performer);
    if (!shadow || tp_engine_reserve(shadow, count, err) != 0) {
        tp_engine_free(shadow);
        tp_error_set(err, "", 0, 0, "out of memory calibrating the strokes");
        return NULL;
    }
    memcpy(shadow->gains, model->gains, sizeof shadow->gains);
    tp_engine_use_set(shadow, &model->set);
    shadow->cancel = cancel;
    return shadow;
}

int tp_sim_shadow_play(struct engine *shadow, const struct stroke_record *records, int count,
                       double start_s, double end_s, struct tp_error *err)
{
    tp_engine_restart(shadow, start_s);
    memcpy(shadow->strokes, records, count * sizeof *records);
    shadow->stroke_count = count;
    if (tp_engine_replan(shadow, err) != 0)
        return -1;
    tp_engine_run_until(shadow, end_s);
    if (shadow->cancelled)
        return tp_error_set(err, "", 0, 0, "the stroke calibration was cancelled");
    return 0;
}

int tp_sim_kinematic_leads(struct engine *shadow, struct stroke_record *records, int count,
                           double start_s, struct tp_error *err)
{
    tp_engine_restart(shadow, start_s);
    return kinematic_leads(shadow, records, count, err);
}

/* Finds the leads of the strokes in records: from the plan's kinematics,
 * then by playing them in a shadow engine from the ready pose at start_s
 * (see the header comment). */
int tp_sim_calibrate_leads(const struct tp_simulation_config *config,
                           const struct engine *model, struct stroke_record *records, int count,
                           double start_s, double end_s, int passes,
                           const struct tp_cancel *cancel, struct tp_error *err)
{
    struct engine *shadow = tp_sim_shadow_new(config, model, count, cancel, err);
    if (!shadow)
        return -1;
    int status = tp_sim_kinematic_leads(shadow, records, count, start_s, err);
    for (int pass = 0; pass < passes && status == 0; pass++) {
        status = tp_sim_shadow_play(shadow, records, count, start_s, end_s, err);
        if (status == 0 && correct_leads(shadow, records, count) < CALIBRATION_TOLERANCE_S)
            break;
    }
    tp_engine_free(shadow);
    return status;
}

double tp_sim_last_onset_s(const struct stroke_record *records, int count)
{
    double last = -INFINITY;
    for (int i = 0; i < count; i++)
        last = fmax(last, records[i].onset_s);
    return last;
}

/* One isolated live stroke at t_s; its note number says which lead it measures. */
static void live_record(struct stroke_record *r, const struct tp_gesture_unit *unit,
                        enum tp_hand hand, double t_s, double tempo_bpm,
                        enum tp_dynamic dynamic, int note)
{
    memset(r, 0, sizeof *r);
    r->stroke = (struct tp_stroke){.hand = hand,
                                   .unit = unit,
                                   .impact_s = t_s,
                                   .tempo_bpm = tempo_bpm,
                                   .dynamic = dynamic,
                                   .target_r = tp_location_radius(TP_ONE_THIRD),
                                   .note = note};
    r->onset_s = t_s;
}

/* Isolated strokes of every variation (a roll's stroke as a live roll
 * plays it, one by one) and dynamic at LIVE_CALIBRATION_BPM
 * (notes v * TP_DYNAMIC_COUNT + d), then one mf stroke of each variation at
 * LIVE_SLOPE_BPM (notes LIVE_SLOPE_NOTE + v); hands alternating. */
#define LIVE_SLOPE_NOTE (TP_VARIATION_COUNT * TP_DYNAMIC_COUNT)

#define LIVE_RECORDS_MAX (LIVE_SLOPE_NOTE + TP_VARIATION_COUNT)

static int live_records(const struct tp_simulation *sim, const struct engine *e,
                        struct stroke_record *records, int *count)
{
    int n = 0;
    double t_s = e->time_s + 1.0;
    for (int slow = 0; slow < 2; slow++)
        for (int v = 0; v < TP_VARIATION_COUNT; v++)
            for (int d = slow ? TP_MF : 0; d < (slow ? TP_MF + 1 : TP_DYNAMIC_COUNT); d++) {
                const struct tp_gesture_unit *unit = tp_gesture_db_find(
                    sim->config.db, e->grip, (enum tp_variation)v, TP_ONE_THIRD, e->performer);
                if (!unit)
                    continue;
                double tempo_bpm = slow ? LIVE_SLOPE_BPM : LIVE_CALIBRATION_BPM;
                t_s += slow ? LIVE_CALIBRATION_GAP_S * LIVE_CALIBRATION_BPM / LIVE_SLOPE_BPM / 2
                            : 0.0;
                live_record(&records[n], unit, n % 2 ? TP_LEFT : TP_RIGHT, t_s, tempo_bpm,
                            (enum tp_dynamic)d,
                            slow ? LIVE_SLOPE_NOTE + v : v * TP_DYNAMIC_COUNT + d);
                t_s += slow ? 0.0 : LIVE_CALIBRATION_GAP_S / 2;
                n++;
            }
    *count = n;
    return n > 0 ? 0 : -1;
}

/* The live leads of engine e (see the header comment), measured in a
 * shadow engine. */
int tp_sim_measure_live_leads(const struct tp_simulation_config *config, const struct engine *e,
                              struct live_leads *leads, const struct tp_cancel *cancel,
                              struct tp_error *err)
{
    const struct tp_simulation view = {.config = *config};
    struct stroke_record records[LIVE_RECORDS_MAX];
    int count = 0;
    if (live_records(&view, e, records, &count) != 0)
        return tp_error_set(err, "", 0, 0,
                            "the gesture database has no one_third unit for the %s grip",
                            tp_grip_name(e->grip));
    if (tp_sim_calibrate_leads(config, e, records, count, e->time_s,
                               tp_sim_last_onset_s(records, count) + 0.5,
                               LIVE_CALIBRATION_PASSES, cancel, err) != 0)
        return -1;
    memset(leads, 0, sizeof *leads);
    for (int i = 0; i < count; i++) {
        int note = records[i].stroke.note;
        if (note < LIVE_SLOPE_NOTE)
            leads->at_calibration_s[note / TP_DYNAMIC_COUNT][note % TP_DYNAMIC_COUNT] =
                records[i].stroke.lead_s;
    }
    const double period_change_s = 60.0 / LIVE_SLOPE_BPM - 60.0 / LIVE_CALIBRATION_BPM;
    for (int i = 0; i < count; i++) {
        int v = records[i].stroke.note - LIVE_SLOPE_NOTE;
        if (v >= 0)
            leads->per_period_s[v] =
                (records[i].stroke.lead_s - leads->at_calibration_s[v][TP_MF]) /
                period_change_s;
    }
    return 0;
}

/* The lead of a live stroke at tempo_bpm. */
double tp_sim_live_lead_s(const struct live_leads *leads, enum tp_variation variation,
                          enum tp_dynamic dynamic, double tempo_bpm)
{
    return leads->at_calibration_s[variation][dynamic] +
           leads->per_period_s[variation] * (60.0 / tempo_bpm - 60.0 / LIVE_CALIBRATION_BPM);
}
