/* The pitch of the sound feedbacks, a drum of a set at a time: [membrane~]'s
 * `pitch` puts the (1,1) mode (timpani) or the (0,1) mode (ideal) at the
 * pitch asked on any head, [strike~]'s pitch is its (1,1) partial,
 * [sampler~] plays the nearest recorded stroke resampled to the pitch; none
 * of them makes a stroke louder or softer for its pitch; the partial finder
 * the sampler measures its recordings with. Every pitch is measured on the
 * sound itself (a DFT search around the expected frequency). */
#include <catch2/catch.hpp>

#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

extern "C" {
#include "tps_membrane.h"
#include "tps_partial.h"
#include "tps_sampler.h"
#include "tps_signal.h"
}

#include "test_synth_analysis.hpp"

using namespace synth_test;

namespace
{

const double rate_hz = 48000.0;

/* A set of timpani: the head radius of each size (inches) and a pitch in
 * its range (Papastefan, "Timpani Sizes and Ranges", Percussive Notes: 32"
 * D2-A2, 29" F2-C3, 26" Bb2-F3, 23" D3-A3, 20" F3-C4), both ends and the
 * middle. */
struct tuning {
    double size_in, pitch_hz;
};
const tuning set_of_five[] = {
    {32, 73.42},  {32, 87.31},  {32, 110.00}, {29, 87.31},  {29, 110.00},
    {29, 130.81}, {26, 116.54}, {26, 146.83}, {26, 174.61}, {23, 146.83},
    {23, 174.61}, {23, 220.00}, {20, 174.61}, {20, 220.00}, {20, 261.63},
};

double radius_of(double size_in)
{
    return 0.5 * size_in * 0.0254;
}

/* A mf legato at the beating spot (the level law's calibration stroke). */
const tps_strike mezzo_forte = {0.667, 0.0, TPS_REFERENCE_VELOCITY_MPS, TPS_REFERENCE_FORCE_N,
                                0.0};

/* 1 s of sound from 50 ms after the strike: past the attack's noise. */
std::vector<float> ringing(const std::vector<float> &out)
{
    size_t from = (size_t)(0.05 * rate_hz);
    return std::vector<float>(out.begin() + from, out.begin() + from + (size_t)rate_hz);
}

std::vector<float> struck_membrane(double radius_m, double pitch_hz,
                                   enum tps_membrane_model model = TPS_MEMBRANE_TIMPANI)
{
    tps_membrane *mb = tps_membrane_create(rate_hz);
    REQUIRE(mb != nullptr);
    tps_membrane_set_model(mb, model, nullptr);
    REQUIRE(tps_membrane_set_radius(mb, radius_m, nullptr) == 0);
    REQUIRE(tps_membrane_set_pitch(mb, pitch_hz, nullptr) == 0);
    tps_membrane_strike(mb, &mezzo_forte);
    std::vector<float> out =
        render([mb](float *o, int n) { tps_membrane_process(mb, o, n); }, 60000);
    tps_membrane_destroy(mb);
    return out;
}

std::vector<float> struck_signal(double pitch_hz)
{
    tps_signal *drum = tps_signal_create(rate_hz);
    REQUIRE(drum != nullptr);
    REQUIRE(tps_signal_set_pitch(drum, pitch_hz, nullptr) == 0);
    tps_signal_strike(drum, &mezzo_forte);
    std::vector<float> out =
        render([drum](float *o, int n) { tps_signal_process(drum, o, n); }, 60000);
    tps_signal_destroy(drum);
    return out;
}

std::string default_samples()
{
    std::string source = __FILE__;
    return source.substr(0, source.rfind("tests/unit/")) + "data/samples";
}

/* The pitch of the strongest partial within 3 % of expected_hz. */
double partial_near(const std::vector<float> &out, double expected_hz)
{
    return strongest_between(ringing(out), rate_hz, 0.97 * expected_hz, 1.03 * expected_hz);
}

double level_db(const std::vector<float> &out)
{
    return 20.0 * std::log10(peak_abs(out));
}

} // namespace

TEST_CASE("the membrane's pitch puts the (1,1) mode at the pitch asked on every drum of a set")
{
    std::ostringstream figures;
    figures << "[membrane~] pitch, size\" Hz: cents off:";
    for (const tuning &drum : set_of_five) {
        tps_membrane *mb = tps_membrane_create(rate_hz);
        tps_membrane_set_radius(mb, radius_of(drum.size_in), nullptr);
        REQUIRE(tps_membrane_set_pitch(mb, drum.pitch_hz, nullptr) == 0);
        CHECK(tps_membrane_pitch_hz(mb) == Approx(drum.pitch_hz).epsilon(1e-9));
        struct tps_membrane_mode mode = {};
        for (int k = 0; tps_membrane_mode(mb, k, &mode) == 0; k++)
            if (mode.m == 1 && mode.n == 1)
                break;
        CHECK(mode.freq_hz == Approx(drum.pitch_hz).epsilon(1e-9));
        tps_membrane_destroy(mb);
        double heard = partial_near(struck_membrane(radius_of(drum.size_in), drum.pitch_hz),
                                    drum.pitch_hz);
        INFO(drum.size_in << "\" at " << drum.pitch_hz << " Hz: heard " << heard << " Hz");
        CHECK(std::fabs(cents(heard, drum.pitch_hz)) < 1.0);
        figures << std::fixed << "  " << std::setprecision(0) << drum.size_in << "\" "
                << std::setprecision(1) << drum.pitch_hz << ": " << std::setprecision(4)
                << cents(heard, drum.pitch_hz);
    }
    WARN(figures.str());
}

TEST_CASE("in the ideal model the pitch asked is the (0,1) mode's")
{
    double heard = partial_near(struck_membrane(0.33, 110.0, TPS_MEMBRANE_IDEAL), 110.0);
    CHECK(std::fabs(cents(heard, 110.0)) < 1.0);
    tps_membrane *mb = tps_membrane_create(rate_hz);
    tps_membrane_set_model(mb, TPS_MEMBRANE_IDEAL, nullptr);
    tps_membrane_set_pitch(mb, 110.0, nullptr);
    struct tps_membrane_mode lowest;
    REQUIRE(tps_membrane_mode(mb, 0, &lowest) == 0);
    CHECK(lowest.m == 0);
    CHECK(lowest.freq_hz == Approx(110.0).epsilon(1e-9));
    tps_membrane_destroy(mb);
}

TEST_CASE("the pitch is the pedal's tension: T = S (2 pi a f / j11)^2, f rising as sqrt(T)")
{
    tps_membrane *mb = tps_membrane_create(rate_hz);
    tps_membrane_set_radius(mb, 0.33, nullptr);
    tps_membrane_set_tension(mb, 1700.0, nullptr);
    double f_1700 = tps_membrane_pitch_hz(mb);
    CHECK(f_1700 == Approx(3.831706 / (2 * M_PI * 0.33) * std::sqrt(1700.0 / 0.26)));
    tps_membrane_set_pitch(mb, 2.0 * f_1700,
                           nullptr); /* an octave up: four times the tension */
    CHECK(tps_membrane_pitch_hz(mb) == Approx(2.0 * f_1700).epsilon(1e-9));
    /* a radius change keeps the tension: the pitch moves as a real head's,
     * here twice the radius at four times 1700 N/m, f_1700 again */
    tps_membrane_set_radius(mb, 0.66, nullptr);
    CHECK(tps_membrane_pitch_hz(mb) == Approx(f_1700).epsilon(1e-9));
    tps_membrane_set_tension(mb, 1700.0, nullptr);
    CHECK(tps_membrane_pitch_hz(mb) == Approx(0.5 * f_1700).epsilon(1e-9));
    tps_membrane_destroy(mb);
}

TEST_CASE("a pitch the head cannot take is refused with the pitch it does take")
{
    tps_membrane *mb = tps_membrane_create(rate_hz);
    tp_error err;
    CHECK(tps_membrane_set_pitch(mb, 4000.0, &err) == -1); /* 1.2 MN/m on a 26" head */
    CHECK(std::string(err.msg).find("needs a tension of") != std::string::npos);
    CHECK(tps_membrane_pitch_hz(mb) < 4000.0);
    CHECK(tps_membrane_set_pitch(mb, 10.0, &err) == -1);
    CHECK(std::string(err.msg).find("expected 20..4000") != std::string::npos);
    CHECK(tps_membrane_pitch_hz(mb) == Approx(20.0));
    tps_membrane_destroy(mb);
}

TEST_CASE("the signal drum's pitch is its (1,1) partial, the pitch heard")
{
    double worst_cents = 0.0;
    for (const tuning &drum : set_of_five) {
        double heard = partial_near(struck_signal(drum.pitch_hz), drum.pitch_hz);
        CHECK(std::fabs(cents(heard, drum.pitch_hz)) < 1.0);
        worst_cents = std::fmax(worst_cents, std::fabs(cents(heard, drum.pitch_hz)));
        /* and it is the strongest partial from below the (0,1) to above the (2,1) */
        std::vector<float> tail = ringing(struck_signal(drum.pitch_hz));
        double strongest =
            strongest_between(tail, rate_hz, 0.5 * drum.pitch_hz, 1.6 * drum.pitch_hz);
        CHECK(std::fabs(cents(strongest, drum.pitch_hz)) < 1.0);
    }
    WARN("[strike~] pitch: (1,1) within " << worst_cents << " cents, the strongest partial");
}

TEST_CASE("a change of pitch leaves a stroke's level where the level law puts it")
{
    /* the law holds within 1.5 dB at any contact time (test_synth_levels.cpp);
     * a pitch moves the modes against the contact's spectrum as a contact
     * time does, and must keep the same bound */
    double law_db = tps_stroke_peak_dbfs(TPS_REFERENCE_VELOCITY_MPS, TPS_REFERENCE_FORCE_N);
    std::ostringstream figures;
    figures << "a mf stroke (law " << law_db << " dBFS), size\" Hz: membrane / signal dB:";
    for (const tuning &drum : set_of_five) {
        double membrane = level_db(struck_membrane(radius_of(drum.size_in), drum.pitch_hz));
        double signal = level_db(struck_signal(drum.pitch_hz));
        INFO(drum.size_in << "\" at " << drum.pitch_hz << " Hz: membrane " << membrane
                          << " dBFS, signal " << signal << " dBFS, law " << law_db);
        CHECK(membrane == Approx(law_db).margin(1.5));
        CHECK(signal == Approx(law_db).margin(1.5));
        figures << std::fixed << std::setprecision(0) << "  " << drum.size_in << "\" "
                << std::setprecision(1) << drum.pitch_hz << ": " << membrane - law_db << " / "
                << signal - law_db;
    }
    WARN(figures.str());
}

TEST_CASE("the partial finder finds a partial within a band, and says when there is none")
{
    std::vector<float> two(48000);
    for (size_t t = 0; t < two.size(); t++)
        two[t] = (float)(std::sin(2 * M_PI * 112.3 * t / rate_hz) +
                         0.5 * std::sin(2 * M_PI * 166.0 * t / rate_hz));
    CHECK(tps_partial_hz(two.data(), 48000, rate_hz, 110.0, 0.06) ==
          Approx(112.3).epsilon(1e-4));
    CHECK(tps_partial_hz(two.data(), 48000, rate_hz, 165.0, 0.06) ==
          Approx(166.0).epsilon(1e-4));
    CHECK(tps_partial_hz(two.data(), 48000, rate_hz, 87.3, 0.06) == -1.0); /* only rising */
    CHECK(tps_partial_hz(two.data(), 2000, rate_hz, 110.0, 0.06) == -1.0); /* too short */
    CHECK(tps_partial_hz(two.data(), 48000, rate_hz, 110.0, 0.9) == -1.0);
    CHECK(tps_partial_hz(nullptr, 48000, rate_hz, 110.0, 0.06) == -1.0);
}

TEST_CASE("the default set's recordings are measured at their (1,1) partials, near their notes")
{
    tp_error err;
    tps_sample_set *set = tps_sample_set_load(default_samples().c_str(), rate_hz, &err);
    REQUIRE(set != nullptr);
    struct tps_sample_info info;
    for (int i = 0; tps_sample_set_info(set, i, &info) == 0; i++) {
        double named_hz = tps_midi_note_hz(info.pitch);
        INFO(info.name << ": " << info.pitch_hz << " Hz, named " << named_hz);
        CHECK(std::fabs(cents(info.pitch_hz, named_hz)) < 100.0);
        if (info.velocity == 90)
            WARN(info.name << ": (1,1) at " << info.pitch_hz << " Hz, "
                           << cents(info.pitch_hz, named_hz) << " cents from its note");
    }
    tps_sample_set_destroy(set);
}

TEST_CASE("the sampler plays the nearest recording resampled to the pitch asked, at the law's "
          "level")
{
    tp_error err;
    tps_sample_set *set = tps_sample_set_load(default_samples().c_str(), rate_hz, &err);
    REQUIRE(set != nullptr);
    tps_sampler *sampler = tps_sampler_create(rate_hz);
    tps_sampler_use_set(sampler, set);
    double law_db = tps_stroke_peak_dbfs(TPS_REFERENCE_VELOCITY_MPS, TPS_REFERENCE_FORCE_N);
    double worst_cents = 0.0, lowest = 1e9, highest = -1e9;
    const struct {
        double pitch_hz;
        int nearest_note;
    } cases[] = {{73.42, 41},  {87.31, 41},  {98.00, 41},  {110.00, 45}, {123.47, 45},
                 {130.81, 50}, {146.83, 50}, {174.61, 50}, {220.00, 50}, {261.63, 50}};
    for (auto c : cases) {
        REQUIRE(tps_sampler_set_pitch(sampler, c.pitch_hz, &err) == 0);
        struct tps_sample_info info;
        tps_sample_set_info(set, tps_sample_set_choose(set, &mezzo_forte, c.pitch_hz), &info);
        CHECK(info.pitch == c.nearest_note);
        tps_sampler_clear(sampler);
        tps_sampler_strike(sampler, &mezzo_forte);
        std::vector<float> out =
            render([sampler](float *o, int n) { tps_sampler_process(sampler, o, n); }, 60000);
        double heard = partial_near(out, c.pitch_hz);
        INFO(c.pitch_hz << " Hz from " << info.name << " (" << info.pitch_hz << " Hz): heard "
                        << heard << " Hz, peak " << level_db(out) << " dBFS");
        CHECK(std::fabs(cents(heard, c.pitch_hz)) < 17.2); /* 1 % */
        CHECK(level_db(out) == Approx(law_db).margin(1.0));
        worst_cents = std::fmax(worst_cents, std::fabs(cents(heard, c.pitch_hz)));
        lowest = std::fmin(lowest, level_db(out));
        highest = std::fmax(highest, level_db(out));
    }
    WARN("[sampler~] pitch D2-C4 from the default set's F2, A2, D3: (1,1) within "
         << worst_cents << " cents; a mf stroke " << lowest << ".." << highest << " dBFS (law "
         << law_db << ")");
    tps_sampler_destroy(sampler);
}

TEST_CASE("without a pitch the sampler plays its middle recording as recorded")
{
    tp_error err;
    tps_sample_set *set = tps_sample_set_load(default_samples().c_str(), rate_hz, &err);
    REQUIRE(set != nullptr);
    int middle = tps_sample_set_choose(set, &mezzo_forte, -1.0);
    struct tps_sample_info info;
    tps_sample_set_info(set, middle, &info);
    CHECK(info.pitch == 45);
    CHECK(tps_sample_set_speed(set, middle, -1.0) == 1.0);
    CHECK(tps_sample_set_speed(set, middle, info.pitch_hz) == 1.0);
    CHECK(tps_sample_set_speed(set, middle, 2.0 * info.pitch_hz) == Approx(2.0));
    tps_sample_set_destroy(set);
}
