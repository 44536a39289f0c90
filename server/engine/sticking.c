/* sticking.c — see sticking.h. The rules, in the order they apply:
 * (a) never cross the arms, (b) alternate when the tempo asks for it,
 * (c) otherwise the hand nearer the drum, (d) a roll alternates from the
 * hand the rules give. */
#include "sticking.h"

#include <math.h>

struct sticker {
    struct tp_score *score;
    tp_gap_need_fn need_s;
    const void *context;
    const char *filename;
    struct tp_error *err;
    struct tp_drum_place place[TP_DRUM_SET_MAX];
    int last[TP_HAND_COUNT]; /* each hand's latest entry, -1 for none */
};

/* The first entry after the group of entries that share entry i's index (a
 * roll's strokes, a double stop), or count. */
static int group_end(const struct tp_score *score, int i)
{
    int j = i + 1;
    while (j < score->note_count && score->notes[j].index == score->notes[i].index)
        j++;
    return j;
}

/* Where a drum stands around the player, rad: 0 in front, negative to the
 * left (the player's left is -y). Drums are ordered around the arc by it,
 * not by y: a five-drum set's outer drums stand past the player's sides,
 * where the arc turns back towards y = 0. */
static double azimuth_rad(const struct tp_drum_place *place)
{
    return atan2(-place->towards_player[1], place->towards_player[0]);
}

/* The hand on the side of drum seen from drum other: left when it stands
 * further left around the arc, -1 for the same drum. */
static int side_hand(const struct sticker *s, int drum, int other)
{
    double a = azimuth_rad(&s->place[drum]), b = azimuth_rad(&s->place[other]);
    if (drum == other || a == b)
        return -1;
    return a < b ? TP_LEFT : TP_RIGHT;
}

/* How long hand h's previous stroke is before note, and how long it must be. */
static int in_time(const struct sticker *s, int h, const struct tp_score_note *note,
                   double *gap_s, double *need_s)
{
    *gap_s = *need_s = 0.0;
    if (s->last[h] < 0)
        return 1;
    const struct tp_score_note *before = &s->score->notes[s->last[h]];
    struct tp_score_note as = *note;
    as.hand = (enum tp_hand)h;
    *gap_s = note->onset_s - before->onset_s;
    *need_s = s->need_s(s->context, before, &as);
    return *gap_s >= *need_s - 1e-9;
}

static double distance_m(const struct sticker *s, int a, int b)
{
    return hypot(s->place[a].x_m - s->place[b].x_m, s->place[a].y_m - s->place[b].y_m);
}

/* Rule (c): the hand whose latest stroke was on the drum nearest note's (a
 * hand that has not played is furthest); a tie to the hand that played
 * last. Before any stroke: the hand on the drum's side of the set, the
 * right for the middle. */
static int nearer_hand(const struct sticker *s, const struct tp_score_note *note)
{
    const struct tp_score_note *n = s->score->notes;
    if (s->last[TP_LEFT] < 0 && s->last[TP_RIGHT] < 0)
        return s->place[note->drum].y_m < -1e-9 ? TP_LEFT : TP_RIGHT;
    double d[TP_HAND_COUNT];
    for (int h = 0; h < TP_HAND_COUNT; h++)
        d[h] = s->last[h] < 0 ? INFINITY : distance_m(s, n[s->last[h]].drum, note->drum);
    if (fabs(d[TP_LEFT] - d[TP_RIGHT]) > 1e-9)
        return d[TP_LEFT] < d[TP_RIGHT] ? TP_LEFT : TP_RIGHT;
    return s->last[TP_LEFT] > s->last[TP_RIGHT] ? TP_LEFT : TP_RIGHT;
}

/* Rule (a): the hand the previous note (not a double stop) or, on the same
 * drum as that, the next note asks for; -1 when neither does. *from is set
 * to the entry that decided. */
static int uncrossed_hand(const struct sticker *s, int i, int end, int *from)
{
    const struct tp_score_note *n = s->score->notes;
    *from = -1;
    if (i > 0 && n[i - 1].sticking != TP_STICK_BOTH && n[i - 1].drum != n[i].drum) {
        *from = i - 1;
        return side_hand(s, n[i].drum, n[i - 1].drum);
    }
    if (end < s->score->note_count && n[end].drum != n[i].drum) {
        *from = end;
        return side_hand(s, n[i].drum, n[end].drum);
    }
    return -1;
}

static int crossing_error(const struct sticker *s, const struct tp_score_note *note, int h,
                          int from, double gap_s, double need_s)
{
    const struct tp_score_note *other = &s->score->notes[from];
    return tp_error_set(s->err, s->filename, note->line, note->col,
                        "note %d (auto): drum %d stands to the %s of drum %d (note %d), so "
                        "the %s hand plays it (the arms never cross), but that hand's "
                        "previous stroke is %.3f s before and a %s %s stroke needs %.3f s: "
                        "give it more beats, or write the hands",
                        note->index, note->drum + 1, tp_hand_name((enum tp_hand)h),
                        other->drum + 1, other->index, tp_hand_name((enum tp_hand)h), gap_s,
                        tp_variation_name(note->variation), tp_dynamic_name(note->dynamic),
                        need_s);
}

static int neither_error(const struct sticker *s, const struct tp_score_note *note,
                         const double gap_s[2], const double need_s[2])
{
    return tp_error_set(s->err, s->filename, note->line, note->col,
                        "note %d (auto): neither hand can play it: the left hand's previous "
                        "stroke is %.3f s before (%.3f s needed), the right's %.3f s (%.3f s "
                        "needed): give it more beats",
                        note->index, gap_s[TP_LEFT], need_s[TP_LEFT], gap_s[TP_RIGHT],
                        need_s[TP_RIGHT]);
}

/* The hand of the auto entry i (a note, or a roll's first stroke) by rules
 * (a) to (c); -1 with an error when no hand can play it. */
static int choose_hand(const struct sticker *s, int i, int end)
{
    const struct tp_score_note *note = &s->score->notes[i];
    double gap_s[2], need_s[2];
    int ok[2];
    for (int h = 0; h < TP_HAND_COUNT; h++)
        ok[h] = in_time(s, h, note, &gap_s[h], &need_s[h]);
    int from, h = uncrossed_hand(s, i, end, &from);
    if (h >= 0 && from < i && !ok[h])
        return crossing_error(s, note, h, from, gap_s[h], need_s[h]);
    if (h < 0 || (from > i && !ok[h]))
        h = nearer_hand(s, note);
    if (!ok[h])
        h = !h;
    if (!ok[h])
        return neither_error(s, note, gap_s, need_s);
    return h;
}

/* The hand a roll's group starts from when an entry of it is written: a
 * roll tied to a note of a written hand starts from the hand that brings
 * that note in turn; -1 when every entry is auto. */
static int written_start(const struct tp_score *score, int i, int end)
{
    for (int j = i; j < end; j++)
        if (score->notes[j].sticking == TP_STICK_WRITTEN)
            return score->notes[j].hand ^ (score->notes[j].stroke & 1);
    return -1;
}

/* Sticks the group of entries [i, end) (one score note). */
static int stick_group(struct sticker *s, int i, int end)
{
    struct tp_score_note *n = s->score->notes;
    int has_auto = 0;
    for (int j = i; j < end; j++)
        has_auto |= n[j].sticking == TP_STICK_AUTO;
    if (has_auto) {
        int h = written_start(s->score, i, end);
        if (h < 0)
            h = choose_hand(s, i, end);
        if (h < 0)
            return -1;
        for (int j = i; j < end; j++)
            if (n[j].sticking == TP_STICK_AUTO) {
                n[j].hand = (enum tp_hand)(h ^ (n[j].stroke & 1));
                n[j].sticking = TP_STICK_CHOSEN;
            }
    }
    for (int j = i; j < end; j++)
        s->last[n[j].hand] = j;
    return 0;
}

int tp_sticking_further_left(const struct tp_drum_set *set, int a, int b)
{
    struct tp_drum_place place[TP_DRUM_SET_MAX];
    tp_drum_set_place(set, TP_STICKING_PLAYER_X_M, place);
    return azimuth_rad(&place[a]) < azimuth_rad(&place[b]) - 1e-9;
}

int tp_sticking_choose(struct tp_score *score, tp_gap_need_fn need_s, const void *context,
                       const char *filename, struct tp_error *err)
{
    struct sticker s = {.score = score,
                        .need_s = need_s,
                        .context = context,
                        .filename = filename,
                        .err = err,
                        .last = {-1, -1}};
    tp_drum_set_place(&score->set, TP_STICKING_PLAYER_X_M, s.place);
    for (int i = 0; i < score->note_count;) {
        int end = group_end(score, i);
        if (stick_group(&s, i, end) < 0)
            return -1;
        i = end;
    }
    return 0;
}
