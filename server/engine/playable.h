/* playable.h — every note of a score playable as written, or the score
 * refused before anything plays: the one validation that `check`, `render`
 * and the daemon's /score/load and /score/text apply, backed by the
 * planner's knowledge of how it plays a stroke (planner.h, the
 * playable-stroke rule).
 *
 * In: a parsed score and the gesture database. Out: 0, or the first note
 * that cannot be played as written, as FILE:LINE:COL with why and what would
 * work: a unit missing from the database, a grip or performer that changes
 * within the score (a body is built for one of each), a note on a drum of
 * the set other than the one in front of the player (the body does not turn
 * to the others yet), or a note too soon after its hand's previous stroke,
 * with the shortest time that works.
 */
#ifndef TP_PLAYABLE_H
#define TP_PLAYABLE_H

#include "error.h"
#include "gesture_db.h"
#include "score.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The shortest time after before (the same hand's previous stroke) at which
 * note can be struck, s: the planner's playable-stroke rule
 * (tp_planner_shortest_gap_s), which the check of every note and the
 * sticking of `auto` notes share. Both notes' units must be in db. */
struct tp_planner;
double tp_note_gap_need_s(const struct tp_planner *planner, const struct tp_gesture_db *db,
                          const struct tp_score_note *before, const struct tp_score_note *note);

/* Chooses the hands of the score's `auto` notes (sticking.h, with the gap
 * rule above), then checks every note (filename names it in errors).
 * Returns 0, or -1 with err at the first note that no hand can play or that
 * cannot be played as written. */
int tp_score_validate(struct tp_score *score, const struct tp_gesture_db *db,
                      const char *filename, struct tp_error *err);

#ifdef __cplusplus
}
#endif

#endif
