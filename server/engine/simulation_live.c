/* simulation_live.c — the live strokes of an engine (tp_simulation_hit):
 * bounded in number, kept in fixed arrays made with the engine, and
 * scheduled so that adding one, admitting it to the planner and forgetting
 * it cost O(log n) at most, with no allocation, in the step loop.
 *
 * A stroke waits in its hand's heap (by impact time) until it is due for
 * the planner: LIVE_ADMIT_AHEAD_S before its impact, which is more than any
 * stroke's motion before it, or as soon as the hand has no planned stroke
 * still ahead. So the planner holds only the strokes about to play (its
 * cost does not grow with hits sent far ahead), and a stroke reaches it
 * before the motion of the hand's previous stroke blends towards it, which
 * keeps the plan the same as if every stroke had been planned at once.
 * Once planned, a stroke waits in a heap by impact time for its primary
 * contact; without one within the contact window after its impact it is
 * reported unplayed (TP_EVENT_HIT_UNPLAYED). Its record then stays
 * LIVE_KEEP_S for its rebounds to be attributed to it, and its slot is
 * freed in the order strokes were done.
 */
#include "simulation_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* Strokes done (struck or reported unplayed) per step at most, so that a
 * burst of them cannot fill the event queue in one step. */
#define LIVE_DONE_PER_STEP 4

/* ---- heaps of slot indices, by a key of their slots ------------------------ */

static double slot_onset(const struct live_strokes *live, int slot)
{
    return live->slot[slot].record.onset_s;
}

static void heap_swap(int *heap, int a, int b)
{
    int t = heap[a];
    heap[a] = heap[b];
    heap[b] = t;
}

static void heap_push(const struct live_strokes *live, int *heap, int *count, int slot)
{
    int i = (*count)++;
    heap[i] = slot;
    while (i > 0 && slot_onset(live, heap[(i - 1) / 2]) > slot_onset(live, heap[i])) {
        heap_swap(heap, i, (i - 1) / 2);
        i = (i - 1) / 2;
    }
}

static void sift_down(const struct live_strokes *live, int *heap, int count, int i)
{
    for (;;) {
        int smallest = i, left = 2 * i + 1, right = left + 1;
        if (left < count && slot_onset(live, heap[left]) < slot_onset(live, heap[smallest]))
            smallest = left;
        if (right < count && slot_onset(live, heap[right]) < slot_onset(live, heap[smallest]))
            smallest = right;
        if (smallest == i)
            return;
        heap_swap(heap, i, smallest);
        i = smallest;
    }
}

/* Takes the entry at place i out of the heap. */
static void heap_remove(const struct live_strokes *live, int *heap, int *count, int i)
{
    heap[i] = heap[--*count];
    if (i == *count)
        return;
    while (i > 0 && slot_onset(live, heap[(i - 1) / 2]) > slot_onset(live, heap[i])) {
        heap_swap(heap, i, (i - 1) / 2);
        i = (i - 1) / 2;
    }
    sift_down(live, heap, *count, i);
}

static int heap_pop(const struct live_strokes *live, int *heap, int *count)
{
    int top = heap[0];
    heap_remove(live, heap, count, 0);
    return top;
}

/* ---- slots ----------------------------------------------------------------- */

void tp_live_clear(struct engine *e)
{
    struct live_strokes *live = &e->live;
    live->free_count = LIVE_SLOTS;
    for (int i = 0; i < LIVE_SLOTS; i++) {
        live->slot[i].state = LIVE_FREE;
        live->free_list[i] = LIVE_SLOTS - 1 - i;
    }
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        live->waiting_count[h] = 0;
        e->hand_planned_until_s[h] = -INFINITY;
    }
    live->planned_count = live->done_head = live->done_count = 0;
}

/* The oldest done slot freed: its record can no longer take a rebound. */
static void free_oldest_done(struct live_strokes *live)
{
    int slot = live->done[live->done_head];
    live->done_head = (live->done_head + 1) % LIVE_SLOTS;
    live->done_count--;
    live->slot[slot].state = LIVE_FREE;
    live->free_list[live->free_count++] = slot;
}

static void mark_done(struct live_strokes *live, int slot)
{
    live->slot[slot].state = LIVE_DONE;
    live->done[(live->done_head + live->done_count) % LIVE_SLOTS] = slot;
    live->done_count++;
}

int tp_live_unresolved(const struct engine *e)
{
    const struct live_strokes *live = &e->live;
    return live->waiting_count[TP_LEFT] + live->waiting_count[TP_RIGHT] + live->planned_count;
}

static void push_unplayed(struct engine *e, const struct live_stroke *s, const char *why)
{
    struct tp_event event;
    memset(&event, 0, sizeof event);
    event.kind = TP_EVENT_HIT_UNPLAYED;
    event.impact.time_s = s->record.onset_s;
    event.impact.hand = s->record.stroke.hand;
    event.impact.note = -1;
    event.impact.hit = s->id;
    snprintf(event.message, sizeof event.message, "%s", why);
    tp_engine_push_event(e, &event);
}

/* ---- admission to the planner -------------------------------------------- */

static int plan_slot(struct engine *e, int slot, struct tp_error *err)
{
    struct live_stroke *s = &e->live.slot[slot];
    if (!tp_engine_simulates(e, s->record.stroke.hand))
        return 0;
    return tp_planner_add_stroke(e->planner, &s->record.stroke, err);
}

/* Puts the slot's stroke in the planner and in the heap of strokes
 * awaiting contact. A stroke that waited reaches the planner before the
 * hand's previous stroke blends towards it (see the header comment), so
 * the hand's present target stays as it was. */
static void admit(struct engine *e, int slot)
{
    struct live_strokes *live = &e->live;
    struct live_stroke *s = &live->slot[slot];
    enum tp_hand hand = s->record.stroke.hand;
    tp_planner_forget(e->planner, e->time_s - LIVE_KEEP_S);
    struct tp_error err;
    if (plan_slot(e, slot, &err) != 0) {
        push_unplayed(e, s, err.msg);
        mark_done(live, slot);
        return;
    }
    s->state = LIVE_PLANNED;
    heap_push(live, live->planned, &live->planned_count, slot);
    e->hand_planned_until_s[hand] = fmax(e->hand_planned_until_s[hand], s->record.onset_s);
}

/* Is the hand's first waiting stroke due for the planner? */
static int due(const struct engine *e, enum tp_hand hand)
{
    const struct live_strokes *live = &e->live;
    if (live->waiting_count[hand] == 0)
        return 0;
    double onset_s = slot_onset(live, live->waiting[hand][0]);
    return onset_s - LIVE_ADMIT_AHEAD_S <= e->time_s ||
           e->hand_planned_until_s[hand] < e->time_s;
}

int tp_live_add(struct engine *e, const struct stroke_record *record, int id,
                struct tp_error *err)
{
    struct live_strokes *live = &e->live;
    if (tp_live_unresolved(e) >= TP_LIVE_STROKES_MAX)
        return tp_error_set(err, "", 0, 0,
                            "hit: %d live strokes are already waiting or under way (the "
                            "most there may be): wait for them to play or clear them",
                            TP_LIVE_STROKES_MAX);
    if (live->free_count == 0)
        free_oldest_done(live);
    int slot = live->free_list[--live->free_count];
    struct live_stroke *s = &live->slot[slot];
    s->record = *record;
    s->id = id;
    s->state = LIVE_WAITING;
    s->cancelled = 0;
    enum tp_hand hand = record->stroke.hand;
    heap_push(live, live->waiting[hand], &live->waiting_count[hand], slot);
    while (due(e, hand))
        admit(e, heap_pop(live, live->waiting[hand], &live->waiting_count[hand]));
    return 0;
}

/* ---- once a step ------------------------------------------------------------ */

/* Strokes struck, or past their contact window unstruck, are done. */
static void settle_planned(struct engine *e)
{
    struct live_strokes *live = &e->live;
    for (int n = 0; n < LIVE_DONE_PER_STEP && live->planned_count > 0; n++) {
        int slot = live->planned[0];
        struct live_stroke *s = &live->slot[slot];
        if (!s->record.struck && e->time_s <= s->record.onset_s + NOTE_WINDOW_S)
            return;
        heap_pop(live, live->planned, &live->planned_count);
        if (!s->record.struck)
            push_unplayed(e, s, "the stroke did not reach the head");
        mark_done(live, slot);
    }
}

void tp_live_step(struct engine *e)
{
    struct live_strokes *live = &e->live;
    for (int h = 0; h < TP_HAND_COUNT; h++)
        while (due(e, (enum tp_hand)h))
            admit(e, heap_pop(live, live->waiting[h], &live->waiting_count[h]));
    settle_planned(e);
    while (live->done_count > 0 &&
           slot_onset(live, live->done[live->done_head]) + LIVE_KEEP_S < e->time_s)
        free_oldest_done(live);
}

void tp_live_note_strokes(struct engine *e)
{
    for (int h = 0; h < TP_HAND_COUNT; h++)
        e->hand_planned_until_s[h] = -INFINITY;
    for (int i = 0; i < e->stroke_count; i++) {
        double *until = &e->hand_planned_until_s[e->strokes[i].stroke.hand];
        *until = fmax(*until, e->strokes[i].onset_s);
    }
    for (int i = 0; i < e->live.planned_count; i++) {
        const struct stroke_record *r = &e->live.slot[e->live.planned[i]].record;
        double *until = &e->hand_planned_until_s[r->stroke.hand];
        *until = fmax(*until, r->onset_s);
    }
}

/* The strokes struck in the last LIVE_KEEP_S go back into the planner with
 * those to come, as admit leaves them there: the motion into the next
 * stroke (a roll's, say) blends from them as it did. */
int tp_live_replan(struct engine *e, struct tp_error *err)
{
    const struct live_strokes *live = &e->live;
    for (int i = 0; i < live->done_count; i++) {
        int slot = live->done[(live->done_head + i) % LIVE_SLOTS];
        const struct live_stroke *s = &live->slot[slot];
        if (!s->cancelled && s->record.struck && s->record.onset_s >= e->time_s - LIVE_KEEP_S &&
            plan_slot(e, slot, err) != 0)
            return -1;
    }
    for (int i = 0; i < live->planned_count; i++)
        if (plan_slot(e, live->planned[i], err) != 0)
            return -1;
    return 0;
}

int tp_live_cancel(struct engine *e)
{
    struct live_strokes *live = &e->live;
    int cancelled = tp_live_unresolved(e);
    if (cancelled == 0)
        return 0;
    for (int h = 0; h < TP_HAND_COUNT; h++)
        while (live->waiting_count[h] > 0) {
            int slot = heap_pop(live, live->waiting[h], &live->waiting_count[h]);
            live->slot[slot].cancelled = 1;
            mark_done(live, slot);
        }
    while (live->planned_count > 0) {
        int slot = heap_pop(live, live->planned, &live->planned_count);
        live->slot[slot].cancelled = 1;
        mark_done(live, slot);
    }
    return cancelled;
}

/* Takes slot out of the heap holding it, if one does (linear: not in the step). */
static int remove_from(struct live_strokes *live, int *heap, int *count, int slot)
{
    for (int i = 0; i < *count; i++)
        if (heap[i] == slot) {
            heap_remove(live, heap, count, i);
            return 1;
        }
    return 0;
}

int tp_live_cancel_id(struct engine *e, int id)
{
    struct live_strokes *live = &e->live;
    for (int slot = 0; slot < LIVE_SLOTS; slot++) {
        struct live_stroke *s = &live->slot[slot];
        if (s->id != id || (s->state != LIVE_WAITING && s->state != LIVE_PLANNED))
            continue;
        enum tp_hand hand = s->record.stroke.hand;
        if (!remove_from(live, live->waiting[hand], &live->waiting_count[hand], slot) &&
            !remove_from(live, live->planned, &live->planned_count, slot))
            return 0;
        s->cancelled = 1;
        mark_done(live, slot);
        return 1;
    }
    return 0;
}

/* ---- records for the contacts ------------------------------------------- */

struct stroke_record *tp_engine_record(struct engine *e, int ref)
{
    if (ref >= 0)
        return ref < e->stroke_count ? &e->strokes[ref] : NULL;
    int slot = -2 - ref;
    if (slot < 0 || slot >= LIVE_SLOTS)
        return NULL;
    struct live_stroke *s = &e->live.slot[slot];
    return s->state >= LIVE_PLANNED && !s->cancelled ? &s->record : NULL;
}

/* Keeps r in *before or *after when it is nearer t_s than what they hold. */
static void nearer(const struct stroke_record *r, double t_s,
                   const struct stroke_record **before, const struct stroke_record **after)
{
    if (r->onset_s <= t_s) {
        if (!*before || r->onset_s > (*before)->onset_s)
            *before = r;
    } else if (!*after || r->onset_s < (*after)->onset_s) {
        *after = r;
    }
}

void tp_live_neighbours(struct engine *e, enum tp_hand hand, double t_s,
                        const struct stroke_record **before, const struct stroke_record **after)
{
    *before = *after = NULL;
    /* the score's strokes are in time order: the first after t_s, and the
     * hand's strokes on either side of it */
    int lo = 0, hi = e->stroke_count;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (e->strokes[mid].onset_s <= t_s)
            lo = mid + 1;
        else
            hi = mid;
    }
    for (int i = lo - 1; i >= 0 && !*before; i--)
        if (e->strokes[i].stroke.hand == hand)
            *before = &e->strokes[i];
    for (int i = lo; i < e->stroke_count && !*after; i++)
        if (e->strokes[i].stroke.hand == hand)
            *after = &e->strokes[i];
    for (int i = 0; i < LIVE_SLOTS; i++) {
        const struct live_stroke *s = &e->live.slot[i];
        if (s->state != LIVE_FREE && !s->cancelled && s->record.stroke.hand == hand)
            nearer(&s->record, t_s, before, after);
    }
}

int tp_engine_record_count(const struct engine *e)
{
    return e->stroke_count + LIVE_SLOTS;
}

int tp_engine_record_ref(const struct engine *e, int index)
{
    return index < e->stroke_count ? index : -2 - (index - e->stroke_count);
}

int tp_engine_record_id(struct engine *e, int ref)
{
    return ref <= -2 ? e->live.slot[-2 - ref].id : -1;
}
