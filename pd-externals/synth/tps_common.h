/* tps_common.h — what every unit of the synthesis library shares: the
 * contact-time model of a stick on a head, and the helpers that
 * keep non-finite input out of the signal path.
 *
 * In: raw parameter values from any host (Pd, the offline renderer, tests).
 * Out: clamped finite values, errors as tp_error values (server/common/error.h,
 * the one error type of the whole project).
 * Paper: section 3.3 (mapping impact features to sound synthesis inputs).
 */
#ifndef TPS_COMMON_H
#define TPS_COMMON_H

#include <stddef.h>

#include "error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One stick-head impact as the synthesis units take it (the Pd objects' message: strike
 * R THETA VELOCITY FORCE [CONTACT_MS]). */
struct tps_strike {
    double r;            /* distance from the centre / head radius, 0..1 */
    double theta_rad;    /* angle in the head's plane, atan2(y, x), rad */
    double velocity_mps; /* approach speed along the head's normal, m/s */
    double force_n;      /* peak normal contact force, N */
    double contact_ms;   /* contact duration, ms; <= 0: from the velocity */
};

/* The strike with every field finite and in range (r 0..1, velocity
 * 0.05..50 m/s, force 0..10 kN, contact 0.1..50 ms, the contact filled in
 * from the velocity when not given). Returns 1 when anything was clamped. */
int tps_strike_sanitise(const struct tps_strike *in, struct tps_strike *out);

/* 1 when tps_strike_sanitise would take r, theta, velocity and force as
 * they are (a few comparisons; the contact is not looked at), else 0. */
int tps_strike_in_range(const struct tps_strike *strike);

/* The largest force a strike is taken at, N (tps_strike_sanitise). */
#define TPS_MAX_FORCE_N 1e4

/* A contact time setting, ms: exactly 0 (from the velocity) or 0.1..50;
 * a non-finite one becomes 0. *clamped (may be NULL) is set to 1 when the
 * value was not taken as given. */
double tps_contact_setting(double contact_ms, int *clamped);

/* ---- The level law: one reference level for every sound feedback -------
 *
 * A stroke's strength is S = sqrt(v F) from its approach speed v (m/s) and
 * peak force F (N) as the daemon reports them: the square root of the peak
 * power the stick puts into the head, so that speed and force count alike.
 * Every sound feedback at its defaults plays a stroke at the beating spot
 * (r = 0.667) with the peak level L(S) dBFS, a power law in S through three
 * physical reference strokes (L rises 20 gamma dB per decade of S, gamma
 * changing at the middle one):
 *   soft  a nominal pp legato: 1.5 m/s (Dahl 2000, JNMR 29: pp 1-2 m/s),
 *         19.5 N: -38.3 dBFS, well above the noise of 16-bit audio;
 *   ff    a nominal ff legato: 8.5 m/s (Dahl: ff 7-10 m/s), 110.5 N:
 *         -15.7 dBFS, so gamma = 1.5 from pp to ff (22.6 dB for a speed 5.7
 *         times higher: the level grows faster than the force, as a
 *         timpani's pp and ff lie further apart than the striking speeds,
 *         and the six dynamics, whose speeds are spaced about evenly in
 *         ratio, lie 4-5 dB apart);
 *   loud  a nominal ff accent: 17 m/s, twice ff's (Dahl 2000, 2004: an
 *         accent is struck at about twice the speed), 221 N: -11.2 dBFS, so
 *         gamma = 0.75 beyond ff: an accent stands out by 4.5 dB, and the
 *         fastest strokes the daemon plays (20 m/s accents at 300 bpm) keep
 *         their headroom.
 * Their forces are 13 N per m/s, the peak of a linear contact spring
 * F = v sqrt(k m): 12 N per m/s for the daemon's mallet (m = 17.4 g) on the
 * default head at the beating spot (k = 8.4 kN/m with the felt in series,
 * server/engine/drum.c), 13 with the share of the hand that the contact
 * carries too. The levels are estimates: the law is a design parameter
 * whose three points are its calibration (pd-externals/README.md, "Levels",
 * says how to retune them; `make bench` prints the level of every stroke
 * the daemon plays through each unit, tests/bench/bench-levels.sh).
 *
 * The calibration stroke of every unit is a mf legato at the beating spot,
 * TPS_REFERENCE_VELOCITY_MPS and TPS_REFERENCE_FORCE_N (4 m/s, 52 N: Dahl's
 * mf 3-5 m/s, 13 N per m/s): it peaks at -25.5 dBFS. The units give every
 * stroke the energy of its level and let its place and contact time share
 * it among the modes: the level follows the stroke, the timbre its place
 * and hardness. Their setters (tension, modes, pitch, the sample set)
 * change the sound, and so its level around this, as the instrument would. */
#define TPS_SOFT_STROKE_MPS 1.5
#define TPS_SOFT_STROKE_N 19.5
#define TPS_SOFT_STROKE_PEAK_DBFS -38.3
#define TPS_FF_STROKE_MPS 8.5
#define TPS_FF_STROKE_N 110.5
#define TPS_FF_STROKE_PEAK_DBFS -15.7
#define TPS_LOUD_STROKE_MPS 17.0
#define TPS_LOUD_STROKE_N 221.0
#define TPS_LOUD_STROKE_PEAK_DBFS -11.2
#define TPS_REFERENCE_VELOCITY_MPS 4.0
#define TPS_REFERENCE_FORCE_N 52.0

/* S = sqrt(v F), sqrt(W); 0 for a non-positive or non-finite speed or force. */
double tps_stroke_strength(double velocity_mps, double force_n);

/* gamma of the level law at strength S: 1.5 up to the ff stroke's, 0.75
 * beyond (from the reference strokes). */
double tps_level_exponent(double strength);

/* The peak, full scale = 1, that the level law gives a stroke of this speed
 * and force at the beating spot: 10^(L(S) / 20); 0 when S is 0. */
double tps_stroke_peak(double velocity_mps, double force_n);

/* The same in dBFS (-infinity when S is 0). */
double tps_stroke_peak_dbfs(double velocity_mps, double force_n);

/* The level law's peak of a stroke relative to the calibration stroke's:
 * tps_stroke_peak(v, F) / tps_stroke_peak(TPS_REFERENCE_VELOCITY_MPS,
 * TPS_REFERENCE_FORCE_N). Each unit scales its calibrated excitation by it. */
double tps_stroke_gain(const struct tps_strike *strike);

/* Strike velocity assumed when none is given, m/s (the calibration stroke's). */
#define TPS_DEFAULT_VELOCITY_MPS TPS_REFERENCE_VELOCITY_MPS

/* Contact duration of a felt mallet on a head, ms, from the approach
 * velocity in m/s: 6 ms at 1 m/s falling to 3 ms at 10 m/s, the 3-6 ms range
 * measured by Wagner (KTH MSc thesis 2006), as a power law
 * tau = 6 ms * v^-0.301 (a stiffening felt: harder strikes are shorter). */
double tps_contact_ms_from_velocity(double velocity_mps);

/* Relative magnitude (1 at 0 Hz) of the spectrum of a half-sine force pulse
 * of duration contact_ms at freq_hz: |cos(pi f tau) / (1 - (2 f tau)^2)|.
 * Its main lobe ends at 1.5/tau: a contact of tau excites up to ~1/tau Hz
 * (Fletcher and Rossing 1998, The Physics of Musical Instruments). */
double tps_contact_spectrum(double freq_hz, double contact_ms);

/* value if inside [lo, hi]; the nearest bound if finite but outside;
 * fallback if NaN or infinite (a non-number says nothing about the range).
 * Sets *clamped to 1 when value was not taken as given (clamped may be NULL);
 * a value off a bound by no more than float rounding (Pd's 0.01) is taken
 * as the bound without that. */
double tps_clamp(double value, double lo, double hi, double fallback, int *clamped);

/* The pitches every unit can be tuned to, Hz: the pitch heard (a
 * timpani's (1,1) mode) from below the lowest drum (D2, 73.4 Hz) to far
 * above the highest (C4, 261.6 Hz). */
#define TPS_MIN_PITCH_HZ 20.0
#define TPS_MAX_PITCH_HZ 4000.0

/* The frequency of MIDI note `note` in equal temperament, A4 (69) = 440 Hz:
 * 440 * 2^((note - 69) / 12). */
double tps_midi_note_hz(double note);

/* The sample rates every unit runs at, Hz; a host's rate outside them (a
 * Pd subpatch up- or downsampled with [block~]) is clamped, and a
 * non-finite one becomes TPS_DEFAULT_RATE_HZ. */
#define TPS_MIN_RATE_HZ 1000.0
#define TPS_MAX_RATE_HZ 768000.0
#define TPS_DEFAULT_RATE_HZ 48000.0

/* The rate a unit created at rate_hz runs at; *clamped (may be NULL) set to
 * 1 when that is not rate_hz. */
double tps_rate_clamp(double rate_hz, int *clamped);

#ifdef __cplusplus
}
#endif

#endif
