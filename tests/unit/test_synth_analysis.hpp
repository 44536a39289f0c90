/* Signal analysis for the synthesis tests: peak frequency near a guess,
 * spectral centroid, RMS level. In: float blocks; out: numbers. */
#ifndef TEST_SYNTH_ANALYSIS_HPP
#define TEST_SYNTH_ANALYSIS_HPP

#include <cmath>
#include <complex>
#include <vector>

namespace synth_test
{

/* |DFT| of x (Hann window) at freq_hz. */
inline double magnitude_at(const std::vector<float> &x, double rate_hz, double freq_hz)
{
    std::complex<double> sum = 0.0;
    const double n = (double)x.size();
    for (size_t t = 0; t < x.size(); t++) {
        double window = 0.5 - 0.5 * std::cos(2.0 * M_PI * t / n);
        sum += window * x[t] * std::polar(1.0, -2.0 * M_PI * freq_hz * t / rate_hz);
    }
    return std::abs(sum);
}

/* The frequency of the spectral peak in [lo_hz, hi_hz] (golden-section search). */
inline double peak_between(const std::vector<float> &x, double rate_hz, double lo_hz,
                           double hi_hz)
{
    const double golden = (std::sqrt(5.0) - 1.0) / 2.0;
    double a = lo_hz, b = hi_hz;
    for (int i = 0; i < 60 && b - a > 1e-4; i++) {
        double c = b - golden * (b - a), d = a + golden * (b - a);
        if (magnitude_at(x, rate_hz, c) > magnitude_at(x, rate_hz, d))
            b = d;
        else
            a = c;
    }
    return 0.5 * (a + b);
}

/* The frequency of the strongest spectral peak in [lo_hz, hi_hz]: a grid of
 * a quarter of the DFT's bin, then peak_between around the grid's best. A
 * search over several peaks, which peak_between alone cannot do. */
inline double strongest_between(const std::vector<float> &x, double rate_hz, double lo_hz,
                                double hi_hz)
{
    double step = 0.25 * rate_hz / x.size(), best_hz = lo_hz, best = -1.0;
    for (double f = lo_hz; f <= hi_hz; f += step) {
        double m = magnitude_at(x, rate_hz, f);
        if (m > best) {
            best = m;
            best_hz = f;
        }
    }
    return peak_between(x, rate_hz, best_hz - step, best_hz + step);
}

/* How far measured_hz is from expected_hz, cents. */
inline double cents(double measured_hz, double expected_hz)
{
    return 1200.0 * std::log2(measured_hz / expected_hz);
}

/* Spectral centroid, Hz, of x over 0..max_hz (power-weighted, bins of rate/N). */
inline double centroid_hz(const std::vector<float> &x, double rate_hz, double max_hz)
{
    double weighted = 0.0, total = 0.0, step = rate_hz / x.size();
    for (double f = step; f < max_hz; f += step) {
        double power = std::pow(magnitude_at(x, rate_hz, f), 2);
        weighted += f * power;
        total += power;
    }
    return total > 0 ? weighted / total : 0.0;
}

inline double rms(const std::vector<float> &x, size_t from, size_t count)
{
    double sum = 0.0;
    for (size_t t = from; t < from + count && t < x.size(); t++)
        sum += (double)x[t] * x[t];
    return std::sqrt(sum / count);
}

inline double peak_abs(const std::vector<float> &x)
{
    double peak = 0.0;
    for (float v : x)
        peak = std::fmax(peak, std::fabs(v));
    return peak;
}

inline bool all_finite(const std::vector<float> &x)
{
    for (float v : x)
        if (!std::isfinite(v))
            return false;
    return true;
}

/* Runs process(out, frames) in Pd-sized blocks of 64 into a vector. */
template <typename Process>
std::vector<float> render(Process process, size_t frames)
{
    std::vector<float> out(frames);
    for (size_t t = 0; t < frames; t += 64)
        process(out.data() + t, (int)std::min<size_t>(64, frames - t));
    return out;
}

} // namespace synth_test

#endif
