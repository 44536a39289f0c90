/* tps_sampler.c — sample sets (loading, layer choice) and a polyphonic
 * player of strokes (see tps_sampler.h). Paper: section 4.1, sound replay.
 */
#include "tps_sampler.h"

#include <ctype.h>
#include <dirent.h>
#include <math.h>
#include <sndfile.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "tps_partial.h"

struct sample {
    struct tps_sample_info info;
    float *data;
};

struct tps_sample_set {
    int owners; /* the samplers (and others) that hold it */
    int count;
    double rate_hz;
    struct sample *samples;
    int middle_pitch;           /* of the distinct pitches named, -1 when none */
    int skipped;                /* sound-named files of a directory that did not load */
    struct tp_error first_skip; /* why the first of them did not */
};

struct voice {
    const float *data; /* NULL when the voice is free */
    long length;       /* of data, frames */
    double position;   /* in data, frames */
    double speed;      /* frames of data per output sample (1: as recorded) */
    float gain;
    long fade_left;        /* > 0: fading out (a stolen voice), samples left */
    float fade_step;       /* gain lost per sample while fading */
    unsigned long started; /* strike counter when it began, for stealing */
};

/* A stolen voice fades out over this long instead of stopping with a click. */
#define STEAL_FADE_S 0.003

/* A strike waiting for the next process call, with the pitch of its time. */
struct pending_strike {
    struct tps_strike hit;
    double pitch_hz;
};

struct tps_sampler {
    double rate_hz, pitch_hz;
    tps_sample_set *set;
    struct voice voices[TPS_SAMPLER_VOICES];
    struct voice fading[TPS_SAMPLER_VOICES]; /* stolen voices, fading out */
    unsigned long strikes;
    /* the last TPS_SAMPLER_VOICES strikes since the last process call, a
     * ring: pending_next is where the next one goes */
    struct pending_strike pending[TPS_SAMPLER_VOICES];
    int pending_count, pending_next;
};

/* ---- layers from file names ------------------------------------------- */

static int location_token(const char *token)
{
    if (!strcmp(token, "centre") || !strcmp(token, "center"))
        return TPS_LAYER_CENTRE;
    if (!strcmp(token, "one_third"))
        return TPS_LAYER_ONE_THIRD;
    if (!strcmp(token, "rim"))
        return TPS_LAYER_RIM;
    return TPS_LAYER_ANY;
}

/* "v100" -> 100 when the token is a letter then 1-3 digits, else -1. */
static int numbered_token(const char *token, char letter)
{
    size_t length = strlen(token);
    if (length < 2 || length > 4 || tolower((unsigned char)token[0]) != letter)
        return -1;
    for (size_t i = 1; i < length; i++)
        if (!isdigit((unsigned char)token[i]))
            return -1;
    return atoi(token + 1);
}

void tps_sample_name_layers(const char *file_name, struct tps_sample_info *out)
{
    memset(out, 0, sizeof *out);
    snprintf(out->name, sizeof out->name, "%s", file_name);
    out->velocity = 64;
    out->pitch = -1;
    out->location = TPS_LAYER_ANY;
    char stem[256];
    snprintf(stem, sizeof stem, "%s", file_name);
    char *dot = strrchr(stem, '.');
    if (dot)
        *dot = '\0';
    for (char *save = NULL, *token = strtok_r(stem, "-", &save); token;
         token = strtok_r(NULL, "-", &save)) {
        int velocity = numbered_token(token, 'v'), pitch = numbered_token(token, 'p');
        if (velocity >= 1 && velocity <= 127)
            out->velocity = velocity;
        else if (pitch >= 0 && pitch <= 127)
            out->pitch = pitch;
        else if (location_token(token) != TPS_LAYER_ANY)
            out->location = location_token(token);
    }
}

/* ---- loading ------------------------------------------------------------ */

/* Cubic Hermite (Catmull-Rom) interpolation of x at fractional index at. */
static float hermite(const float *x, long frames, double at)
{
    long i = (long)floor(at);
    double f = at - i;
    float p[4];
    for (int k = 0; k < 4; k++) {
        long j = i - 1 + k;
        p[k] = j < 0 || j >= frames ? 0.0f : x[j];
    }
    double c1 = 0.5 * (p[2] - p[0]);
    double c2 = p[0] - 2.5 * p[1] + 2.0 * p[2] - 0.5 * p[3];
    double c3 = 0.5 * (p[3] - p[0]) + 1.5 * (p[1] - p[2]);
    return (float)(((c3 * f + c2) * f + c1) * f + p[1]);
}

/* Mono data at rate_hz from `frames` mono frames at source_hz (in is freed). */
static float *resample(float *in, long frames, double source_hz, double rate_hz,
                       long *out_frames)
{
    if (source_hz == rate_hz) {
        *out_frames = frames;
        return in;
    }
    long count = (long)ceil(frames * rate_hz / source_hz);
    float *out = malloc(sizeof(float) * (size_t)(count > 0 ? count : 1));
    if (out)
        for (long t = 0; t < count; t++)
            out[t] = hermite(in, frames, t * source_hz / rate_hz);
    free(in);
    *out_frames = count;
    return out;
}

/* The peak of the samples in *peak; -1 with err set when a sample is not
 * finite or beyond TPS_SAMPLER_MAX_LEVEL (float files can hold anything), or
 * when all are below TPS_SAMPLER_MIN_PEAK (a silent file cannot be leveled). */
static int check_levels(const float *mono, long frames, const char *path, double *peak,
                        struct tp_error *err)
{
    *peak = 0.0;
    for (long t = 0; t < frames; t++) {
        if (!isfinite(mono[t]) || fabsf(mono[t]) > TPS_SAMPLER_MAX_LEVEL)
            return tp_error_set(err, path, 0, 0,
                                "sample %ld is %g: expected finite samples within +-%g", t,
                                mono[t], TPS_SAMPLER_MAX_LEVEL);
        *peak = fmax(*peak, fabsf(mono[t]));
    }
    if (*peak < TPS_SAMPLER_MIN_PEAK)
        return tp_error_set(err, path, 0, 0, "silent (peak %g): expected a stroke above %g",
                            *peak, TPS_SAMPLER_MIN_PEAK);
    return 0;
}

/* The (1,1) partial of a stroke named as MIDI note `note`: the strongest
 * partial within TPS_SAMPLER_PITCH_BAND of the note's frequency over the
 * measured stretch, or the note's frequency when there is none (or the file
 * is too short to tell); 0 for a file named with no pitch. */
static double measured_pitch_hz(const float *data, long frames, double rate_hz, int note)
{
    if (note < 0)
        return 0.0;
    double nominal_hz = tps_midi_note_hz(note);
    long from = lrint(TPS_SAMPLER_PITCH_FROM_S * rate_hz);
    long length = lrint(TPS_SAMPLER_PITCH_LENGTH_S * rate_hz);
    if (from + length > frames)
        length = frames - from;
    double found = length > 0 ? tps_partial_hz(data + from, length, rate_hz, nominal_hz,
                                               TPS_SAMPLER_PITCH_BAND)
                              : -1.0;
    return found > 0.0 ? found : nominal_hz;
}

static float *read_mono(SNDFILE *file, const SF_INFO *info)
{
    float *frames = malloc(sizeof(float) * (size_t)info->frames * (size_t)info->channels);
    float *mono = malloc(sizeof(float) * (size_t)(info->frames > 0 ? info->frames : 1));
    if (!frames || !mono || sf_readf_float(file, frames, info->frames) != info->frames) {
        free(frames);
        free(mono);
        return NULL;
    }
    for (sf_count_t t = 0; t < info->frames; t++) {
        double sum = 0.0;
        for (int c = 0; c < info->channels; c++)
            sum += frames[t * info->channels + c];
        mono[t] = (float)(sum / info->channels);
    }
    free(frames);
    return mono;
}

static int load_sample(const char *path, const char *name, double rate_hz, struct sample *out,
                       struct tp_error *err)
{
    struct stat status;
    if (stat(path, &status) != 0 || !S_ISREG(status.st_mode))
        return tp_error_set(err, path, 0, 0, "expected a regular sound file");
    SF_INFO info;
    memset(&info, 0, sizeof info);
    SNDFILE *file = sf_open(path, SFM_READ, &info);
    if (!file)
        return tp_error_set(err, path, 0, 0, "cannot read as a sound file: %s",
                            sf_strerror(NULL));
    if (info.frames < 1 || info.channels < 1 || info.samplerate < 1 ||
        info.frames > TPS_SAMPLER_MAX_SECONDS * info.samplerate) {
        sf_close(file);
        return tp_error_set(err, path, 0, 0, "expected 1 frame to %g s of audio",
                            TPS_SAMPLER_MAX_SECONDS);
    }
    float *mono = read_mono(file, &info);
    sf_close(file);
    double peak = 0.0;
    if (mono && check_levels(mono, info.frames, path, &peak, err) != 0) {
        free(mono);
        return -1;
    }
    long frames = 0;
    out->data = mono ? resample(mono, info.frames, info.samplerate, rate_hz, &frames) : NULL;
    if (!out->data)
        return tp_error_set(err, path, 0, 0, "out of memory or short read");
    tps_sample_name_layers(name, &out->info);
    out->info.frames = frames;
    out->info.peak = peak;
    return 0;
}

static int has_sound_extension(const char *name)
{
    static const char *extensions[] = {".wav", ".flac", ".ogg", ".oga", ".aif", ".aiff"};
    const char *dot = strrchr(name, '.');
    for (size_t i = 0; dot && i < sizeof extensions / sizeof *extensions; i++)
        if (strcasecmp(dot, extensions[i]) == 0)
            return 1;
    return 0;
}

static int compare_names(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* The sound files' names in directory path, sorted; returns how many. */
static int list_sound_files(const char *path, char **names, int capacity)
{
    DIR *dir = opendir(path);
    int count = 0;
    for (struct dirent *entry; dir && count < capacity && (entry = readdir(dir));)
        if (entry->d_name[0] != '.' && has_sound_extension(entry->d_name))
            if ((names[count] = strdup(entry->d_name)))
                count++;
    if (dir)
        closedir(dir);
    qsort(names, (size_t)count, sizeof *names, compare_names);
    return count;
}

static tps_sample_set *new_set(int capacity, double rate_hz)
{
    tps_sample_set *set = calloc(1, sizeof *set);
    if (set && !(set->samples = calloc((size_t)capacity, sizeof *set->samples))) {
        free(set);
        return NULL;
    }
    if (set) {
        set->rate_hz = rate_hz;
        set->owners = 1;
    }
    return set;
}

static tps_sample_set *load_directory(const char *path, double rate_hz, struct tp_error *err)
{
    char **names = calloc(TPS_SAMPLER_MAX_FILES, sizeof *names);
    int count = names ? list_sound_files(path, names, TPS_SAMPLER_MAX_FILES) : 0;
    tps_sample_set *set = count > 0 ? new_set(count, rate_hz) : NULL;
    struct tp_error first;
    int failures = 0;
    if (count > 0 && !set)
        tp_error_set(&first, path, 0, 0, "out of memory for %d samples", count);
    else
        tp_error_set(&first, path, 0, 0,
                     "no sound files (.wav .flac .ogg .aif) in the directory");
    for (int i = 0; i < count; i++) {
        char file[4096];
        snprintf(file, sizeof file, "%s/%s", path, names[i]);
        struct tp_error why;
        if (set && load_sample(file, names[i], rate_hz, &set->samples[set->count], &why) == 0)
            set->count++;
        else if (set && failures++ == 0)
            first = why;
        free(names[i]);
    }
    free(names);
    if (set && set->count > 0) {
        set->skipped = failures;
        set->first_skip = first;
        return set;
    }
    tps_sample_set_destroy(set);
    if (err)
        *err = first;
    return NULL;
}

static tps_sample_set *load_path(const char *path, double rate_hz, struct tp_error *err)
{
    struct stat info;
    rate_hz = tps_rate_clamp(rate_hz, NULL);
    if (!path || stat(path, &info) != 0) {
        tp_error_set(err, path ? path : "", 0, 0, "no such file or directory");
        return NULL;
    }
    if (S_ISDIR(info.st_mode))
        return load_directory(path, rate_hz, err);
    if (!S_ISREG(info.st_mode)) {
        tp_error_set(err, path, 0, 0, "expected a directory of samples or a sound file");
        return NULL;
    }
    tps_sample_set *set = new_set(1, rate_hz);
    const char *slash = strrchr(path, '/');
    if (!set || load_sample(path, slash ? slash + 1 : path, rate_hz, &set->samples[0], err)) {
        tps_sample_set_destroy(set);
        return NULL;
    }
    set->count = 1;
    return set;
}

tps_sample_set *tps_sample_set_share(tps_sample_set *set)
{
    if (set)
        set->owners++;
    return set;
}

int tps_sample_set_owners(const tps_sample_set *set)
{
    return set ? set->owners : 0;
}

void tps_sample_set_destroy(tps_sample_set *set)
{
    if (!set || --set->owners > 0)
        return;
    for (int i = 0; i < set->count; i++)
        free(set->samples[i].data);
    free(set->samples);
    free(set);
}

int tps_sample_set_count(const tps_sample_set *set)
{
    return set ? set->count : 0;
}

int tps_sample_set_skipped(const tps_sample_set *set, struct tp_error *first)
{
    if (!set)
        return 0;
    if (first && set->skipped > 0)
        *first = set->first_skip;
    return set->skipped;
}

int tps_sample_set_info(const tps_sample_set *set, int index, struct tps_sample_info *out)
{
    if (!set || index < 0 || index >= set->count)
        return -1;
    *out = set->samples[index].info;
    return 0;
}

/* ---- layer choice -------------------------------------------------------- */

static int compare_ints(const void *a, const void *b)
{
    return *(const int *)a - *(const int *)b;
}

/* The middle of the set's distinct pitches, -1 when none is named. */
static int middle_pitch(const tps_sample_set *set)
{
    int pitches[TPS_SAMPLER_MAX_FILES], distinct = 0;
    for (int i = 0; i < set->count; i++)
        if (set->samples[i].info.pitch >= 0)
            pitches[distinct++] = set->samples[i].info.pitch;
    if (distinct == 0)
        return -1;
    qsort(pitches, (size_t)distinct, sizeof *pitches, compare_ints);
    int unique = 1;
    for (int i = 1; i < distinct; i++)
        if (pitches[i] != pitches[unique - 1])
            pitches[unique++] = pitches[i];
    return pitches[unique / 2];
}

/* The pitch of each note: the measured pitch of its loudest recording (the
 * best heard above the noise), given to every file of the note, so that a
 * strike chooses between notes, and between the velocity layers of a note
 * (one tuning, recorded at several dynamics) by velocity. */
static void note_pitches(tps_sample_set *set)
{
    for (int i = 0; i < set->count; i++) {
        struct tps_sample_info *info = &set->samples[i].info;
        if (info->pitch < 0 || info->pitch_hz > 0.0)
            continue; /* no note, or measured with its note */
        int loudest = i;
        for (int j = i; j < set->count; j++)
            if (set->samples[j].info.pitch == info->pitch &&
                set->samples[j].info.peak > set->samples[loudest].info.peak)
                loudest = j;
        const struct sample *measured = &set->samples[loudest];
        double hz =
            measured_pitch_hz(measured->data, measured->info.frames, set->rate_hz, info->pitch);
        for (int j = i; j < set->count; j++)
            if (set->samples[j].info.pitch == info->pitch)
                set->samples[j].info.pitch_hz = hz;
    }
}

tps_sample_set *tps_sample_set_load(const char *path, double rate_hz, struct tp_error *err)
{
    tps_sample_set *set = load_path(path, rate_hz, err);
    if (set) {
        set->middle_pitch = middle_pitch(set);
        note_pitches(set);
    }
    return set;
}

static int location_of_strike(double r)
{
    if (r < 1.0 / 3.0)
        return TPS_LAYER_CENTRE;
    return r < 0.8 ? TPS_LAYER_ONE_THIRD : TPS_LAYER_RIM;
}

/* How far a sample's pitch is from the one asked for, semitones: from its
 * measured pitch for a pitch in Hz, from its named note for the middle one
 * (pitch_hz <= 0); 0 when either is unknown. */
static double semitones_off(const tps_sample_set *set, const struct sample *sample,
                            double pitch_hz)
{
    if (sample->info.pitch < 0)
        return 0.0;
    if (pitch_hz > 0.0)
        return fabs(12.0 * log2(pitch_hz / sample->info.pitch_hz));
    return set->middle_pitch < 0 ? 0.0 : abs(sample->info.pitch - set->middle_pitch);
}

int tps_sample_set_choose(const tps_sample_set *set, const struct tps_strike *strike,
                          double pitch_hz)
{
    if (!set || set->count == 0)
        return -1;
    struct tps_strike hit;
    tps_strike_sanitise(strike, &hit);
    if (!isfinite(pitch_hz))
        pitch_hz = -1.0;
    int want_location = location_of_strike(hit.r);
    double want_velocity = tps_clamp(127.0 * hit.velocity_mps / 10.0, 1.0, 127.0, 64.0, NULL);
    int best = 0;
    double best_cost = INFINITY;
    for (int i = 0; i < set->count; i++) {
        const struct tps_sample_info *info = &set->samples[i].info;
        double pitch_off = semitones_off(set, &set->samples[i], pitch_hz);
        double location_off =
            info->location == TPS_LAYER_ANY ? 0 : abs(info->location - want_location);
        double velocity_off = fabs(info->velocity - want_velocity);
        /* lexicographic: pitch, then location, then velocity (< 128 apart) */
        double cost = pitch_off * 1e6 + location_off * 1e3 + velocity_off;
        if (cost < best_cost) {
            best_cost = cost;
            best = i;
        }
    }
    return best;
}

double tps_sample_set_speed(const tps_sample_set *set, int index, double pitch_hz)
{
    if (!set || index < 0 || index >= set->count || !(pitch_hz > 0.0) || !isfinite(pitch_hz))
        return 1.0;
    double recorded_hz = set->samples[index].info.pitch_hz;
    return recorded_hz > 0.0 ? pitch_hz / recorded_hz : 1.0;
}

double tps_sample_gain(const struct tps_sample_info *info, const struct tps_strike *strike)
{
    double layer_mps = TPS_SAMPLER_LAYER_MPS * info->velocity;
    double layer_n = layer_mps * TPS_REFERENCE_FORCE_N / TPS_REFERENCE_VELOCITY_MPS;
    if (!(info->peak > 0.0) || tps_stroke_strength(layer_mps, layer_n) == 0.0)
        return 0.0;
    double leveling = tps_stroke_peak(layer_mps, layer_n) / info->peak;
    return leveling * tps_stroke_peak(strike->velocity_mps, strike->force_n) /
           tps_stroke_peak(layer_mps, layer_n);
}

/* ---- the player ------------------------------------------------------------ */

tps_sampler *tps_sampler_create(double sample_rate_hz)
{
    tps_sampler *sampler = calloc(1, sizeof *sampler);
    if (!sampler)
        return NULL;
    sampler->rate_hz = tps_rate_clamp(sample_rate_hz, NULL);
    sampler->pitch_hz = -1.0;
    return sampler;
}

void tps_sampler_destroy(tps_sampler *sampler)
{
    if (!sampler)
        return;
    tps_sample_set_destroy(sampler->set);
    free(sampler);
}

void tps_sampler_clear(tps_sampler *sampler)
{
    memset(sampler->voices, 0, sizeof sampler->voices);
    memset(sampler->fading, 0, sizeof sampler->fading);
    sampler->pending_count = 0;
}

void tps_sampler_use_set(tps_sampler *sampler, tps_sample_set *set)
{
    tps_sampler_clear(sampler);
    tps_sample_set_destroy(sampler->set);
    sampler->set = set;
}

const tps_sample_set *tps_sampler_set(const tps_sampler *sampler)
{
    return sampler->set;
}

int tps_sampler_set_pitch(tps_sampler *sampler, double pitch_hz, struct tp_error *err)
{
    if (pitch_hz <= 0.0 && isfinite(pitch_hz)) {
        sampler->pitch_hz = -1.0; /* the set's middle pitch as recorded */
        return 0;
    }
    int clamped = 0;
    sampler->pitch_hz = tps_clamp(pitch_hz, TPS_MIN_PITCH_HZ, TPS_MAX_PITCH_HZ, -1.0, &clamped);
    if (!clamped)
        return 0;
    return tp_error_set(err, "", 0, 0,
                        "pitch %g Hz: expected %g..%g Hz (0: the set's middle pitch as "
                        "recorded), using %g",
                        pitch_hz, TPS_MIN_PITCH_HZ, TPS_MAX_PITCH_HZ, sampler->pitch_hz);
}

/* The oldest voice moves to a fading slot (the one nearest its end when
 * all fade) and fades out over STEAL_FADE_S. */
static void fade_out(tps_sampler *sampler, const struct voice *stolen)
{
    struct voice *slot = &sampler->fading[0];
    for (int i = 0; i < TPS_SAMPLER_VOICES && slot->data; i++)
        if (!sampler->fading[i].data || sampler->fading[i].fade_left < slot->fade_left)
            slot = &sampler->fading[i];
    *slot = *stolen;
    slot->fade_left = (long)(STEAL_FADE_S * sampler->rate_hz) + 1;
    slot->fade_step = slot->gain / slot->fade_left;
}

static struct voice *free_or_oldest_voice(tps_sampler *sampler)
{
    struct voice *oldest = &sampler->voices[0];
    for (int i = 0; i < TPS_SAMPLER_VOICES; i++) {
        struct voice *v = &sampler->voices[i];
        if (!v->data)
            return v;
        if (v->started < oldest->started)
            oldest = v;
    }
    fade_out(sampler, oldest);
    return oldest;
}

void tps_sampler_strike(tps_sampler *sampler, const struct tps_strike *strike)
{
    if (!sampler->set)
        return;
    struct pending_strike *slot = &sampler->pending[sampler->pending_next];
    slot->hit = *strike; /* sanitised when it starts: most of a flood never does */
    slot->pitch_hz = sampler->pitch_hz;
    sampler->pending_next = (sampler->pending_next + 1) % TPS_SAMPLER_VOICES;
    if (sampler->pending_count < TPS_SAMPLER_VOICES)
        sampler->pending_count++;
}

/* Starts the stroke of a pending strike on a voice. */
static void start_voice(tps_sampler *sampler, const struct pending_strike *pending)
{
    int index = tps_sample_set_choose(sampler->set, &pending->hit, pending->pitch_hz);
    if (index < 0)
        return;
    struct tps_strike hit;
    tps_strike_sanitise(&pending->hit, &hit);
    struct voice *v = free_or_oldest_voice(sampler);
    v->data = sampler->set->samples[index].data;
    v->length = sampler->set->samples[index].info.frames;
    v->position = 0.0;
    v->speed = tps_sample_set_speed(sampler->set, index, pending->pitch_hz);
    v->gain = (float)tps_sample_gain(&sampler->set->samples[index].info, &hit);
    v->fade_left = 0;
    v->fade_step = 0.0f;
    v->started = ++sampler->strikes;
}

/* Output samples a voice has left before its data ends. */
static long samples_left(const struct voice *v)
{
    return (long)ceil((v->length - v->position) / v->speed);
}

/* Adds `count` samples of a voice at its speed into out (resampled by cubic
 * Hermite, or read as they are at speed 1), fading when it fades. */
static void add_voice(struct voice *v, float *out, int count, int fading)
{
    if (v->speed == 1.0) {
        const float *data = v->data + (long)v->position;
        if (fading)
            for (int t = 0; t < count; t++, v->gain -= v->fade_step)
                out[t] += v->gain * data[t];
        else
            for (int t = 0; t < count; t++)
                out[t] += v->gain * data[t];
        v->position += count;
        return;
    }
    for (int t = 0; t < count; t++) {
        out[t] += v->gain * hermite(v->data, v->length, v->position);
        v->position += v->speed;
        if (fading)
            v->gain -= v->fade_step;
    }
}

/* Adds a voice's next samples into out; frees it at its end (or its fade's). */
static void mix_voice(struct voice *v, float *out, int frames)
{
    int fading = v->fade_left > 0;
    long left = samples_left(v);
    if (fading && v->fade_left < left)
        left = v->fade_left;
    int count = left < frames ? (int)left : frames;
    add_voice(v, out, count, fading);
    if (fading)
        v->fade_left -= count;
    if (v->position >= v->length || (fading && v->fade_left <= 0))
        v->data = NULL;
}

void tps_sampler_process(tps_sampler *sampler, float *out, int frames)
{
    int first = sampler->pending_next - sampler->pending_count + TPS_SAMPLER_VOICES;
    for (int i = 0; i < sampler->pending_count; i++)
        start_voice(sampler, &sampler->pending[(first + i) % TPS_SAMPLER_VOICES]);
    sampler->pending_count = 0;
    memset(out, 0, sizeof(float) * (size_t)(frames > 0 ? frames : 0));
    for (int i = 0; i < TPS_SAMPLER_VOICES; i++) {
        if (sampler->voices[i].data)
            mix_voice(&sampler->voices[i], out, frames);
        if (sampler->fading[i].data)
            mix_voice(&sampler->fading[i], out, frames);
    }
}

double tps_sampler_pitch(const tps_sampler *sampler)
{
    return sampler->pitch_hz;
}

double tps_sampler_rate(const tps_sampler *sampler)
{
    return sampler->rate_hz;
}
