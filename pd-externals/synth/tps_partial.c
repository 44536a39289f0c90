/* tps_partial.c — the peak of a sound's spectrum near a guess (see
 * tps_partial.h): a Hann window, a DFT evaluated at any frequency by
 * Goertzel's recurrence, a grid search and a golden-section refinement.
 */
#include "tps_partial.h"

#include <math.h>
#include <stdlib.h>

/* |DFT| of the windowed samples x at freq_hz, by Goertzel's recurrence
 * (Goertzel 1958, "An algorithm for the evaluation of finite trigonometric
 * series", Am. Math. Monthly 65): one multiplication per sample, exact for
 * any frequency, not only the DFT's bins. */
static double goertzel(const double *x, long frames, double rate_hz, double freq_hz)
{
    double coefficient = 2.0 * cos(2.0 * M_PI * freq_hz / rate_hz);
    double s1 = 0.0, s2 = 0.0;
    for (long t = 0; t < frames; t++) {
        double s0 = x[t] + coefficient * s1 - s2;
        s2 = s1;
        s1 = s0;
    }
    return sqrt(fmax(s1 * s1 + s2 * s2 - coefficient * s1 * s2, 0.0));
}

/* samples[0..frames) times the Hann window, or NULL when out of memory. */
static double *windowed(const float *samples, const double *window, long frames)
{
    double *x = malloc(sizeof *x * (size_t)frames);
    for (long t = 0; x && t < frames; t++)
        x[t] = (window ? window[t] : 0.5 - 0.5 * cos(2.0 * M_PI * t / frames)) * samples[t];
    return x;
}

double tps_partial_magnitude(const float *samples, const double *window, long frames,
                             double rate_hz, double freq_hz)
{
    double *x = windowed(samples, window, frames);
    double magnitude = x ? goertzel(x, frames, rate_hz, freq_hz) : 0.0;
    free(x);
    return magnitude;
}

/* The maximum of the magnitude between lo_hz and hi_hz, which holds one peak. */
static double golden_peak(const double *x, long frames, double rate_hz, double lo_hz,
                          double hi_hz)
{
    const double golden = (sqrt(5.0) - 1.0) / 2.0;
    double a = lo_hz, b = hi_hz;
    double c = b - golden * (b - a), d = a + golden * (b - a);
    double mc = goertzel(x, frames, rate_hz, c);
    double md = goertzel(x, frames, rate_hz, d);
    for (int i = 0; i < 40 && b - a > 1e-4 * lo_hz; i++) {
        if (mc > md) {
            b = d;
            d = c;
            md = mc;
            c = b - golden * (b - a);
            mc = goertzel(x, frames, rate_hz, c);
        } else {
            a = c;
            c = d;
            mc = md;
            d = a + golden * (b - a);
            md = goertzel(x, frames, rate_hz, d);
        }
    }
    return 0.5 * (a + b);
}

/* 1 when nothing within three bins of freq_hz (beyond the band too) is
 * larger: the top of a partial's main lobe. A side lobe of a partial outside
 * the band, which can be the band's largest, has larger lobes beside it on
 * the side of its partial. */
static int is_a_lobe_top(const double *x, long frames, double rate_hz, double freq_hz,
                         double bin_hz)
{
    double top = goertzel(x, frames, rate_hz, freq_hz);
    for (int k = 1; k <= 6; k++)
        for (int side = -1; side <= 1; side += 2)
            if (goertzel(x, frames, rate_hz, freq_hz + side * 0.5 * k * bin_hz) > top)
                return 0;
    return 1;
}

double tps_partial_hz(const float *samples, long frames, double rate_hz, double guess_hz,
                      double band)
{
    if (!samples || frames < 16 || !(rate_hz > 0.0) || !(guess_hz > 0.0) ||
        !(band >= 0.001 && band <= 0.5) || guess_hz * (1.0 + band) >= 0.5 * rate_hz)
        return -1.0;
    double bin_hz = rate_hz / frames, lo_hz = guess_hz * (1.0 - band),
           hi_hz = guess_hz * (1.0 + band);
    if (hi_hz - lo_hz < 4.0 * bin_hz)
        return -1.0;
    double *x = windowed(samples, NULL, frames);
    if (!x)
        return -1.0;
    double step_hz = 0.5 * bin_hz, best_hz = lo_hz, best = -1.0;
    int steps = (int)floor((hi_hz - lo_hz) / step_hz);
    for (int k = 0; k <= steps; k++) {
        double f = lo_hz + k * step_hz;
        double magnitude = goertzel(x, frames, rate_hz, f);
        if (magnitude > best) {
            best = magnitude;
            best_hz = f;
        }
    }
    double found = -1.0;
    if (best_hz > lo_hz && best_hz < lo_hz + steps * step_hz)
        found = golden_peak(x, frames, rate_hz, best_hz - step_hz, best_hz + step_hz);
    if (found > 0.0 && !is_a_lobe_top(x, frames, rate_hz, found, bin_hz))
        found = -1.0;
    free(x);
    return found;
}
