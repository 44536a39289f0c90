/* tps_membrane.h — modal synthesis of a circular drum membrane, the
 * "physics-based sound synthesis" feedback of the paper (section 4.1, where
 * Modalys played this part).
 *
 * In: the head's radius, tension and density (or mass), a number of modes, the
 * resonance (T60 of the principal mode), a model (ideal membrane or air-loaded
 * timpani), and strikes (position, velocity, force, contact time).
 * Out: audio, one float block at a time, the sum of the modes' responses.
 *
 * Each mode is a complex one-pole "phasor" resonator z <- r e^{i w} z
 * (Mathews & Smith, "Methods for synthesizing very high Q parametrically well
 * behaved two pole filters", SMAC 2003): well conditioned in float even for
 * low, long-ringing modes, and the state keeps its amplitude when the
 * coefficients change, so parameter changes do not click. The modes sit side
 * by side in float arrays (structure of arrays) so that the per-sample sum
 * runs in SIMD lanes (make bench: server/doc/sources.md, "Measured here").
 *
 * Lifecycle (every unit of the library): create with a sample rate, set
 * parameters, strike, process blocks, destroy. Only the setters allocate;
 * strike and process never allocate, lock, print or do I/O.
 */
#ifndef TPS_MEMBRANE_H
#define TPS_MEMBRANE_H

#include "tps_common.h"

#ifdef __cplusplus
extern "C" {
#endif

enum tps_membrane_model {
    TPS_MEMBRANE_IDEAL,  /* f_mn = j_mn / (2 pi a) sqrt(T / S) */
    TPS_MEMBRANE_TIMPANI /* air-loaded kettledrum: near-harmonic (m,1) series */
};

#define TPS_MEMBRANE_MAX_MODES 4096

/* Strikes applied at once between two process calls (a host's block): two
 * sticks and their bounces on one head; more within one block are merged. */
#define TPS_MEMBRANE_STRIKES_PER_BLOCK 4

/* A mode's largest amplitude, output units: the loudest single strike
 * (10 kN at 50 m/s, +8.1 dBFS by the level law of tps_common.h) gives a mode
 * at most 2, so only a flood of strikes reaches it. */
#define TPS_MEMBRANE_MODE_CEILING 1000.0

/* Defaults: a 26-29 inch drum (a = 0.33 m) with a Mylar head (S = 0.26
 * kg/m^2) at T = 1.7 kN/m, whose ideal (1,1) mode is near 150 Hz (server/doc/sources.md). */
#define TPS_MEMBRANE_DEFAULT_RADIUS_M 0.33
#define TPS_MEMBRANE_DEFAULT_TENSION_NPM 1700.0
#define TPS_MEMBRANE_DEFAULT_DENSITY_KGPM2 0.26
#define TPS_MEMBRANE_DEFAULT_MODES 256
#define TPS_MEMBRANE_DEFAULT_RESONANCE_S 3.0

/* What a mode is and how it rings. */
struct tps_membrane_mode {
    int m, n;           /* nodal diameters, nodal circles (rim included) */
    double bessel_zero; /* j_mn */
    double freq_hz;     /* its frequency in the current model */
    double t60_s;       /* time to decay by 60 dB */
};

typedef struct tps_membrane tps_membrane;

/* A membrane with the defaults above, in the timpani model, silent.
 * sample_rate_hz is clamped to 1 kHz..768 kHz. Returns NULL when out of memory. */
tps_membrane *tps_membrane_create(double sample_rate_hz);
void tps_membrane_destroy(tps_membrane *membrane);
/* A new, silent membrane with the parameters of `like` at another sample
 * rate (a host changing its rate). NULL when out of memory. */
tps_membrane *tps_membrane_create_like(const tps_membrane *like, double sample_rate_hz);

/* Setters. Each applies its value, clamped to the stated range when it is
 * out of range or not finite, and then returns -1 with err saying what was
 * expected (err may be NULL); 0 when the value was taken as given. */

/* Head radius a, m, 0.01..5. */
int tps_membrane_set_radius(tps_membrane *membrane, double radius_m, struct tp_error *err);
/* Tension T, N/m (force per unit length of the rim), 1..1e6. */
int tps_membrane_set_tension(tps_membrane *membrane, double tension_npm, struct tp_error *err);
/* Surface density S, kg/m^2, 0.001..100. */
int tps_membrane_set_density(tps_membrane *membrane, double density_kgpm2,
                             struct tp_error *err);
/* The whole head's mass, kg: S = mass / (pi a^2) at the current radius. */
int tps_membrane_set_mass(tps_membrane *membrane, double mass_kg, struct tp_error *err);
/* Number of modes, 1..TPS_MEMBRANE_MAX_MODES (the lowest ones kept). Modes
 * present before and after keep ringing. Also returns -1 (keeping the old
 * modes) when memory runs out. */
int tps_membrane_set_modes(tps_membrane *membrane, double modes, struct tp_error *err);
/* The pitch heard, Hz, TPS_MIN_PITCH_HZ..TPS_MAX_PITCH_HZ: sets the tension
 * that puts the principal mode ((1,1) in the timpani model, (0,1) in the
 * ideal one) at pitch_hz for the current radius and density, T = S (2 pi a
 * f / j)^2 with j = j_11 or j_01, as a timpanist's pedal does. Later changes
 * of radius, density, mass or model keep that tension, so the pitch moves
 * with them as a real head's would: send the pitch again after them. A pitch
 * whose tension is outside 1..1e6 N/m is clamped there (-1, err saying the
 * pitch it gives). */
int tps_membrane_set_pitch(tps_membrane *membrane, double pitch_hz, struct tp_error *err);
/* The frequency of the principal mode ((1,1) timpani, (0,1) ideal), Hz. */
double tps_membrane_pitch_hz(const tps_membrane *membrane);
/* T60 of the principal mode ((0,1) ideal, (1,1) timpani), s, 0.01..120. */
int tps_membrane_set_resonance(tps_membrane *membrane, double t60_s, struct tp_error *err);
int tps_membrane_set_model(tps_membrane *membrane, enum tps_membrane_model model,
                           struct tp_error *err);
/* "ideal" or "timpani" -> *model; returns -1 for any other name. */
int tps_membrane_model_from_name(const char *name, enum tps_membrane_model *model);

/* Adds the response to one strike to the modes already ringing. Mode (m,n)
 * gets the amplitude g * J_m(j_mn r) cos(m theta) * contact spectrum at
 * f_mn, where g follows the level law of tps_common.h (the stroke's
 * tps_stroke_peak, calibrated so that the default drum struck at the
 * beating spot peaks at it). Out-of-range fields are clamped
 * (tps_strike_sanitise).
 *
 * Bounded cost: each strike costs one pass over the modes, so only the first
 * TPS_MEMBRANE_STRIKES_PER_BLOCK strikes between two process calls are
 * applied at once; the further ones merge into one strike (their forces
 * added, at the position and contact of the strongest of them) applied at
 * the start of the next process call. A flood of strikes thus costs at most
 * TPS_MEMBRANE_STRIKES_PER_BLOCK + 1 passes per block.
 *
 * Bounded output: no mode's amplitude exceeds TPS_MEMBRANE_MODE_CEILING
 * (a strike that would push it further scales it back), so the output never
 * exceeds TPS_MEMBRANE_MODE_CEILING times the mode count. */
void tps_membrane_strike(tps_membrane *membrane, const struct tps_strike *strike);

/* Applies the merged overflow strike, if any (see tps_membrane_strike),
 * then writes `frames` samples of output into out (frames may be 0). */
void tps_membrane_process(tps_membrane *membrane, float *out, int frames);

/* Silences every mode. */
void tps_membrane_clear(tps_membrane *membrane);

/* Introspection: the current mode count, and mode k (0-based, in order of
 * frequency). tps_membrane_mode returns -1 when k is out of range. */
int tps_membrane_mode_count(const tps_membrane *membrane);
int tps_membrane_mode(const tps_membrane *membrane, int k, struct tps_membrane_mode *out);
double tps_membrane_sample_rate(const tps_membrane *membrane);
/* The current amplitude of mode k (|z|, output units), 0 if k is out of range. */
double tps_membrane_mode_level(const tps_membrane *membrane, int k);

#ifdef __cplusplus
}
#endif

#endif
