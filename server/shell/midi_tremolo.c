/* midi_tremolo.c — tp_tremolo_find: a run is TP_TREMOLO_MIN_NOTES or more
 * notes of one key, each at most TP_TREMOLO_MAX_GAP_S after the one before
 * (faster than one hand plays strokes: server/doc/score-format.md, "How
 * close one hand's notes may be").
 */
#include "midi_tremolo.h"

int tp_tremolo_find(const int *keys, const double *onsets_s, int count, struct tp_tremolo *runs)
{
    int found = 0;
    int first = 0;
    for (int i = 1; i <= count; i++) {
        int goes_on = i < count && keys[i] == keys[first] &&
                      onsets_s[i] - onsets_s[i - 1] <= TP_TREMOLO_MAX_GAP_S;
        if (goes_on)
            continue;
        if (i - first >= TP_TREMOLO_MIN_NOTES)
            runs[found++] = (struct tp_tremolo){first, i - first};
        first = i;
    }
    return found;
}
