/* playable.c — see playable.h. */
#include "playable.h"

#include <stdlib.h>
#include <math.h>

#include "planner.h"
#include "sticking.h"
#include "stroke_model.h"

/* The stroke that plays note n. */
static struct tp_stroke note_stroke(const struct tp_score_note *n,
                                    const struct tp_gesture_db *db)
{
    return tp_note_stroke(
        n, tp_gesture_db_find(db, n->grip, n->variation, n->location, n->performer));
}

static const char *performer_name(const struct tp_gesture_db *db, int performer)
{
    return performer >= 0 && performer < db->performer_count ? db->performers[performer].name
                                                             : "an unknown performer";
}

/* The note's unit is in the database. */
static int check_unit(const struct tp_score_note *n, const struct tp_gesture_db *db,
                      const char *filename, struct tp_error *err)
{
    if (tp_gesture_db_find(db, n->grip, n->variation, n->location, n->performer))
        return 0;
    return tp_error_set(err, filename, n->line, n->col,
                        "note %d: the gesture database has no unit for a %s %s %s stroke "
                        "by %s",
                        n->index, tp_grip_name(n->grip), tp_variation_name(n->variation),
                        tp_location_name(n->location), performer_name(db, n->performer));
}

/* The note keeps the score's first grip and performer. */
static int check_player(const struct tp_score_note *n, const struct tp_score_note *first,
                        const struct tp_gesture_db *db, const char *filename,
                        struct tp_error *err)
{
    if (n->grip != first->grip)
        return tp_error_set(err, filename, n->line, n->col,
                            "note %d: the grip changes from %s (line %d) to %s: a score "
                            "plays with one grip",
                            n->index, tp_grip_name(first->grip), first->line,
                            tp_grip_name(n->grip));
    if (n->performer != first->performer)
        return tp_error_set(err, filename, n->line, n->col,
                            "note %d: the performer changes from %s (line %d) to %s: a score "
                            "plays with one performer",
                            n->index, performer_name(db, first->performer), first->line,
                            performer_name(db, n->performer));
    return 0;
}

/* Note i of the score as the torso's turn sees it. */
static struct tp_turn_stroke turn_note(const struct tp_score *score, int i)
{
    const struct tp_score_note *n = &score->notes[i];
    int stop_drum = -1;
    for (int k = i - 1; k <= i + 1; k += 2)
        if (k >= 0 && k < score->note_count && score->notes[k].index == n->index &&
            score->notes[k].hand != n->hand)
            stop_drum = score->notes[k].drum;
    return (struct tp_turn_stroke){n->hand,  n->drum, n->onset_s, 1, n->variation == TP_ROLL,
                                   stop_drum};
}

/* The torso's yaw for note i, between its neighbours (the planner's rule). */
static double note_yaw_rad(const struct tp_score *score, int i,
                           const struct tp_planner *planner)
{
    struct tp_turn_stroke before, s = turn_note(score, i), after;
    if (i > 0)
        before = turn_note(score, i - 1);
    if (i + 1 < score->note_count)
        after = turn_note(score, i + 1);
    return tp_planner_stroke_yaw_rad(planner, i > 0 ? &before : NULL, &s,
                                     i + 1 < score->note_count ? &after : NULL);
}

/* A double stop on two drums (left's entry, then right's): each arm turns
 * about its shoulder to its drum no further than it can. */
static int check_double_stop(const struct tp_score_note *left,
                             const struct tp_score_note *right,
                             const struct tp_planner *planner, const struct tp_gesture_db *db,
                             const char *filename, struct tp_error *err)
{
    struct tp_stroke l = note_stroke(left, db), r = note_stroke(right, db);
    double reach = tp_planner_double_stop_reach_rad(planner, &l, &r);
    if (reach <= TP_PLANNER_SWING_MAX_RAD)
        return 0;
    return tp_error_set(err, filename, left->line, left->col,
                        "note %d: a double stop on drums %d and %d turns an arm %.0f deg about "
                        "its shoulder, and an arm turns at most %.0f deg: play it on two "
                        "drums side by side, or as two notes",
                        left->index, left->drum + 1, right->drum + 1, reach * 180.0 / M_PI,
                        TP_PLANNER_SWING_MAX_RAD * 180.0 / M_PI);
}

/* The torso can turn from the note before (of either hand) to note i's yaw
 * in the time between their onsets, at its fastest turn; a double stop's
 * arms reach its two drums. */
static int check_turn(const struct tp_score *score, int i, const struct tp_planner *planner,
                      const struct tp_gesture_db *db, const char *filename,
                      struct tp_error *err)
{
    if (i == 0)
        return 0;
    const struct tp_score_note *n = &score->notes[i], *before = &score->notes[i - 1];
    if (before->index == n->index && before->drum != n->drum)
        return check_double_stop(before, n, planner, db, filename, err);
    double turn_rad = note_yaw_rad(score, i, planner) - note_yaw_rad(score, i - 1, planner);
    double need_s = tp_planner_turn_time_s(turn_rad);
    double gap_s = n->onset_s - before->onset_s;
    if (need_s <= gap_s + 1e-9)
        return 0;
    return tp_error_set(err, filename, n->line, n->col,
                        "note %d: the torso turns %.0f deg from the %s hand's drum %d (note "
                        "%d) to the %s hand's drum %d in %.3f s, and needs %.3f s (it turns "
                        "at most %.0f rad/s): give the note more time, or play it on a "
                        "nearer drum or with the other hand",
                        n->index, fabs(turn_rad) * 180.0 / M_PI, tp_hand_name(before->hand),
                        before->drum + 1, before->index, tp_hand_name(n->hand), n->drum + 1,
                        gap_s, need_s, tp_planner_turn_peak_rps());
}

/* What would make a roll's stroke, the note a roll is tied to, or the note
 * after a roll playable. */
static const char *roll_gap_advice(const struct tp_score_note *n)
{
    if (n->variation == TP_ROLL)
        return "lower the roll's rate (`rate N`)";
    if (n->stroke > 0)
        return "lower the roll's rate (`rate N`) or end it on a softer stroke";
    return "give the roll or the note more room, or play the note with the other hand";
}

/* A roll's stroke, or the note it is tied to, too soon after its hand's
 * previous stroke: which stroke, and what would work. */
static int roll_gap_error(const struct tp_score_note *n, const struct tp_score_note *previous,
                          double gap_s, double need_s, const char *filename,
                          struct tp_error *err)
{
    return tp_error_set(err, filename, n->line, n->col,
                        "note %d, stroke %d: the %s hand's previous stroke (note %d, stroke "
                        "%d) is %.3f s before; a %s %s stroke needs %.3f s: %s",
                        n->index, n->stroke, tp_hand_name(n->hand), previous->index,
                        previous->stroke, gap_s, tp_variation_name(n->variation),
                        tp_dynamic_name(n->dynamic), need_s, roll_gap_advice(n));
}

double tp_note_gap_need_s(const struct tp_planner *planner, const struct tp_gesture_db *db,
                          const struct tp_score_note *before, const struct tp_score_note *note)
{
    struct tp_stroke previous = note_stroke(before, db), stroke = note_stroke(note, db);
    return tp_planner_shortest_gap_s(planner, &previous, &stroke);
}

/* The note comes late enough after its hand's previous one (NULL: none). */
static int check_gap(const struct tp_score_note *n, const struct tp_score_note *previous,
                     const struct tp_planner *planner, const struct tp_gesture_db *db,
                     const char *filename, struct tp_error *err)
{
    if (!previous)
        return 0;
    double need_s = tp_note_gap_need_s(planner, db, previous, n);
    double gap_s = n->onset_s - previous->onset_s;
    if (gap_s >= need_s - 1e-9)
        return 0;
    if (n->variation == TP_ROLL || n->stroke > 0 || previous->variation == TP_ROLL)
        return roll_gap_error(n, previous, gap_s, need_s, filename, err);
    return tp_error_set(err, filename, n->line, n->col,
                        "note %d: the %s hand's previous stroke (note %d) is %.3f s before; "
                        "a %s %s stroke at %.0f bpm needs %.3f s: give it more beats, or "
                        "play it with the other hand",
                        n->index, tp_hand_name(n->hand), previous->index, gap_s,
                        tp_variation_name(n->variation), tp_dynamic_name(n->dynamic),
                        n->tempo_bpm, need_s);
}

/* Checks every note of score, with a planner for its grip and performer. */
static int check_notes(const struct tp_score *score, const struct tp_gesture_db *db,
                       const struct tp_planner *planner, const char *filename,
                       struct tp_error *err)
{
    const struct tp_score_note *last[TP_HAND_COUNT] = {NULL, NULL};
    for (int i = 0; i < score->note_count; i++) {
        const struct tp_score_note *n = &score->notes[i];
        if (check_unit(n, db, filename, err) != 0 ||
            check_player(n, &score->notes[0], db, filename, err) != 0 ||
            check_turn(score, i, planner, db, filename, err) != 0 ||
            check_gap(n, last[n->hand], planner, db, filename, err) != 0)
            return -1;
        last[n->hand] = n;
    }
    return 0;
}

struct gap_rule {
    const struct tp_planner *planner;
    const struct tp_gesture_db *db;
};

/* The gap rule for the sticking: a note without a unit in the database is
 * left to check_unit (no time needed here). */
static double gap_need_s(const void *context, const struct tp_score_note *before,
                         const struct tp_score_note *note)
{
    const struct gap_rule *rule = context;
    const struct tp_gesture_db *db = rule->db;
    if (!tp_gesture_db_find(db, before->grip, before->variation, before->location,
                            before->performer) ||
        !tp_gesture_db_find(db, note->grip, note->variation, note->location, note->performer))
        return 0.0;
    return tp_note_gap_need_s(rule->planner, db, before, note);
}

int tp_score_validate(struct tp_score *score, const struct tp_gesture_db *db,
                      const char *filename, struct tp_error *err)
{
    tp_error_clear(err);
    if (score->note_count == 0)
        return 0;
    const struct tp_score_note *first = &score->notes[0];
    if (check_unit(first, db, filename, err) != 0)
        return -1;
    struct tp_planner *planner =
        tp_planner_new(db, first->performer, first->grip, TP_STROKE_HEAD_RADIUS_M);
    if (!planner)
        return tp_error_set(err, filename, first->line, first->col,
                            "out of memory for the planner");
    tp_planner_use_set(planner, &score->set);
    struct gap_rule rule = {planner, db};
    int status = tp_sticking_choose(score, gap_need_s, &rule, filename, err);
    if (status == 0)
        status = check_notes(score, db, planner, filename, err);
    tp_planner_free(planner);
    return status;
}
