/* The synthesis library under extreme input, without Pd: NaN, infinite,
 * huge and tiny parameters and sample rates, floods of strikes (10 000 in
 * one block, and per block over seconds), strikes while the modes change.
 * In: the tps_membrane, tps_signal and tps_bessel APIs. Out: checks that bad
 * values are refused or clamped as documented, never reach the output, that
 * the output stays under the stated ceilings and that a flood costs a
 * bounded factor of one strike per block. */
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

extern "C" {
#include "tps_bessel.h"
#include "tps_membrane.h"
#include "tps_signal.h"
}

#include "test_synth_analysis.hpp"

using namespace synth_test;

namespace
{

const double rate_hz = 48000.0;
const double non_numbers[] = {NAN, INFINITY, -INFINITY};
const tps_strike loudest = {0.5, 0.3, 50.0, TPS_MAX_FORCE_N, 0.0};
const tps_strike mezzo_forte = {0.667, 0.3, 4.0, TPS_REFERENCE_FORCE_N, 0.0};

std::vector<float> run_membrane(tps_membrane *mb, size_t frames)
{
    return render([mb](float *out, int n) { tps_membrane_process(mb, out, n); }, frames);
}

std::vector<float> run_signal(tps_signal *drum, size_t frames)
{
    return render([drum](float *out, int n) { tps_signal_process(drum, out, n); }, frames);
}

struct mode_snapshot {
    int count;
    double freq_hz, t60_s;
};

mode_snapshot snapshot(const tps_membrane *mb)
{
    struct tps_membrane_mode mode;
    REQUIRE(tps_membrane_mode(mb, 0, &mode) == 0);
    return {tps_membrane_mode_count(mb), mode.freq_hz, mode.t60_s};
}

/* Seconds per call of `block` (the best of `repeats` runs of `blocks` calls:
 * the least disturbed by other work on the machine). */
template <typename Block>
double seconds_per_block(Block block, int blocks, int repeats)
{
    double best = 1e9;
    for (int r = 0; r < repeats; r++) {
        auto start = std::chrono::steady_clock::now();
        for (int b = 0; b < blocks; b++)
            block(b);
        double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        best = std::min(best, s / blocks);
    }
    return best;
}

} // namespace

TEST_CASE("sample rates outside 1 kHz..768 kHz, NaN or infinite, are clamped and flagged")
{
    int clamped = 0;
    CHECK(tps_rate_clamp(44100.0, &clamped) == 44100.0);
    CHECK(clamped == 0);
    CHECK(tps_rate_clamp(750.0, &clamped) == TPS_MIN_RATE_HZ);
    CHECK(clamped == 1);
    CHECK(tps_rate_clamp(1.536e6, &clamped) == TPS_MAX_RATE_HZ);
    CHECK(clamped == 1);
    for (double bad : {(double)NAN, (double)INFINITY, -(double)INFINITY, 0.0, -48000.0}) {
        double rate = tps_rate_clamp(bad, &clamped);
        CHECK(std::isfinite(rate));
        CHECK(rate >= TPS_MIN_RATE_HZ);
        CHECK(clamped == 1);
    }
    for (double bad : {(double)NAN, (double)INFINITY, 0.0, 1e12}) {
        tps_membrane *mb = tps_membrane_create(bad);
        tps_signal *drum = tps_signal_create(bad);
        CHECK(std::isfinite(tps_membrane_sample_rate(mb)));
        CHECK(std::isfinite(tps_signal_sample_rate(drum)));
        tps_membrane_strike(mb, &mezzo_forte);
        tps_signal_strike(drum, &mezzo_forte);
        CHECK(all_finite(run_membrane(mb, 4800)));
        CHECK(all_finite(run_signal(drum, 4800)));
        tps_membrane_destroy(mb);
        tps_signal_destroy(drum);
    }
}

TEST_CASE("clamping: NaN and infinities fall back, a bound as a float sends it is no error")
{
    int clamped = 0;
    CHECK(tps_clamp(NAN, 0.0, 1.0, 0.25, &clamped) == 0.25);
    CHECK(clamped == 1);
    CHECK(tps_clamp(-INFINITY, 0.0, 1.0, 0.25, &clamped) == 0.25);
    CHECK(clamped == 1);
    CHECK(tps_clamp((double)0.01f, 0.01, 60.0, 1.0, &clamped) == 0.01); /* Pd's 0.01 */
    CHECK(clamped == 0);
    CHECK(tps_clamp(0.0099, 0.01, 60.0, 1.0, &clamped) == 0.01);
    CHECK(clamped == 1);
    CHECK(tps_contact_setting(0.0, &clamped) == 0.0);
    CHECK(clamped == 0);
    for (double bad : {(double)NAN, (double)INFINITY, -(double)INFINITY}) {
        CHECK(tps_contact_setting(bad, &clamped) == 0.0);
        CHECK(clamped == 1);
    }
    CHECK(tps_contact_setting(-3.0, &clamped) == 0.1);
    CHECK(tps_contact_setting(1e9, &clamped) == 50.0);
    CHECK(tps_strike_in_range(&mezzo_forte) == 1);
    CHECK(tps_strike_in_range(&loudest) == 1);
    for (double bad : non_numbers) {
        tps_strike hits[] = {{bad, 0.3, 4.0, 50.0, 0.0},
                             {0.5, bad, 4.0, 50.0, 0.0},
                             {0.5, 0.3, bad, 50.0, 0.0},
                             {0.5, 0.3, 4.0, bad, 0.0}};
        for (auto &hit : hits)
            CHECK(tps_strike_in_range(&hit) == 0);
    }
}

TEST_CASE("the Bessel table matches jn() within 1e-6 over every order it holds")
{
    tps_bessel_table table;
    REQUIRE(tps_bessel_table_build(&table, 60, 80.0) == 0);
    double worst = 0.0;
    for (int m = 0; m <= 60; m++)
        for (double x = 0.0; x <= 80.0; x += 0.0371)
            worst = std::max(worst, std::fabs(tps_bessel_table_j(&table, m, x) - jn(m, x)));
    CHECK(worst < 1e-6);
    tps_bessel_table_free(&table);
    CHECK(tps_bessel_table_build(&table, -1, 10.0) == -1);
    CHECK(tps_bessel_table_build(&table, 4, NAN) == -1);
    CHECK(tps_bessel_table_build(&table, 4, INFINITY) == -1);
    CHECK(table.values == nullptr);
}

TEST_CASE("NaN or infinite membrane parameters are refused, keep the previous value, stay out "
          "of the output")
{
    typedef int (*setter)(tps_membrane *, double, tp_error *);
    struct {
        const char *name;
        setter set;
    } setters[] = {
        {"radius", tps_membrane_set_radius},   {"tension", tps_membrane_set_tension},
        {"density", tps_membrane_set_density}, {"mass", tps_membrane_set_mass},
        {"modes", tps_membrane_set_modes},     {"resonance", tps_membrane_set_resonance},
        {"pitch", tps_membrane_set_pitch}};
    tps_membrane *mb = tps_membrane_create(rate_hz);
    for (auto &s : setters) {
        for (double bad : non_numbers) {
            mode_snapshot before = snapshot(mb);
            tp_error err;
            INFO(s.name << " " << bad);
            CHECK(s.set(mb, bad, &err) == -1);
            CHECK(std::string(err.msg).find(s.name) != std::string::npos);
            CHECK(std::string(err.msg).find("expected") != std::string::npos);
            mode_snapshot after = snapshot(mb);
            CHECK(after.count == before.count);
            CHECK(after.freq_hz == before.freq_hz);
            CHECK(after.t60_s == before.t60_s);
        }
    }
    tps_membrane_strike(mb, &mezzo_forte);
    std::vector<float> out = run_membrane(mb, 9600);
    CHECK(all_finite(out));
    CHECK(peak_abs(out) > 0.02); /* the law's -25.6 dBFS */
    tps_membrane_destroy(mb);
}

TEST_CASE("strikes whose every field is NaN or infinite give finite sound or none")
{
    tps_membrane *mb = tps_membrane_create(rate_hz);
    tps_signal *drum = tps_signal_create(rate_hz);
    for (double bad : non_numbers) {
        tps_strike hits[] = {{bad, bad, bad, bad, bad},  {0.5, bad, 4.0, 50.0, 0.0},
                             {0.5, 0.3, bad, 50.0, 0.0}, {0.5, 0.3, 4.0, bad, 0.0},
                             {0.5, 0.3, 4.0, 50.0, bad}, {bad, 0.3, 4.0, 50.0, 0.0}};
        for (auto &hit : hits) {
            tps_membrane_strike(mb, &hit);
            tps_signal_strike(drum, &hit);
            CHECK(all_finite(run_membrane(mb, 256)));
            CHECK(all_finite(run_signal(drum, 256)));
        }
    }
    tps_membrane_destroy(mb);
    tps_signal_destroy(drum);
}

TEST_CASE("membrane parameters at their extremes give finite output under the stated ceiling")
{
    struct {
        double radius_m, tension_npm, density_kgpm2, resonance_s, modes, rate_hz;
    } cases[] = {
        {5.0, 1.0, 100.0, 120.0, 64, rate_hz},      /* f_11 near 0.01 Hz, ringing for minutes */
        {0.01, 1e6, 0.001, 0.01, 64, rate_hz},      /* every mode far above Nyquist */
        {0.01, 1e6, 0.001, 120.0, 1, 1000.0},       /* one mode at the lowest rate */
        {5.0, 1e6, 0.001, 0.01, 64, 768000.0},      /* the highest rate */
        {0.33, 1700.0, 0.26, 120.0, 4096, rate_hz}, /* every mode, longest ring */
        {1e-30, 1e30, 1e-30, 1e30, 1e30, 1e30},     /* far beyond every range */
        {-1e30, -1e30, -1e30, -1e30, -1e30, -1e30}};
    for (auto &c : cases) {
        tps_membrane *mb = tps_membrane_create(c.rate_hz);
        tps_membrane_set_radius(mb, c.radius_m, nullptr);
        tps_membrane_set_tension(mb, c.tension_npm, nullptr);
        tps_membrane_set_density(mb, c.density_kgpm2, nullptr);
        tps_membrane_set_resonance(mb, c.resonance_s, nullptr);
        tps_membrane_set_modes(mb, c.modes, nullptr);
        for (int i = 0; i < 4; i++)
            tps_membrane_strike(mb, &loudest);
        std::vector<float> out = run_membrane(mb, 9600);
        INFO("radius " << c.radius_m << " modes " << c.modes << " rate " << c.rate_hz);
        CHECK(all_finite(out));
        CHECK(peak_abs(out) < TPS_MEMBRANE_MODE_CEILING * tps_membrane_mode_count(mb));
        tps_membrane_destroy(mb);
    }
}

TEST_CASE(
    "strikes beyond four per block merge into one: forces added, at the strongest's position")
{
    tps_strike first = {0.2, 0.0, 3.0, 10.0, 0.0};
    tps_strike weak = {0.9, 1.0, 2.0, 5.0, 0.0}, strong = {0.6, 2.0, 7.0, 30.0, 0.0};
    tps_membrane *flooded = tps_membrane_create(rate_hz),
                 *direct = tps_membrane_create(rate_hz);
    for (int i = 0; i < TPS_MEMBRANE_STRIKES_PER_BLOCK; i++) {
        tps_membrane_strike(flooded, &first);
        tps_membrane_strike(direct, &first);
    }
    tps_membrane_strike(flooded, &weak);
    tps_membrane_strike(flooded, &strong);
    tps_membrane_strike(flooded, &weak);
    tps_strike merged = strong;
    merged.force_n = 5.0 + 30.0 + 5.0;
    tps_membrane_process(direct, nullptr, 0); /* a new block: the budget is back */
    tps_membrane_strike(direct, &merged);
    std::vector<float> a = run_membrane(flooded, 4800), b = run_membrane(direct, 4800);
    REQUIRE(peak_abs(a) > 0.01);
    for (size_t t = 0; t < a.size(); t++)
        REQUIRE(a[t] == Approx(b[t]).margin(1e-6 * peak_abs(a)));
    tps_membrane_destroy(flooded);
    tps_membrane_destroy(direct);
}

TEST_CASE("10 000 membrane strikes in one block cost a bounded factor of one strike per block")
{
    tps_membrane *mb = tps_membrane_create(rate_hz);
    tps_membrane_set_modes(mb, 1024, nullptr);
    float block[64];
    tps_strike hit = mezzo_forte;
    double normal_s = seconds_per_block(
        [&](int b) {
            hit.r = 0.1 + 0.08 * (b % 10);
            tps_membrane_strike(mb, &hit);
            tps_membrane_process(mb, block, 64);
        },
        100, 5);
    double flood_s = seconds_per_block(
        [&](int b) {
            for (int i = 0; i < 10000; i++) {
                hit.r = 0.1 + 0.08 * ((b + i) % 10);
                tps_membrane_strike(mb, &hit);
            }
            tps_membrane_process(mb, block, 64);
        },
        20, 5);
    double ratio = flood_s / normal_s;
    INFO("one strike per block " << normal_s * 1e6 << " us, 10 000: " << flood_s * 1e6
                                 << " us, ratio " << ratio);
    /* the budget's passes and the merged one, with room for a noisy machine */
    CHECK(ratio < 3.0 * (TPS_MEMBRANE_STRIKES_PER_BLOCK + 1));
    tps_membrane_destroy(mb);
}

TEST_CASE("10 000 loudest strikes per block for 3 s keep every mode under the ceiling; "
          "cleared, it is as new")
{
    /* a huge, slack head: its modes turn so slowly that the strikes add up */
    tps_membrane *mb = tps_membrane_create(rate_hz);
    tps_membrane_set_radius(mb, 5.0, nullptr);
    tps_membrane_set_tension(mb, 1.0, nullptr);
    tps_membrane_set_resonance(mb, 120.0, nullptr);
    float block[64];
    bool finite = true;
    double peak = 0.0;
    for (int b = 0; b < 3 * 750; b++) {
        tps_strike hit = loudest;
        for (int i = 0; i < 10000; i++) {
            hit.r = 0.05 + 0.09 * ((b + i) % 10);
            tps_membrane_strike(mb, &hit);
        }
        tps_membrane_process(mb, block, 64);
        for (float v : block) {
            finite = finite && std::isfinite(v);
            peak = std::max(peak, (double)std::fabs(v));
        }
    }
    CHECK(finite);
    double loudest_mode = 0.0;
    for (int k = 0; k < tps_membrane_mode_count(mb); k++)
        loudest_mode = std::max(loudest_mode, tps_membrane_mode_level(mb, k));
    CHECK(loudest_mode <= TPS_MEMBRANE_MODE_CEILING * (1.0 + 1e-5));
    CHECK(loudest_mode > 0.5 * TPS_MEMBRANE_MODE_CEILING); /* the flood did reach it */
    CHECK(peak < TPS_MEMBRANE_MODE_CEILING * tps_membrane_mode_count(mb));
    /* cleared, it sounds as a fresh membrane does */
    tps_membrane_clear(mb);
    tps_membrane *fresh = tps_membrane_create(rate_hz);
    tps_membrane_set_radius(fresh, 5.0, nullptr);
    tps_membrane_set_tension(fresh, 1.0, nullptr);
    tps_membrane_set_resonance(fresh, 120.0, nullptr);
    tps_membrane_strike(mb, &mezzo_forte);
    tps_membrane_strike(fresh, &mezzo_forte);
    CHECK(run_membrane(mb, 4800) == run_membrane(fresh, 4800));
    tps_membrane_destroy(fresh);
    tps_membrane_destroy(mb);
}

TEST_CASE("strikes while the mode count and the model change stay finite and keep sounding")
{
    tps_membrane *mb = tps_membrane_create(rate_hz);
    const double counts[] = {1, TPS_MEMBRANE_MAX_MODES, 7, 1e9, 300, 0, 64};
    bool finite = true;
    for (int i = 0; i < 14; i++) {
        tps_membrane_strike(mb, &mezzo_forte);
        tps_membrane_set_modes(mb, counts[i % 7], nullptr);
        tps_membrane_strike(mb, &loudest);
        tps_membrane_set_model(mb, i % 2 ? TPS_MEMBRANE_IDEAL : TPS_MEMBRANE_TIMPANI, nullptr);
        finite = finite && all_finite(run_membrane(mb, 128));
    }
    CHECK(finite);
    std::vector<float> out = run_membrane(mb, 4800);
    CHECK(all_finite(out));
    CHECK(peak_abs(out) > 0.01);
    tps_membrane_destroy(mb);
}

TEST_CASE("NaN or infinite signal drum parameters are refused and leave its sound as it was")
{
    typedef int (*setter)(tps_signal *, double, tp_error *);
    struct {
        const char *name;
        setter set;
        double good;
    } setters[] = {{"pitch", tps_signal_set_pitch, 210.0},
                   {"decay", tps_signal_set_decay, 1.5},
                   {"brightness", tps_signal_set_brightness, 0.8}};
    tps_signal *drum = tps_signal_create(rate_hz), *reference = tps_signal_create(rate_hz);
    for (auto &s : setters) {
        s.set(drum, s.good, nullptr);
        s.set(reference, s.good, nullptr);
        for (double bad : non_numbers) {
            tp_error err;
            INFO(s.name << " " << bad);
            CHECK(s.set(drum, bad, &err) == -1);
            CHECK(std::string(err.msg).find(s.name) != std::string::npos);
        }
    }
    CHECK(tps_signal_partial_hz(drum, 1) == 210.0);
    tps_signal_strike(drum, &mezzo_forte);
    tps_signal_strike(reference, &mezzo_forte);
    std::vector<float> a = run_signal(drum, 4800), b = run_signal(reference, 4800);
    CHECK(a == b);
    /* and a drum made like it at another rate keeps those parameters */
    tps_signal *resampled = tps_signal_create_like(drum, 96000.0);
    CHECK(tps_signal_partial_hz(resampled, 1) == 210.0);
    CHECK(tps_signal_sample_rate(resampled) == 96000.0);
    tps_signal_destroy(resampled);
    tps_signal_destroy(drum);
    tps_signal_destroy(reference);
}

TEST_CASE(
    "signal drum extremes and 10 000 loudest strikes per block stay finite under the ceiling")
{
    struct {
        double pitch_hz, decay_s, brightness, rate_hz;
    } cases[] = {{20.0, 60.0, 1.0, rate_hz},  {4000.0, 60.0, 1.0, rate_hz},
                 {4000.0, 0.01, 0.0, 1000.0}, {20.0, 60.0, 1.0, 768000.0},
                 {1e30, 1e30, 1e30, 1e30},    {-1e30, -1e30, -1e30, -1e30}};
    const double ceiling = TPS_SIGNAL_PARTIALS * TPS_SIGNAL_PARTIAL_CEILING;
    for (auto &c : cases) {
        tps_signal *drum = tps_signal_create(c.rate_hz);
        tps_signal_set_pitch(drum, c.pitch_hz, nullptr);
        tps_signal_set_decay(drum, c.decay_s, nullptr);
        tps_signal_set_brightness(drum, c.brightness, nullptr);
        float block[64];
        bool finite = true;
        double peak = 0.0;
        for (int b = 0; b < 3 * 750; b++) {
            for (int i = 0; i < 10000; i++)
                tps_signal_strike(drum, &loudest);
            tps_signal_process(drum, block, 64);
            for (float v : block) {
                finite = finite && std::isfinite(v);
                peak = std::max(peak, (double)std::fabs(v));
            }
        }
        INFO("pitch " << c.pitch_hz << " decay " << c.decay_s << " rate " << c.rate_hz
                      << ": peak " << peak);
        CHECK(finite);
        CHECK(peak < ceiling);
        tps_signal_destroy(drum);
    }
}

TEST_CASE(
    "10 000 signal drum strikes in one block cost a bounded factor of one strike per block")
{
    tps_signal *drum = tps_signal_create(rate_hz);
    float block[64];
    double normal_s = seconds_per_block(
        [&](int) {
            tps_signal_strike(drum, &mezzo_forte);
            tps_signal_process(drum, block, 64);
        },
        2000, 5);
    double flood_s = seconds_per_block(
        [&](int) {
            for (int i = 0; i < 10000; i++)
                tps_signal_strike(drum, &mezzo_forte);
            tps_signal_process(drum, block, 64);
        },
        50, 5);
    INFO("one strike per block " << normal_s * 1e6 << " us, 10 000: " << flood_s * 1e6
                                 << " us");
    /* a copy per strike: 10 000 of them cost less than 100 blocks of sound */
    CHECK(flood_s / normal_s < 100.0);
    tps_signal_destroy(drum);
}
