/* tps_common.c — the contact-time model and clamping
 * helpers shared by every unit of the synthesis library (see tps_common.h).
 * Paper: section 3.3 (impact features as synthesis inputs).
 */
#include "tps_common.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* The range of a strike's velocity (tps_common.h, tps_strike_sanitise). */
#define MIN_VELOCITY_MPS 0.05
#define MAX_VELOCITY_MPS 50.0

double tps_contact_ms_from_velocity(double velocity_mps)
{
    /* Wagner 2006 (KTH MSc thesis): 6 ms at 1 m/s, 3 ms at 10 m/s. */
    const double tau_at_1mps_ms = 6.0;
    const double exponent = log(2.0) / log(10.0);
    double v = tps_clamp(velocity_mps, MIN_VELOCITY_MPS, MAX_VELOCITY_MPS,
                         TPS_DEFAULT_VELOCITY_MPS, NULL);
    return tau_at_1mps_ms * pow(v, -exponent);
}

double tps_midi_note_hz(double note)
{
    return 440.0 * pow(2.0, (note - 69.0) / 12.0);
}

double tps_stroke_strength(double velocity_mps, double force_n)
{
    if (!(velocity_mps > 0.0) || !(force_n > 0.0) || !isfinite(velocity_mps) ||
        !isfinite(force_n))
        return 0.0;
    return sqrt(velocity_mps * force_n);
}

/* The strength and level of a reference stroke. */
struct reference_stroke {
    double strength, peak_dbfs;
};

static struct reference_stroke reference(double velocity_mps, double force_n, double peak_dbfs)
{
    return (struct reference_stroke){tps_stroke_strength(velocity_mps, force_n), peak_dbfs};
}

/* gamma between two reference strokes. */
static double exponent_between(struct reference_stroke a, struct reference_stroke b)
{
    return (b.peak_dbfs - a.peak_dbfs) / (20.0 * log10(b.strength / a.strength));
}

double tps_level_exponent(double strength)
{
    struct reference_stroke soft =
        reference(TPS_SOFT_STROKE_MPS, TPS_SOFT_STROKE_N, TPS_SOFT_STROKE_PEAK_DBFS);
    struct reference_stroke ff =
        reference(TPS_FF_STROKE_MPS, TPS_FF_STROKE_N, TPS_FF_STROKE_PEAK_DBFS);
    struct reference_stroke loud =
        reference(TPS_LOUD_STROKE_MPS, TPS_LOUD_STROKE_N, TPS_LOUD_STROKE_PEAK_DBFS);
    return strength <= ff.strength ? exponent_between(soft, ff) : exponent_between(ff, loud);
}

double tps_stroke_peak(double velocity_mps, double force_n)
{
    double strength = tps_stroke_strength(velocity_mps, force_n);
    if (strength == 0.0)
        return 0.0;
    struct reference_stroke from =
        strength <= tps_stroke_strength(TPS_FF_STROKE_MPS, TPS_FF_STROKE_N)
            ? reference(TPS_SOFT_STROKE_MPS, TPS_SOFT_STROKE_N, TPS_SOFT_STROKE_PEAK_DBFS)
            : reference(TPS_FF_STROKE_MPS, TPS_FF_STROKE_N, TPS_FF_STROKE_PEAK_DBFS);
    return pow(10.0, from.peak_dbfs / 20.0) *
           pow(strength / from.strength, tps_level_exponent(strength));
}

double tps_stroke_peak_dbfs(double velocity_mps, double force_n)
{
    double peak = tps_stroke_peak(velocity_mps, force_n);
    return peak > 0.0 ? 20.0 * log10(peak) : -INFINITY;
}

double tps_stroke_gain(const struct tps_strike *strike)
{
    return tps_stroke_peak(strike->velocity_mps, strike->force_n) /
           tps_stroke_peak(TPS_REFERENCE_VELOCITY_MPS, TPS_REFERENCE_FORCE_N);
}

double tps_contact_spectrum(double freq_hz, double contact_ms)
{
    double x = 2.0 * freq_hz * contact_ms * 1e-3;
    double denominator = 1.0 - x * x;
    if (fabs(denominator) < 1e-9)
        return M_PI / 4.0; /* the limit at f = 1 / (2 tau) */
    return fabs(cos(M_PI * 0.5 * x) / denominator);
}

/* 1 when value is bound as a single-precision host sends it (0.01 arrives
 * from Pd as 0.0099999998): within a float's relative rounding. */
static int rounds_to(double value, double bound)
{
    return fabs(value - bound) <= 1.2e-7 * fabs(bound);
}

double tps_clamp(double value, double lo, double hi, double fallback, int *clamped)
{
    double result = value;
    int outside = 0;
    if (!isfinite(value)) {
        result = fallback;
        outside = 1;
    } else if (value < lo) {
        result = lo;
        outside = !rounds_to(value, lo);
    } else if (value > hi) {
        result = hi;
        outside = !rounds_to(value, hi);
    }
    if (clamped)
        *clamped = outside;
    return result;
}

double tps_contact_setting(double contact_ms, int *clamped)
{
    if (contact_ms == 0.0) {
        if (clamped)
            *clamped = 0;
        return 0.0;
    }
    return tps_clamp(contact_ms, 0.1, 50.0, 0.0, clamped);
}

double tps_rate_clamp(double rate_hz, int *clamped)
{
    return tps_clamp(rate_hz, TPS_MIN_RATE_HZ, TPS_MAX_RATE_HZ, TPS_DEFAULT_RATE_HZ, clamped);
}

int tps_strike_in_range(const struct tps_strike *s)
{
    return s->r >= 0.0 && s->r <= 1.0 && isfinite(s->theta_rad) &&
           s->velocity_mps >= MIN_VELOCITY_MPS && s->velocity_mps <= MAX_VELOCITY_MPS &&
           s->force_n >= 0.0 && s->force_n <= TPS_MAX_FORCE_N;
}

int tps_strike_sanitise(const struct tps_strike *in, struct tps_strike *out)
{
    int changed[5] = {0};
    out->r = tps_clamp(in->r, 0.0, 1.0, 0.0, &changed[0]);
    out->theta_rad = isfinite(in->theta_rad) ? fmod(in->theta_rad, 2.0 * M_PI) : 0.0;
    changed[1] = !isfinite(in->theta_rad);
    out->velocity_mps = tps_clamp(in->velocity_mps, MIN_VELOCITY_MPS, MAX_VELOCITY_MPS,
                                  TPS_DEFAULT_VELOCITY_MPS, &changed[2]);
    out->force_n = tps_clamp(in->force_n, 0.0, TPS_MAX_FORCE_N, 0.0, &changed[3]);
    if (in->contact_ms > 0.0 || isnan(in->contact_ms))
        out->contact_ms =
            tps_clamp(in->contact_ms, 0.1, 50.0,
                      tps_contact_ms_from_velocity(out->velocity_mps), &changed[4]);
    else
        out->contact_ms = tps_contact_ms_from_velocity(out->velocity_mps);
    return changed[0] || changed[1] || changed[2] || changed[3] || changed[4];
}
