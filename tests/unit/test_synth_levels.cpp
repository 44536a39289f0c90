/* The level law of the synthesis library (tps_common.h) and how each sound
 * feedback keeps it: the reference strokes, the calibration stroke through
 * every unit, the law followed from pp to beyond ff, a crescendo's steps, the
 * sampler's layer switches, the membrane's spots. */
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

extern "C" {
#include "tps_render.h"
#include "tps_sampler.h"
}

#include "test_synth_events.hpp"

using namespace synth_test;

namespace
{

/* The speeds of a crescendo from below pp to beyond ff, m/s, each 3 % above
 * the one before, struck with the reference strokes' 13 N per m/s. */
std::vector<double> crescendo_mps()
{
    std::vector<double> speeds;
    for (double v = 1.0; v <= 20.0; v *= 1.03)
        speeds.push_back(v);
    return speeds;
}

double newtons_for(double velocity_mps)
{
    return velocity_mps * TPS_REFERENCE_FORCE_N / TPS_REFERENCE_VELOCITY_MPS;
}

std::string default_samples()
{
    std::string source = __FILE__;
    return source.substr(0, source.rfind("tests/unit/")) + "data/samples";
}

/* Each stroke's peak, dBFS, through one sound feedback at its defaults. */
std::vector<double> peaks_dbfs(enum tps_sound sound,
                               const std::vector<tps_render_event> &strokes)
{
    tps_render_options options;
    tps_render_options_default(&options);
    options.sound = sound;
    std::snprintf(options.samples_path, sizeof options.samples_path, "%s",
                  default_samples().c_str());
    std::vector<double> peaks(strokes.size());
    tp_error err;
    REQUIRE(tps_render_stroke_peaks(strokes.data(), strokes.size(), &options, 0.5, peaks.data(),
                                    &err) == 0);
    for (double &peak : peaks)
        peak = 20.0 * std::log10(peak);
    return peaks;
}

std::vector<tps_render_event> at_the_beating_spot(const std::vector<double> &speeds)
{
    std::vector<tps_render_event> strokes;
    for (double v : speeds)
        strokes.push_back(impact_at(0.0, 0.667, 0.0, v, newtons_for(v), 0.0));
    return strokes;
}

const enum tps_sound every_sound[] = {TPS_SOUND_MODAL, TPS_SOUND_SIGNAL, TPS_SOUND_SAMPLE};

} // namespace

TEST_CASE("the level law passes through its three reference strokes")
{
    CHECK(tps_stroke_peak_dbfs(TPS_SOFT_STROKE_MPS, TPS_SOFT_STROKE_N) ==
          Approx(TPS_SOFT_STROKE_PEAK_DBFS).margin(1e-9));
    CHECK(tps_stroke_peak_dbfs(TPS_FF_STROKE_MPS, TPS_FF_STROKE_N) ==
          Approx(TPS_FF_STROKE_PEAK_DBFS).margin(1e-9));
    CHECK(tps_stroke_peak_dbfs(TPS_LOUD_STROKE_MPS, TPS_LOUD_STROKE_N) ==
          Approx(TPS_LOUD_STROKE_PEAK_DBFS).margin(1e-9));
    /* a mf legato, the calibration stroke, and the exponents either side of ff */
    CHECK(tps_stroke_peak_dbfs(TPS_REFERENCE_VELOCITY_MPS, TPS_REFERENCE_FORCE_N) ==
          Approx(-25.5).margin(0.05));
    CHECK(tps_level_exponent(10.0) == Approx(1.50).margin(0.005));
    CHECK(tps_level_exponent(50.0) == Approx(0.75).margin(0.005));
    /* speed and force count alike; no stroke, no sound */
    CHECK(tps_stroke_peak(2.0, 100.0) == Approx(tps_stroke_peak(100.0, 2.0)));
    CHECK(tps_stroke_peak(0.0, 50.0) == 0.0);
    CHECK(tps_stroke_peak(4.0, NAN) == 0.0);
}

TEST_CASE("every sound feedback plays the calibration stroke at the law's level within 0.25 dB")
{
    std::vector<tps_render_event> calibration =
        at_the_beating_spot({TPS_REFERENCE_VELOCITY_MPS});
    double law = tps_stroke_peak_dbfs(TPS_REFERENCE_VELOCITY_MPS, TPS_REFERENCE_FORCE_N);
    for (enum tps_sound sound : every_sound) {
        INFO("sound " << sound);
        CHECK(peaks_dbfs(sound, calibration)[0] == Approx(law).margin(0.25));
    }
}

TEST_CASE("at the beating spot every sound feedback follows the law within 1.5 dB from 1 to "
          "20 m/s, whatever the contact time")
{
    std::vector<double> speeds = crescendo_mps();
    for (enum tps_sound sound : every_sound) {
        std::vector<tps_render_event> strokes = at_the_beating_spot(speeds);
        for (double contact_ms : {0.0, 2.5, 6.0}) { /* from the speed, or as reported */
            for (tps_render_event &stroke : strokes)
                stroke.contact_ms = contact_ms;
            std::vector<double> peaks = peaks_dbfs(sound, strokes);
            for (size_t i = 0; i < speeds.size(); i++) {
                INFO("sound " << sound << " at " << speeds[i] << " m/s, contact "
                              << contact_ms);
                CHECK(peaks[i] ==
                      Approx(tps_stroke_peak_dbfs(speeds[i], newtons_for(speeds[i])))
                          .margin(1.5));
            }
        }
    }
}

TEST_CASE("a crescendo in 3 % steps of speed rises at every step, by no more than the law's "
          "step plus 0.5 dB, in every sound feedback")
{
    std::vector<double> speeds = crescendo_mps();
    for (enum tps_sound sound : every_sound) {
        std::vector<double> peaks = peaks_dbfs(sound, at_the_beating_spot(speeds));
        for (size_t i = 1; i < speeds.size(); i++) {
            double law_step = tps_stroke_peak_dbfs(speeds[i], newtons_for(speeds[i])) -
                              tps_stroke_peak_dbfs(speeds[i - 1], newtons_for(speeds[i - 1]));
            INFO("sound " << sound << " from " << speeds[i - 1] << " to " << speeds[i]
                          << " m/s");
            CHECK(peaks[i] > peaks[i - 1]);
            CHECK(peaks[i] - peaks[i - 1] < law_step + 0.5);
        }
    }
}

TEST_CASE("the sampler switches velocity layers without a step in level: each layer is leveled "
          "to its own stroke")
{
    std::vector<double> speeds = crescendo_mps();
    std::vector<tps_render_event> strokes = at_the_beating_spot(speeds);
    std::vector<double> sampler = peaks_dbfs(TPS_SOUND_SAMPLE, strokes);
    tps_sample_set *set = tps_sample_set_load(default_samples().c_str(), 48000.0, nullptr);
    REQUIRE(set != nullptr);
    int switches = 0, previous_layer = -1;
    for (size_t i = 0; i < strokes.size(); i++) {
        tps_strike hit = {strokes[i].r, strokes[i].theta_rad, strokes[i].velocity_mps,
                          strokes[i].force_n, 0.0};
        tps_sample_info info;
        tps_sample_set_info(set, tps_sample_set_choose(set, &hit, -1.0), &info);
        double law = tps_stroke_peak_dbfs(speeds[i], newtons_for(speeds[i]));
        INFO("at " << speeds[i] << " m/s, layer v" << info.velocity);
        CHECK(sampler[i] == Approx(law).margin(0.05));
        switches += previous_layer >= 0 && info.velocity != previous_layer;
        previous_layer = info.velocity;
    }
    CHECK(switches == 3); /* v30 -> v60 -> v90 -> v120 */
    tps_sample_set_destroy(set);
    /* the sampler's span from 1.5 to 8.5 m/s is the membrane's within 1 dB */
    std::vector<tps_render_event> ends = at_the_beating_spot({1.5, 8.5});
    std::vector<double> modal = peaks_dbfs(TPS_SOUND_MODAL, ends),
                        sampled = peaks_dbfs(TPS_SOUND_SAMPLE, ends);
    CHECK(sampled[1] - sampled[0] == Approx(modal[1] - modal[0]).margin(1.0));
}

TEST_CASE("the membrane struck nearer the centre is at most 3.5 dB louder than at the beating "
          "spot (its m = 0 modes start together), and softer towards the rim")
{
    std::vector<tps_render_event> strokes;
    for (double r : {0.0, 0.2, 0.4, 0.667, 0.8, 0.9})
        strokes.push_back(impact_at(0.0, r, 0.2, 8.5, newtons_for(8.5), 0.0));
    std::vector<double> peaks = peaks_dbfs(TPS_SOUND_MODAL, strokes);
    double spot = peaks[3];
    for (int i = 0; i < 3; i++)
        CHECK(peaks[i] < spot + 3.5);
    CHECK(peaks[4] < spot);
    CHECK(peaks[5] < peaks[4] - 2.0);
}
