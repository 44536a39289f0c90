/* audio_partial.c — the pitch and level of notes in a sound file.
 *
 * In: a sound file (anything libsndfile reads), a channel (0-based, or -1
 * for the sum of all), and pairs ONSET_S EXPECTED_HZ.
 * Out: one line per pair: the frequency of the strongest partial within 3 %
 * of EXPECTED_HZ over the second from 50 ms after ONSET_S (tps_partial_hz,
 * the finder the sampler measures its recordings with), how far it is from
 * EXPECTED_HZ in cents, and the channel's peak over that second in dBFS
 * ("none" when no partial is there). Used by the Pd and integration tests
 * of the pitch heard and of the stereo placement.
 */
#include <math.h>
#include <sndfile.h>
#include <stdio.h>
#include <stdlib.h>

#include "sound_file.h"
#include "tps_partial.h"

/* The channel (or the sum of all, channel -1) from frame `from`, `count` frames. */
static float *channel_of(const float *data, const SF_INFO *info, int channel, long from,
                         long count)
{
    float *out = malloc(sizeof *out * (size_t)(count > 0 ? count : 1));
    for (long t = 0; out && t < count; t++) {
        double sum = 0.0;
        for (int c = 0; c < info->channels; c++)
            if (channel < 0 || c == channel)
                sum += data[(from + t) * info->channels + c];
        out[t] = (float)sum;
    }
    return out;
}

static void print_note(const float *data, const SF_INFO *info, int channel, double onset_s,
                       double expected_hz)
{
    long from = lrint((onset_s + 0.05) * info->samplerate);
    long count = info->samplerate;
    if (from < 0 || from >= info->frames) {
        printf("none\n");
        return;
    }
    if (from + count > info->frames)
        count = info->frames - from;
    float *x = channel_of(data, info, channel, from, count);
    double peak = 0.0;
    for (long t = 0; x && t < count; t++)
        peak = fmax(peak, fabs(x[t]));
    double hz = x ? tps_partial_hz(x, count, info->samplerate, expected_hz, 0.03) : -1.0;
    free(x);
    if (hz > 0.0)
        printf("%.3f %.2f %.2f\n", hz, 1200.0 * log2(hz / expected_hz),
               peak > 0.0 ? 20.0 * log10(peak) : -200.0);
    else
        printf("none\n");
}

int main(int argc, char **argv)
{
    if (argc < 5 || argc % 2 != 1) {
        fprintf(stderr, "usage: audio_partial FILE CHANNEL ONSET_S EXPECTED_HZ [ONSET_S "
                        "EXPECTED_HZ]...\n");
        return 2;
    }
    SF_INFO info;
    float *data = read_sound_file("audio_partial", argv[1], &info);
    if (!data)
        return 1;
    int channel = atoi(argv[2]);
    if (channel >= info.channels) {
        fprintf(stderr, "audio_partial: %s has %d channels\n", argv[1], info.channels);
        free(data);
        return 2;
    }
    for (int a = 3; a + 1 < argc; a += 2)
        print_note(data, &info, channel, atof(argv[a]), atof(argv[a + 1]));
    free(data);
    return 0;
}
