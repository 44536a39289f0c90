/* audio_peaks.c — the peak level of a sound file in windows of time.
 *
 * In: a sound file (anything libsndfile reads) and pairs FROM_S TO_S.
 * Out: one line per pair, the largest magnitude of the file's samples (all
 * channels) from FROM_S to TO_S, in dBFS (-200 for silence); then the
 * file's sample format ("float" or "pcm") on a last line.
 * Used by tests/integration/levels.sh for the renderer's absolute level.
 */
#include <math.h>
#include <sndfile.h>
#include <stdio.h>
#include <stdlib.h>

#include "sound_file.h"

int main(int argc, char **argv)
{
    if (argc < 4 || argc % 2 != 0) {
        fprintf(stderr, "usage: audio_peaks FILE FROM_S TO_S [FROM_S TO_S]...\n");
        return 2;
    }
    SF_INFO info;
    float *data = read_sound_file("audio_peaks", argv[1], &info);
    if (!data)
        return 1;
    for (int a = 2; a + 1 < argc; a += 2) {
        long from = lrint(atof(argv[a]) * info.samplerate);
        long to = lrint(atof(argv[a + 1]) * info.samplerate);
        double peak = 0.0;
        for (long t = from < 0 ? 0 : from; t < to && t < info.frames; t++)
            for (int c = 0; c < info.channels; c++)
                peak = fmax(peak, fabs(data[t * info.channels + c]));
        printf("%.3f\n", peak > 0.0 ? 20.0 * log10(peak) : -200.0);
    }
    printf("%s\n", (info.format & SF_FORMAT_SUBMASK) == SF_FORMAT_FLOAT ? "float" : "pcm");
    free(data);
    return 0;
}
