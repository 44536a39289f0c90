/* sound_file.h — a whole sound file read into memory, for the tools of the
 * synthesis tests (audio_peaks.c, audio_partial.c).
 *
 * In: a path libsndfile reads. Out: its frames, channels interleaved, as
 * floats at full scale 1, and its SF_INFO; NULL after a message on stderr
 * naming the tool and the file when it cannot be read whole. Header-only.
 */
#ifndef TESTS_SOUND_FILE_H
#define TESTS_SOUND_FILE_H

#include <sndfile.h>
#include <stdio.h>
#include <stdlib.h>

static inline float *read_sound_file(const char *tool, const char *path, SF_INFO *info)
{
    *info = (SF_INFO){0};
    SNDFILE *file = sf_open(path, SFM_READ, info);
    if (!file) {
        fprintf(stderr, "%s: %s: %s\n", tool, path, sf_strerror(NULL));
        return NULL;
    }
    size_t count = (size_t)info->frames * (size_t)info->channels;
    float *data = malloc(sizeof *data * (count ? count : 1));
    sf_command(file, SFC_SET_NORM_FLOAT, NULL, SF_TRUE);
    if (!data || sf_readf_float(file, data, info->frames) != info->frames) {
        fprintf(stderr, "%s: %s: short read\n", tool, path);
        free(data);
        data = NULL;
    }
    sf_close(file);
    return data;
}

#endif
