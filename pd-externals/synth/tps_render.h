/* tps_render.h — offline audio for `timpanistd render --audio F.wav
 * --sound modal|signal|sample`: a list of impacts rendered by one of the
 * three sound feedbacks, with the same synthesis code as the Pd externals,
 * into 48 kHz audio written with libsndfile.
 *
 * In: impacts (time, position, velocity, force, contact time, as in the
 * events CSV, server/timpanistd.1, and the drum each is on: its index, its
 * tuning, its size and its place), a sound feedback and its parameters.
 * Out: samples in memory, or a WAV / FLAC file (by the path's extension),
 * 24-bit or 16-bit PCM, or 32-bit float (WAV only). The same input gives a
 * byte-identical file. The levels are those the units play (the level law
 * of tps_common.h), times the options' gain, never rescaled: a stroke has
 * the same level whatever else is in the file. A mix that passes full scale
 * is reported (its peak), and clipped in a PCM file; a float file keeps it.
 *
 * A set of drums: every drum the events name has a voice of its own (its
 * own membrane, signal drum or sampler), sized by its head's radius and
 * tuned to the pitch of its events, retuned when that pitch changes (a
 * pedal change). One drum is mono; several are stereo, each drum placed by
 * its position as heard from the audience, which faces the player: the
 * player's left is the audience's right (tps_render_pan).
 * Paper: sections 3.3 and 4.1 (impact features mapped to the sound feedbacks).
 */
#ifndef TPS_RENDER_H
#define TPS_RENDER_H

#include <stddef.h>

#include "tps_common.h"
#include "tps_membrane.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TPS_RENDER_RATE_HZ 48000
#define TPS_RENDER_MAX_SECONDS 3600.0
/* The gain's range, dB. */
#define TPS_RENDER_MIN_GAIN_DB -60.0
#define TPS_RENDER_MAX_GAIN_DB 60.0
/* Stereo placement: the listener sits on the player's median line this far
 * in front of the drums by default, m, before a pair of loudspeakers at
 * +-30 degrees (the stereo triangle of ITU-R BS.775): a drum seen 30 degrees
 * or more to a side plays from that loudspeaker alone. */
#define TPS_RENDER_LISTENER_M 2.0
#define TPS_RENDER_SPEAKER_DEG 30.0

/* The channels of a render: TPS_CHANNELS_AUTO is mono for the events of one
 * drum and stereo when they name several. */
enum tps_render_channels { TPS_CHANNELS_AUTO, TPS_CHANNELS_MONO, TPS_CHANNELS_STEREO };

enum tps_sound { TPS_SOUND_MODAL, TPS_SOUND_SIGNAL, TPS_SOUND_SAMPLE };

/* The samples of the file: 24-bit PCM (the default), 16-bit PCM, or 32-bit
 * float (WAV only: FLAC holds integers), which keeps a mix beyond full scale. */
enum tps_audio_format { TPS_AUDIO_PCM24, TPS_AUDIO_PCM16, TPS_AUDIO_FLOAT };

/* The drums a render can hold: indices 0..TPS_RENDER_MAX_DRUM (0: the one
 * drum of a score without a set). */
#define TPS_RENDER_MAX_DRUM 16

/* One impact (the events CSV's time, r, theta, velocity, force, contact_ms,
 * drum and pitch_hz) and the drum's size and place. Fields left 0 give
 * today's single drum at the feedback's settings. */
struct tps_render_event {
    double time_s;       /* contact onset, s, >= 0 */
    double r;            /* distance from the centre / head radius, 0..1 */
    double theta_rad;    /* rad */
    double velocity_mps; /* m/s */
    double force_n;      /* N */
    double contact_ms;   /* ms; <= 0: from the velocity */
    int drum;            /* 1-based index in the set; 0: no set (one drum) */
    double pitch_hz;     /* the drum's tuning at the impact, Hz; <= 0: the options' */
    double radius_m;     /* its head's radius, m; <= 0: the options' (modal only) */
    double x_m, y_m;     /* the drum's centre in the engine's frame, m: +x towards
                            the player, +y to the player's right (server/engine/
                            skeleton.h); a drum is placed where its first event says */
};

struct tps_render_options {
    enum tps_sound sound;              /* default TPS_SOUND_MODAL */
    double tail_s;                     /* audio after the last impact, s (default 3) */
    double gain_db;                    /* applied to the whole mix, dB (default 0) */
    enum tps_audio_format format;      /* default TPS_AUDIO_PCM24 */
    enum tps_render_channels channels; /* default TPS_CHANNELS_AUTO */
    double listener_m; /* stereo: the listener's distance, m (default TPS_RENDER_LISTENER_M) */
    /* modal ([membrane~]); defaults as tps_membrane_create */
    enum tps_membrane_model model;
    double radius_m, tension_npm, density_kgpm2, resonance_s;
    int modes;
    /* signal ([strike~]); defaults as tps_signal_create */
    double pitch_hz, decay_s, brightness;
    /* sample ([sampler~]): a directory of samples or one file (required for
     * TPS_SOUND_SAMPLE, e.g. DATA_DIR/samples), and the pitch to play, Hz
     * (<= 0: the set's middle pitch as recorded) */
    char samples_path[4096];
    double sample_pitch_hz;
};

/* The defaults above. */
void tps_render_options_default(struct tps_render_options *options);

/* "modal", "signal" or "sample" -> *sound; -1 for any other name. */
int tps_sound_from_name(const char *name, enum tps_sound *sound);

/* "pcm24", "pcm16" or "float" -> *format; -1 for any other name. */
int tps_audio_format_from_name(const char *name, enum tps_audio_format *format);

/* The equal-power gains of a drum at (x_m, y_m) in stereo, as heard by a
 * listener listener_m in front of the drums, facing the player: its azimuth
 * towards the listener's right, atan(-y / listener_m) (the player's left is
 * the listener's right), over TPS_RENDER_SPEAKER_DEG is the pan p (-1..1),
 * and left = cos(pi/4 (1 + p)), right = sin(pi/4 (1 + p)): left^2 + right^2 =
 * 1, so a drum keeps its power wherever it stands, and a drum on the median
 * line plays 3 dB down in each channel. */
void tps_render_pan(double x_m, double y_m, double listener_m, double *left, double *right);

/* Renders the events (in any order) into a new buffer of *frames frames of
 * *channels interleaved samples (1 or 2, by the options' channels) at
 * TPS_RENDER_RATE_HZ, returned in *samples (free() it). Returns 0, or -1 with
 * err set: a bad parameter, no sample set, out of memory, longer than
 * TPS_RENDER_MAX_SECONDS, or a drum outside 0..TPS_RENDER_MAX_DRUM. Events
 * with non-finite or negative times are an error; their other fields are
 * clamped like a strike's or a setter's. */
int tps_render_audio(const struct tps_render_event *events, size_t count,
                     const struct tps_render_options *options, float **samples, long *frames,
                     int *channels, struct tp_error *err);

/* libsndfile's format for the path's extension (".wav" or ".flac", in any
 * case) holding samples of that format. Returns 0, or -1 with err naming
 * path and what is accepted (FLAC holds no float samples). */
int tps_render_path_format(const char *path, enum tps_audio_format samples, int *sndfile_format,
                           struct tp_error *err);

/* What a render wrote: the mix's peak magnitude (full scale 1) and how many
 * of its samples lie beyond full scale (clipped in a PCM file). */
struct tps_render_report {
    double peak;
    long beyond_full_scale;
};

/* The report of a mix of `frames` samples (all channels: frames times channels). */
void tps_render_measure(const float *samples, long frames, struct tps_render_report *report);

/* tps_render_audio, then writes path: ".wav" (WAV) or ".flac" (FLAC), mono
 * or stereo at 48 kHz in the options' format, and fills *report (may be NULL).
 * Returns 0 or -1 with err set (float into a FLAC file is an error). */
int tps_render_file(const char *path, const struct tps_render_event *events, size_t count,
                    const struct tps_render_options *options, struct tps_render_report *report,
                    struct tp_error *err);

/* Each event alone, struck on the feedback at rest, sized and tuned as its
 * drum: the peak magnitude of its first window_s seconds (0.01..10), times
 * the options' gain, into peaks[i] (events' times and places are not used:
 * the peak is the mono one). The levels of single strokes as the renderer
 * plays them. Returns 0 or -1 with err set. */
int tps_render_stroke_peaks(const struct tps_render_event *events, size_t count,
                            const struct tps_render_options *options, double window_s,
                            double *peaks, struct tp_error *err);

#ifdef __cplusplus
}
#endif

#endif
