/* sticking.h — the hands of a score's `auto` notes (the planner's sticking),
 * chosen after parsing from the notes before and after each one, the set's
 * geometry and the playable-gap rule; the rules and their reasons are in
 * server/doc/score-format.md, "Sticking: auto".
 *
 * In: a parsed score (notes with TP_STICK_AUTO still on the right hand) and
 * the shortest time one hand needs between two strokes. Out: every `auto`
 * note's hand (TP_STICK_CHOSEN), or the first that neither hand can play,
 * as FILE:LINE:COL with why. A pure function of its inputs: no physics.
 */
#ifndef TP_STICKING_H
#define TP_STICKING_H

#include "error.h"
#include "score.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Where the sticking sees the set: placed as tp_drum_set_place does for a
 * player this far behind the drum in front (the drums' order and the
 * distances between them hardly depend on it), m. */
#define TP_STICKING_PLAYER_X_M 0.6

/* 1 when drum a (0-based place) stands further to the player's left than
 * drum b: the order of the `drums` line in the american setup, mirrored in
 * the german. */
int tp_sticking_further_left(const struct tp_drum_set *set, int a, int b);

/* The shortest time after before (the same hand's previous stroke) at which
 * note can be struck by note->hand, s. */
typedef double (*tp_gap_need_fn)(const void *context, const struct tp_score_note *before,
                                 const struct tp_score_note *note);

/* Chooses the hand of every TP_STICK_AUTO entry of score (a roll's strokes
 * alternate from its first). Returns 0, or -1 with err at the first note
 * that no hand can play without crossing the arms or striking too soon. */
int tp_sticking_choose(struct tp_score *score, tp_gap_need_fn need_s, const void *context,
                       const char *filename, struct tp_error *err);

#ifdef __cplusplus
}
#endif

#endif
