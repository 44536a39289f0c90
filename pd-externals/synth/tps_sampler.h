/* tps_sampler.h — playback of pre-recorded strokes, the paper's "sound
 * replay" feedback (section 4.1).
 *
 * In: a sample set (a directory of sound files, or one file, read with
 * libsndfile: WAV, FLAC, OGG, AIFF), resampled at load time to the
 * sampler's rate; strikes.
 * Out: audio blocks; up to TPS_SAMPLER_VOICES strokes overlap (a further
 * stroke takes the oldest one's voice, which fades out over 3 ms).
 *
 * Layers are named in the file names, as tokens separated by '-' before the
 * extension: "v<1..127>" the MIDI velocity the stroke was played at (the
 * dynamic layer), "p<0..127>" the MIDI note (the pitch), and "centre",
 * "center", "one_third" or "rim" the beating spot. Every token is optional:
 * "timpani-p45-v100-rim.flac" is A2 played loud near the rim; a file with no
 * "v" token is a layer at velocity 64.
 *
 * Each note named in the files has its pitch measured when the set is loaded:
 * the (1,1) partial, the pitch a timpani is heard at, as the strongest
 * partial within a semitone of the note over the first second after the
 * attack's first 50 ms (tps_partial.h) of its loudest recording. Recordings are seldom exactly at
 * their note: the default set's A2 and D3 ring 2 % sharp (and glide by about
 * 1 % as they decay, as struck heads do).
 *
 * A strike picks, among the files of the note whose measured pitch is
 * nearest the sampler's pitch, those of the location nearest the strike's r (when the set has
 * location layers), then the velocity layer nearest 127 v / 10 m/s (Dahl
 * 2000: ff is 7-10 m/s), and plays it resampled (cubic Hermite) from its
 * measured pitch to the sampler's: the pitch heard is the one asked for,
 * the attack and the decay faster or slower with it, as a sampler's
 * transposition does. Without a pitch set, or with files named with no
 * pitch, the files play as they are. The layer gives the timbre, the level law of tps_common.h the
 * level, so the dynamic is counted once: each file is leveled when it is
 * loaded, from its peak, so that it plays its layer's own nominal stroke
 * (TPS_SAMPLER_LAYER_MPS per velocity step, 13 N per m/s like the law's
 * reference strokes) at the law's peak for that stroke, and a strike plays
 * the chosen layer at L(S) - L(S_layer) dB from that (S = sqrt(v F), as in
 * the law). The peak of a stroke is thus the law's, whichever layer is chosen:
 * a layer switch changes the timbre, not the level.
 *
 * Lifecycle: load a set (allocates; not for the audio thread), create a
 * sampler with a rate, give it the set, strike, process, destroy. strike and
 * process never allocate, lock, print or do I/O.
 */
#ifndef TPS_SAMPLER_H
#define TPS_SAMPLER_H

#include "tps_common.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TPS_SAMPLER_VOICES 16
#define TPS_SAMPLER_MAX_FILES 512
#define TPS_SAMPLER_MAX_SECONDS 30.0
/* The largest sample magnitude a file may hold (+24 dB over full scale;
 * float files can hold anything, NaN included): files beyond are refused. */
#define TPS_SAMPLER_MAX_LEVEL 16.0
/* The nominal stroke of velocity layer N: N * this m/s (127 is 10 m/s), and
 * the reference strokes' force per speed (tps_common.h). */
#define TPS_SAMPLER_LAYER_MPS (10.0 / 127.0)
/* A file whose peak is below this (-120 dBFS) is silent: it cannot be
 * leveled and is refused. */
#define TPS_SAMPLER_MIN_PEAK 1e-6

enum tps_location_layer {
    TPS_LAYER_ANY = -1, /* a file with no location: fits every strike */
    TPS_LAYER_CENTRE,
    TPS_LAYER_ONE_THIRD,
    TPS_LAYER_RIM
};

struct tps_sample_info {
    char name[256];  /* the file's name without its directory */
    int velocity;    /* 1..127 */
    int pitch;       /* MIDI note, -1 when the name has none */
    double pitch_hz; /* its note's (1,1) partial as measured when loaded (the
                        named note's frequency when none is found there), Hz;
                        0 when the name has no pitch */
    int location;    /* enum tps_location_layer */
    long frames;     /* length at the set's rate */
    double peak;     /* the largest magnitude of its samples, full scale 1 */
};

typedef struct tps_sample_set tps_sample_set;

/* Loads every readable sound file in the directory `path` (sorted by name;
 * files without a sound extension are not looked at, unreadable ones,
 * non-regular ones, silent ones (peak below TPS_SAMPLER_MIN_PEAK) and ones
 * with samples not finite or beyond TPS_SAMPLER_MAX_LEVEL are skipped: see
 * tps_sample_set_skipped), or the
 * single regular file `path`, mixed to mono and resampled (cubic Hermite)
 * to rate_hz. Returns NULL with err set when nothing could be loaded. */
tps_sample_set *tps_sample_set_load(const char *path, double rate_hz, struct tp_error *err);
/* A set has owners: the loader is the first, and tps_sample_set_destroy
 * destroys it when the last one gives it up. Share gives it one more owner
 * and returns it (several samplers can play one set: every sampler given a
 * set owns one share). Owners are counted without locks: share and destroy
 * from one thread. */
void tps_sample_set_destroy(tps_sample_set *set);
tps_sample_set *tps_sample_set_share(tps_sample_set *set);
int tps_sample_set_owners(const tps_sample_set *set);
/* How many sound-named files of the directory were skipped; *first (may be
 * NULL) gets why the first of them was, when there is one. */
int tps_sample_set_skipped(const tps_sample_set *set, struct tp_error *first);
int tps_sample_set_count(const tps_sample_set *set);
int tps_sample_set_info(const tps_sample_set *set, int index, struct tps_sample_info *out);
/* The sample a strike plays at the given pitch (Hz; <= 0: the middle of the
 * set's pitches). */
int tps_sample_set_choose(const tps_sample_set *set, const struct tps_strike *strike,
                          double pitch_hz);
/* The rate at which the sample `index` plays to sound at pitch_hz: pitch_hz
 * over its measured pitch; 1 when either is not positive (the file as it is). */
double tps_sample_set_speed(const tps_sample_set *set, int index, double pitch_hz);
/* The bounds of a sample's pitch measurement: the band around the named
 * note (a semitone) and the stretch of the file measured, s. */
#define TPS_SAMPLER_PITCH_BAND 0.06
#define TPS_SAMPLER_PITCH_FROM_S 0.05
#define TPS_SAMPLER_PITCH_LENGTH_S 1.0
/* The gain at which the sample `info` plays a strike: the law's peak for the
 * layer's nominal stroke over the file's peak (its leveling), times the
 * law's peak of the strike over the layer stroke's. */
double tps_sample_gain(const struct tps_sample_info *info, const struct tps_strike *strike);
/* The layer tokens of a file name (see above) into out (name, velocity,
 * pitch, location; frames and peak 0). */
void tps_sample_name_layers(const char *file_name, struct tps_sample_info *out);

typedef struct tps_sampler tps_sampler;

/* A silent sampler with no set; rate clamped to 1..768 kHz. NULL: no memory. */
tps_sampler *tps_sampler_create(double sample_rate_hz);
/* Destroys the sampler and gives up its share of its set. */
void tps_sampler_destroy(tps_sampler *sampler);
/* Gives the sampler a set loaded at its rate (it owns that share of it from
 * then on), stopping every voice and giving up its share of the previous
 * set. NULL: no set. */
void tps_sampler_use_set(tps_sampler *sampler, tps_sample_set *set);
const tps_sample_set *tps_sampler_set(const tps_sampler *sampler);
/* The pitch to play, Hz, TPS_MIN_PITCH_HZ..TPS_MAX_PITCH_HZ (clamped, -1 with
 * err set); 0 or negative: the set's middle pitch as recorded (the default).
 * NaN or infinite: the middle pitch, and -1 with err set. A MIDI note is
 * given as its frequency (tps_midi_note_hz). */
int tps_sampler_set_pitch(tps_sampler *sampler, double pitch_hz, struct tp_error *err);
/* The pitch set, Hz; -1 for the set's middle pitch as recorded. */
double tps_sampler_pitch(const tps_sampler *sampler);
/* Queues a stroke (with the current pitch) for the next process call, which
 * starts it on a free voice (or the oldest one's). Constant cost: of the
 * strikes between two process calls only the last TPS_SAMPLER_VOICES are
 * kept (the earlier ones would lose their voices before their first
 * sample). Without a set it does nothing. */
void tps_sampler_strike(tps_sampler *sampler, const struct tps_strike *strike);
/* Starts the queued strokes, then writes `frames` samples into out. */
void tps_sampler_process(tps_sampler *sampler, float *out, int frames);
/* Stops every voice and forgets the queued strokes (the set stays). */
void tps_sampler_clear(tps_sampler *sampler);
double tps_sampler_rate(const tps_sampler *sampler);

#ifdef __cplusplus
}
#endif

#endif
