/* tps_render.c — impacts to a 48 kHz audio file through one of the sound
 * feedbacks, a voice per drum (see tps_render.h). Paper: sections 3.3 and 4.1.
 */
#include "tps_render.h"

#include <math.h>
#include <sndfile.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "tps_sampler.h"
#include "tps_signal.h"

/* One sound feedback behind a common strike / process interface; tune sizes
 * and tunes it as the drum of an event (its radius and pitch, or the
 * options' where the event gives none). */
struct feedback {
    void *unit;
    void (*strike)(void *unit, const struct tps_strike *strike);
    void (*process)(void *unit, float *out, int frames);
    void (*clear)(void *unit);
    int (*tune)(void *unit, const struct tps_render_options *o,
                const struct tps_render_event *e, struct tp_error *err);
    void (*destroy)(void *unit);
};

static void membrane_strike(void *u, const struct tps_strike *s)
{
    tps_membrane_strike(u, s);
}
static void membrane_process(void *u, float *o, int n)
{
    tps_membrane_process(u, o, n);
}
static void membrane_clear(void *u)
{
    tps_membrane_clear(u);
}
static int membrane_tune(void *u, const struct tps_render_options *o,
                         const struct tps_render_event *e, struct tp_error *err)
{
    if (tps_membrane_set_radius(u, e->radius_m > 0.0 ? e->radius_m : o->radius_m, err) != 0)
        return -1;
    return e->pitch_hz > 0.0 ? tps_membrane_set_pitch(u, e->pitch_hz, err)
                             : tps_membrane_set_tension(u, o->tension_npm, err);
}
static void membrane_destroy(void *u)
{
    tps_membrane_destroy(u);
}
static void signal_strike(void *u, const struct tps_strike *s)
{
    tps_signal_strike(u, s);
}
static void signal_process(void *u, float *o, int n)
{
    tps_signal_process(u, o, n);
}
static void signal_clear(void *u)
{
    tps_signal_clear(u);
}
static int signal_tune(void *u, const struct tps_render_options *o,
                       const struct tps_render_event *e, struct tp_error *err)
{
    return tps_signal_set_pitch(u, e->pitch_hz > 0.0 ? e->pitch_hz : o->pitch_hz, err);
}
static void signal_destroy(void *u)
{
    tps_signal_destroy(u);
}
static void sampler_strike(void *u, const struct tps_strike *s)
{
    tps_sampler_strike(u, s);
}
static void sampler_process(void *u, float *o, int n)
{
    tps_sampler_process(u, o, n);
}
static void sampler_clear(void *u)
{
    tps_sampler_clear(u);
}
static int sampler_tune(void *u, const struct tps_render_options *o,
                        const struct tps_render_event *e, struct tp_error *err)
{
    return tps_sampler_set_pitch(u, e->pitch_hz > 0.0 ? e->pitch_hz : o->sample_pitch_hz, err);
}
static void sampler_destroy(void *u)
{
    tps_sampler_destroy(u);
}

void tps_render_options_default(struct tps_render_options *options)
{
    memset(options, 0, sizeof *options);
    options->sound = TPS_SOUND_MODAL;
    options->tail_s = 3.0;
    options->model = TPS_MEMBRANE_TIMPANI;
    options->radius_m = TPS_MEMBRANE_DEFAULT_RADIUS_M;
    options->tension_npm = TPS_MEMBRANE_DEFAULT_TENSION_NPM;
    options->density_kgpm2 = TPS_MEMBRANE_DEFAULT_DENSITY_KGPM2;
    options->resonance_s = TPS_MEMBRANE_DEFAULT_RESONANCE_S;
    options->modes = TPS_MEMBRANE_DEFAULT_MODES;
    options->pitch_hz = TPS_SIGNAL_DEFAULT_PITCH_HZ;
    options->decay_s = TPS_SIGNAL_DEFAULT_DECAY_S;
    options->brightness = TPS_SIGNAL_DEFAULT_BRIGHTNESS;
    options->sample_pitch_hz = -1.0;
    options->gain_db = 0.0;
    options->format = TPS_AUDIO_PCM24;
    options->channels = TPS_CHANNELS_AUTO;
    options->listener_m = TPS_RENDER_LISTENER_M;
}

void tps_render_pan(double x_m, double y_m, double listener_m, double *left, double *right)
{
    (void)x_m; /* a set's depth is small beside the listener's distance */
    double distance_m =
        listener_m > 0.0 && isfinite(listener_m) ? listener_m : TPS_RENDER_LISTENER_M;
    double towards_right_rad = atan2(isfinite(y_m) ? -y_m : 0.0, distance_m);
    double pan = tps_clamp(towards_right_rad / (TPS_RENDER_SPEAKER_DEG * M_PI / 180.0), -1.0,
                           1.0, 0.0, NULL);
    *left = cos(M_PI / 4.0 * (1.0 + pan));
    *right = sin(M_PI / 4.0 * (1.0 + pan));
}

/* The index of name among count names, or -1. */
static int name_index(const char *const *names, int count, const char *name)
{
    for (int i = 0; name && i < count; i++)
        if (strcmp(name, names[i]) == 0)
            return i;
    return -1;
}

int tps_sound_from_name(const char *name, enum tps_sound *sound)
{
    static const char *const names[] = {"modal", "signal", "sample"};
    int i = name_index(names, 3, name);
    if (i < 0)
        return -1;
    *sound = (enum tps_sound)i;
    return 0;
}

int tps_audio_format_from_name(const char *name, enum tps_audio_format *format)
{
    static const char *const names[] = {"pcm24", "pcm16", "float"};
    int i = name_index(names, 3, name);
    if (i < 0)
        return -1;
    *format = (enum tps_audio_format)i;
    return 0;
}

static int open_membrane(const struct tps_render_options *o, struct feedback *fb,
                         struct tp_error *err)
{
    tps_membrane *mb = tps_membrane_create(TPS_RENDER_RATE_HZ);
    *fb = (struct feedback){
        mb, membrane_strike, membrane_process, membrane_clear, membrane_tune, membrane_destroy};
    if (!mb)
        return tp_error_set(err, "", 0, 0, "out of memory for the membrane");
    return tps_membrane_set_model(mb, o->model, err) ||
                   tps_membrane_set_radius(mb, o->radius_m, err) ||
                   tps_membrane_set_tension(mb, o->tension_npm, err) ||
                   tps_membrane_set_density(mb, o->density_kgpm2, err) ||
                   tps_membrane_set_resonance(mb, o->resonance_s, err) ||
                   tps_membrane_set_modes(mb, o->modes, err)
               ? -1
               : 0;
}

static int open_signal(const struct tps_render_options *o, struct feedback *fb,
                       struct tp_error *err)
{
    tps_signal *drum = tps_signal_create(TPS_RENDER_RATE_HZ);
    *fb = (struct feedback){drum,         signal_strike, signal_process,
                            signal_clear, signal_tune,   signal_destroy};
    if (!drum)
        return tp_error_set(err, "", 0, 0, "out of memory for the drum");
    return tps_signal_set_pitch(drum, o->pitch_hz, err) ||
                   tps_signal_set_decay(drum, o->decay_s, err) ||
                   tps_signal_set_brightness(drum, o->brightness, err)
               ? -1
               : 0;
}

static int open_sampler(const struct tps_render_options *o, struct feedback *fb,
                        struct tp_error *err)
{
    tps_sampler *sampler = tps_sampler_create(TPS_RENDER_RATE_HZ);
    *fb = (struct feedback){sampler,       sampler_strike, sampler_process,
                            sampler_clear, sampler_tune,   sampler_destroy};
    if (!sampler)
        return tp_error_set(err, "", 0, 0, "out of memory for the sampler");
    if (!o->samples_path[0])
        return tp_error_set(err, "", 0, 0, "the sample feedback needs a sample set path");
    tps_sample_set *set = tps_sample_set_load(o->samples_path, TPS_RENDER_RATE_HZ, err);
    if (!set)
        return -1;
    tps_sampler_use_set(sampler, set);
    return tps_sampler_set_pitch(sampler, o->sample_pitch_hz, err);
}

static int open_feedback(const struct tps_render_options *o, struct feedback *fb,
                         struct tp_error *err)
{
    switch (o->sound) {
    case TPS_SOUND_MODAL: return open_membrane(o, fb, err);
    case TPS_SOUND_SIGNAL: return open_signal(o, fb, err);
    case TPS_SOUND_SAMPLE: return open_sampler(o, fb, err);
    }
    *fb = (struct feedback){0};
    return tp_error_set(err, "", 0, 0, "unknown sound %d: expected modal, signal or sample",
                        (int)o->sound);
}

static int compare_events(const void *a, const void *b)
{
    const struct tps_render_event *const *p = a, *const *q = b;
    if ((*p)->time_s != (*q)->time_s)
        return (*p)->time_s < (*q)->time_s ? -1 : 1;
    return *p < *q ? -1 : *p > *q; /* stable: keep the given order */
}

/* 0 when the event's drum is one a render can play (its index, tuning and
 * size), else -1 with err naming the event and what was expected. */
static int check_drum(const struct tps_render_event *e, size_t i, struct tp_error *err)
{
    if (e->drum < 0 || e->drum > TPS_RENDER_MAX_DRUM)
        return tp_error_set(err, "", 0, 0, "event %zu: drum %d, expected 0..%d", i, e->drum,
                            TPS_RENDER_MAX_DRUM);
    if (!isfinite(e->pitch_hz) || (e->pitch_hz > 0.0 && (e->pitch_hz < TPS_MIN_PITCH_HZ ||
                                                         e->pitch_hz > TPS_MAX_PITCH_HZ)))
        return tp_error_set(err, "", 0, 0,
                            "event %zu: pitch %g Hz, expected %g..%g (0: the "
                            "sound's own)",
                            i, e->pitch_hz, TPS_MIN_PITCH_HZ, TPS_MAX_PITCH_HZ);
    if (!isfinite(e->radius_m) ||
        (e->radius_m > 0.0 && (e->radius_m < 0.01 || e->radius_m > 5.0)))
        return tp_error_set(err, "", 0, 0,
                            "event %zu: head radius %g m, expected 0.01..5 (0: "
                            "the sound's own)",
                            i, e->radius_m);
    return 0;
}

/* The events in time order (pointers into events), or NULL with err set. */
static const struct tps_render_event **sorted_events(const struct tps_render_event *events,
                                                     size_t count, struct tp_error *err)
{
    const struct tps_render_event **order = malloc(sizeof *order * (count ? count : 1));
    if (!order) {
        tp_error_set(err, "", 0, 0, "out of memory for %zu events", count);
        return NULL;
    }
    for (size_t i = 0; i < count; i++) {
        double t = events[i].time_s;
        if (!isfinite(t) || t < 0 || t > TPS_RENDER_MAX_SECONDS) {
            free(order);
            tp_error_set(err, "", 0, 0, "event %zu: time %g s, expected 0..%g", i, t,
                         TPS_RENDER_MAX_SECONDS);
            return NULL;
        }
        if (check_drum(&events[i], i, err) != 0) {
            free(order);
            return NULL;
        }
        order[i] = &events[i];
    }
    qsort(order, count, sizeof *order, compare_events);
    return order;
}

/* ---- a voice per drum --------------------------------------------------- */

#define CHUNK_FRAMES 4096

/* One drum's feedback, how it is tuned now and where it plays from. */
struct voice {
    int drum;
    struct feedback fb;
    double radius_m, pitch_hz; /* of the event it was last tuned for (0: the options') */
    float left, right;         /* its gains in stereo */
};

/* Every drum's voice, the channels, and a buffer for one voice's chunk. */
struct mix {
    struct voice voices[TPS_RENDER_MAX_DRUM + 1];
    int count, channels;
    float scratch[CHUNK_FRAMES];
};

static struct voice *voice_of(struct mix *mix, int drum)
{
    for (int v = 0; v < mix->count; v++)
        if (mix->voices[v].drum == drum)
            return &mix->voices[v];
    return NULL;
}

static void close_voices(struct mix *mix)
{
    for (int v = 0; v < mix->count; v++)
        if (mix->voices[v].fb.destroy)
            mix->voices[v].fb.destroy(mix->voices[v].fb.unit);
    mix->count = 0;
}

/* A voice for every drum of the events (in time order), in the order of the
 * drums' indices, each placed by its first event; the channels. */
static int open_voices(const struct tps_render_event **order, size_t count,
                       const struct tps_render_options *o, struct mix *mix,
                       struct tp_error *err)
{
    const struct tps_render_event *first[TPS_RENDER_MAX_DRUM + 1] = {0};
    int drums = 0;
    for (size_t i = count; i-- > 0;) {
        drums += first[order[i]->drum] == NULL;
        first[order[i]->drum] = order[i];
    }
    mix->channels = o->channels == TPS_CHANNELS_STEREO              ? 2
                    : o->channels == TPS_CHANNELS_AUTO && drums > 1 ? 2
                                                                    : 1;
    mix->count = 0;
    for (int drum = 0; drum <= TPS_RENDER_MAX_DRUM; drum++) {
        if (!first[drum] && !(drum == 0 && drums == 0))
            continue;
        struct voice *v = &mix->voices[mix->count++];
        *v = (struct voice){.drum = drum, .left = 1.0f, .right = 1.0f};
        if (open_feedback(o, &v->fb, err) != 0)
            return -1;
        double left = 1.0, right = 1.0;
        if (mix->channels == 2 && first[drum])
            tps_render_pan(first[drum]->x_m, first[drum]->y_m, o->listener_m, &left, &right);
        v->left = (float)left;
        v->right = (float)right;
    }
    return 0;
}

/* The voice tuned as the event's drum, when the event asks for another
 * tuning than the one it has. */
static int tune_voice(struct voice *v, const struct tps_render_options *o,
                      const struct tps_render_event *e, struct tp_error *err)
{
    double radius_m = e->radius_m > 0.0 ? e->radius_m : 0.0;
    double pitch_hz = e->pitch_hz > 0.0 ? e->pitch_hz : 0.0;
    if (radius_m == v->radius_m && pitch_hz == v->pitch_hz)
        return 0;
    v->radius_m = radius_m;
    v->pitch_hz = pitch_hz;
    return v->fb.tune(v->fb.unit, o, e, err);
}

/* `frames` samples of every voice, from frame `at` of the interleaved out:
 * one voice alone in mono straight into it, else each through the scratch
 * buffer at its gains. */
static void mix_chunk(struct mix *mix, float *out, long at, int frames)
{
    if (mix->channels == 1 && mix->count == 1) {
        mix->voices[0].fb.process(mix->voices[0].fb.unit, out + at, frames);
        return;
    }
    for (int v = 0; v < mix->count; v++) {
        struct voice *voice = &mix->voices[v];
        voice->fb.process(voice->fb.unit, mix->scratch, frames);
        float *frame = out + at * mix->channels;
        if (mix->channels == 1)
            for (int t = 0; t < frames; t++)
                frame[t] += mix->scratch[t];
        else
            for (int t = 0; t < frames; t++) {
                frame[2 * t] += voice->left * mix->scratch[t];
                frame[2 * t + 1] += voice->right * mix->scratch[t];
            }
    }
}

static struct tps_strike strike_of(const struct tps_render_event *e)
{
    return (struct tps_strike){e->r, e->theta_rad, e->velocity_mps, e->force_n, e->contact_ms};
}

/* The events through their drums' voices into out (frames frames). */
static int run_voices(struct mix *mix, const struct tps_render_options *o,
                      const struct tps_render_event **order, size_t count, float *out,
                      long frames, struct tp_error *err)
{
    long position = 0;
    for (size_t i = 0; i <= count; i++) {
        long until = i < count ? lrint(order[i]->time_s * TPS_RENDER_RATE_HZ) : frames;
        while (position < until) {
            int chunk =
                until - position > CHUNK_FRAMES ? CHUNK_FRAMES : (int)(until - position);
            mix_chunk(mix, out, position, chunk);
            position += chunk;
        }
        if (i == count)
            break;
        struct voice *v = voice_of(mix, order[i]->drum);
        struct tp_error why;
        if (tune_voice(v, o, order[i], &why) != 0)
            return tp_error_set(err, "", 0, 0, "drum %d at %.3f s: %s", v->drum,
                                order[i]->time_s, why.msg);
        struct tps_strike hit = strike_of(order[i]);
        v->fb.strike(v->fb.unit, &hit);
    }
    return 0;
}

/* The options' gain as a factor, or -1 with err set when out of range. */
static int gain_factor(const struct tps_render_options *options, double *factor,
                       struct tp_error *err)
{
    double db = options->gain_db;
    if (!isfinite(db) || db < TPS_RENDER_MIN_GAIN_DB || db > TPS_RENDER_MAX_GAIN_DB)
        return tp_error_set(err, "", 0, 0, "gain %g dB: expected %g..%g dB", db,
                            TPS_RENDER_MIN_GAIN_DB, TPS_RENDER_MAX_GAIN_DB);
    *factor = pow(10.0, db / 20.0);
    return 0;
}

static void apply_gain(float *samples, long frames, double factor)
{
    if (factor == 1.0)
        return;
    for (long t = 0; t < frames; t++)
        samples[t] = (float)(samples[t] * factor);
}

void tps_render_measure(const float *samples, long frames, struct tps_render_report *report)
{
    report->peak = 0.0;
    report->beyond_full_scale = 0;
    for (long t = 0; t < frames; t++) {
        double magnitude = fabs(samples[t]);
        report->peak = magnitude > report->peak ? magnitude : report->peak;
        report->beyond_full_scale += magnitude > 1.0;
    }
}

int tps_render_audio(const struct tps_render_event *events, size_t count,
                     const struct tps_render_options *options, float **samples, long *frames,
                     int *channels, struct tp_error *err)
{
    *samples = NULL;
    *frames = 0;
    *channels = 1;
    double tail_s = tps_clamp(options->tail_s, 0.0, 60.0, 3.0, NULL);
    double gain = 1.0;
    if (gain_factor(options, &gain, err) != 0)
        return -1;
    const struct tps_render_event **order = sorted_events(events, count, err);
    struct mix *mix = order ? calloc(1, sizeof *mix) : NULL;
    if (order && !mix)
        tp_error_set(err, "", 0, 0, "out of memory for the voices");
    int status = mix ? open_voices(order, count, options, mix, err) : -1;
    long total = 0;
    float *out = NULL;
    if (status == 0) {
        double end_s = (count ? order[count - 1]->time_s : 0.0) + tail_s;
        total = lrint(ceil(end_s * TPS_RENDER_RATE_HZ));
        out = calloc((size_t)(total > 0 ? total : 1) * (size_t)mix->channels, sizeof *out);
        status = out ? run_voices(mix, options, order, count, out, total, err)
                     : tp_error_set(err, "", 0, 0, "out of memory for %.1f s of audio", end_s);
    }
    if (status == 0) {
        apply_gain(out, total * mix->channels, gain);
        *samples = out;
        *frames = total;
        *channels = mix->channels;
    } else
        free(out);
    if (mix)
        close_voices(mix);
    free(mix);
    free(order);
    return status == 0 ? 0 : -1;
}

int tps_render_path_format(const char *path, enum tps_audio_format samples, int *format,
                           struct tp_error *err)
{
    static const int subtype[] = {[TPS_AUDIO_PCM24] = SF_FORMAT_PCM_24,
                                  [TPS_AUDIO_PCM16] = SF_FORMAT_PCM_16,
                                  [TPS_AUDIO_FLOAT] = SF_FORMAT_FLOAT};
    const char *dot = strrchr(path, '.');
    if (samples < TPS_AUDIO_PCM24 || samples > TPS_AUDIO_FLOAT)
        return tp_error_set(err, path, 0, 0, "unknown sample format %d", (int)samples);
    if (dot && strcasecmp(dot, ".wav") == 0)
        *format = SF_FORMAT_WAV | subtype[samples];
    else if (dot && strcasecmp(dot, ".flac") == 0 && samples != TPS_AUDIO_FLOAT)
        *format = SF_FORMAT_FLAC | subtype[samples];
    else if (dot && strcasecmp(dot, ".flac") == 0)
        return tp_error_set(err, path, 0, 0,
                            "FLAC holds 16- or 24-bit samples, not float: use a .wav file");
    else
        return tp_error_set(err, path, 0, 0, "expected a .wav or .flac file name");
    return 0;
}

int tps_render_file(const char *path, const struct tps_render_event *events, size_t count,
                    const struct tps_render_options *options, struct tps_render_report *report,
                    struct tp_error *err)
{
    SF_INFO info = {.samplerate = TPS_RENDER_RATE_HZ, .channels = 1};
    if (tps_render_path_format(path, options->format, &info.format, err) != 0)
        return -1;
    float *samples;
    long frames;
    if (tps_render_audio(events, count, options, &samples, &frames, &info.channels, err) != 0)
        return -1;
    if (report)
        tps_render_measure(samples, frames * info.channels, report);
    SNDFILE *file = sf_open(path, SFM_WRITE, &info);
    if (!file) {
        free(samples);
        return tp_error_set(err, path, 0, 0, "cannot write: %s", sf_strerror(NULL));
    }
    sf_command(file, SFC_SET_CLIPPING, NULL, SF_TRUE);
    sf_count_t written = sf_writef_float(file, samples, frames);
    int closed = sf_close(file);
    free(samples);
    if (written != frames || closed != 0)
        return tp_error_set(err, path, 0, 0, "short write (disk full?)");
    return 0;
}

/* The peak magnitude of `frames` samples of the feedback, in chunks. */
static double window_peak(struct feedback *fb, float *buffer, int chunk, long frames)
{
    double peak = 0.0;
    for (long done = 0; done < frames; done += chunk) {
        int n = frames - done < chunk ? (int)(frames - done) : chunk;
        fb->process(fb->unit, buffer, n);
        for (int t = 0; t < n; t++)
            peak = fabs(buffer[t]) > peak ? fabs(buffer[t]) : peak;
    }
    return peak;
}

int tps_render_stroke_peaks(const struct tps_render_event *events, size_t count,
                            const struct tps_render_options *options, double window_s,
                            double *peaks, struct tp_error *err)
{
    enum { CHUNK = 4096 };
    double gain = 1.0;
    if (gain_factor(options, &gain, err) != 0)
        return -1;
    if (!(window_s >= 0.01 && window_s <= 10.0))
        return tp_error_set(err, "", 0, 0, "window %g s: expected 0.01..10 s", window_s);
    float *buffer = malloc(sizeof *buffer * CHUNK);
    struct feedback fb = {0};
    int status = buffer ? open_feedback(options, &fb, err)
                        : tp_error_set(err, "", 0, 0, "out of memory");
    long frames = lrint(window_s * TPS_RENDER_RATE_HZ);
    struct voice v = {.fb = fb};
    for (size_t i = 0; status == 0 && i < count; i++) {
        if (check_drum(&events[i], i, err) != 0 ||
            tune_voice(&v, options, &events[i], err) != 0) {
            status = -1;
            break;
        }
        struct tps_strike hit = strike_of(&events[i]);
        fb.clear(fb.unit);
        fb.strike(fb.unit, &hit);
        peaks[i] = gain * window_peak(&fb, buffer, CHUNK, frames);
    }
    if (fb.destroy)
        fb.destroy(fb.unit);
    free(buffer);
    return status;
}
