/* The sample player of the synthesis library ([sampler~]'s core), tested
 * without Pd on a sample set written here: layers from file names, layer
 * choice, resampling, overlapping strokes, bad files and floods. */
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

extern "C" {
#include <sndfile.h>
#include <sys/stat.h>
#include "tps_sampler.h"
}

#include "test_synth_analysis.hpp"

using namespace synth_test;

namespace
{

/* A mono 16-bit WAV of `frames` samples of a sine at freq_hz. */
void write_wav(const std::string &path, int rate_hz, int frames, double freq_hz, double level)
{
    SF_INFO info = {};
    info.samplerate = rate_hz;
    info.channels = 1;
    info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
    SNDFILE *file = sf_open(path.c_str(), SFM_WRITE, &info);
    REQUIRE(file != nullptr);
    std::vector<float> data(frames);
    for (int t = 0; t < frames; t++)
        data[t] = (float)(level * std::sin(2.0 * M_PI * freq_hz * t / rate_hz));
    sf_writef_float(file, data.data(), frames);
    sf_close(file);
}

/* A mono 32-bit float WAV holding exactly `data`. */
void write_float_wav(const std::string &path, const std::vector<float> &data)
{
    SF_INFO info = {};
    info.samplerate = 48000;
    info.channels = 1;
    info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
    SNDFILE *file = sf_open(path.c_str(), SFM_WRITE, &info);
    REQUIRE(file != nullptr);
    sf_writef_float(file, data.data(), (sf_count_t)data.size());
    sf_close(file);
}

struct sample_dir {
    std::string path;
    sample_dir()
    {
        char name[] = "/tmp/tps-samples-XXXXXX";
        REQUIRE(mkdtemp(name) != nullptr);
        path = name;
    }
    ~sample_dir()
    {
        std::system(("rm -rf '" + path + "'").c_str());
    }
    std::string file(const std::string &name) const
    {
        return path + "/" + name;
    }
};

/* The file a strike plays at the pitch of MIDI note `note` (< 0: the set's middle). */
std::string chosen(const tps_sample_set *set, double r, double velocity_mps, double note)
{
    tps_strike hit = {r, 0.0, velocity_mps, 20.0, 0.0};
    struct tps_sample_info info;
    double pitch_hz = note < 0 ? -1.0 : tps_midi_note_hz(note);
    REQUIRE(tps_sample_set_info(set, tps_sample_set_choose(set, &hit, pitch_hz), &info) == 0);
    return info.name;
}

/* The measured pitch of the set's files named as MIDI note `note`. */
double recorded_pitch_hz(const tps_sample_set *set, int note)
{
    struct tps_sample_info info;
    for (int i = 0; tps_sample_set_info(set, i, &info) == 0; i++)
        if (info.pitch == note)
            return info.pitch_hz;
    FAIL("no sample of note " << note);
    return 0.0;
}

} // namespace

TEST_CASE("sample file names name their velocity, pitch and location layers")
{
    struct tps_sample_info info;
    tps_sample_name_layers("timpani-p45-v100-rim.flac", &info);
    CHECK(info.velocity == 100);
    CHECK(info.pitch == 45);
    CHECK(info.location == TPS_LAYER_RIM);
    tps_sample_name_layers("my_stroke-one_third-v7.wav", &info);
    CHECK(info.velocity == 7);
    CHECK(info.pitch == -1);
    CHECK(info.location == TPS_LAYER_ONE_THIRD);
    tps_sample_name_layers("hit.ogg", &info);
    CHECK(info.velocity == 64);
    CHECK(info.location == TPS_LAYER_ANY);
}

TEST_CASE("the sampler picks the pitch, then the location, then the nearest velocity layer")
{
    sample_dir dir;
    for (const char *name :
         {"t-p41-v030.wav", "t-p41-v100.wav", "t-p45-v030-rim.wav", "t-p45-v030-centre.wav",
          "t-p45-v110-centre.wav", "t-p50-v064.wav"})
        write_wav(dir.file(name), 48000, 480, 200.0, 0.5);
    tp_error err;
    tps_sample_set *set = tps_sample_set_load(dir.path.c_str(), 48000.0, &err);
    REQUIRE(set != nullptr);
    REQUIRE(tps_sample_set_count(set) == 6);
    /* 127 v / 10 m/s: 2 m/s is velocity 25, 8 m/s is 102 */
    CHECK(chosen(set, 0.667, 2.0, 41) == "t-p41-v030.wav");
    CHECK(chosen(set, 0.667, 8.0, 41) == "t-p41-v100.wav");
    CHECK(chosen(set, 0.667, 8.0, 42) == "t-p41-v100.wav");
    CHECK(chosen(set, 0.9, 2.0, 45) == "t-p45-v030-rim.wav");
    CHECK(chosen(set, 0.1, 2.0, 45) == "t-p45-v030-centre.wav");
    CHECK(chosen(set, 0.1, 9.0, 45) == "t-p45-v110-centre.wav");
    CHECK(chosen(set, 0.9, 9.0, 45) == "t-p45-v030-rim.wav"); /* location before velocity */
    CHECK(chosen(set, 0.667, 4.0, -1).find("t-p45") == 0);    /* the middle pitch */
    CHECK(chosen(set, 0.667, 4.0, 60) == "t-p50-v064.wav");
    tps_sample_set_destroy(set);
}

TEST_CASE("samples at another rate are resampled when loaded")
{
    sample_dir dir;
    write_wav(dir.file("low-rate.wav"), 24000, 24000, 440.0, 0.5);
    tps_sample_set *set =
        tps_sample_set_load(dir.file("low-rate.wav").c_str(), 48000.0, nullptr);
    REQUIRE(set != nullptr);
    struct tps_sample_info info;
    tps_sample_set_info(set, 0, &info);
    CHECK(info.frames == 48000);
    tps_sampler *sampler = tps_sampler_create(48000.0);
    tps_sampler_use_set(sampler, set);
    tps_strike hit = {0.5, 0.0, 4.0, TPS_REFERENCE_FORCE_N, 0.0};
    tps_sampler_strike(sampler, &hit);
    std::vector<float> out =
        render([sampler](float *o, int n) { tps_sampler_process(sampler, o, n); }, 48000);
    CHECK(peak_between(out, 48000.0, 430.0, 450.0) == Approx(440.0).epsilon(1e-3));
    /* played at the level law's peak for the stroke, whatever the file's level */
    CHECK(peak_abs(out) == Approx(tps_stroke_peak(4.0, TPS_REFERENCE_FORCE_N)).epsilon(0.01));
    tps_sampler_destroy(sampler);
}

TEST_CASE("eight overlapping strokes all sound, each at the level law's peak for its force")
{
    sample_dir dir;
    write_wav(dir.file("one.wav"), 48000, 48000, 300.0, 0.25);
    tps_sampler *sampler = tps_sampler_create(48000.0);
    tps_sampler_use_set(sampler, tps_sample_set_load(dir.path.c_str(), 48000.0, nullptr));
    REQUIRE(tps_sampler_set(sampler) != nullptr);
    std::vector<float> out(48000 + 8 * 640, 0.0f);
    for (int i = 0; i < 8; i++) {
        tps_strike hit = {0.5, 0.0, 4.0, 5.0 * (i + 1), 0.0};
        tps_sampler_strike(sampler, &hit);
        tps_sampler_process(sampler, out.data() + 640 * i, 640);
    }
    tps_sampler_process(sampler, out.data() + 8 * 640, 48000);
    for (size_t t = 0; t < out.size(); t += 97) {
        double expected = 0.0;
        for (int i = 0; i < 8; i++) {
            long local = (long)t - 640 * i;
            if (local >= 0 && local < 48000)
                expected += tps_stroke_peak(4.0, 5.0 * (i + 1)) *
                            std::sin(2.0 * M_PI * 300.0 * local / 48000.0);
        }
        REQUIRE(out[t] == Approx(expected).margin(1e-4));
    }
    tps_sampler_destroy(sampler);
}

TEST_CASE("a missing path or unreadable files give an error; readable ones still load")
{
    tp_error err;
    CHECK(tps_sample_set_load("/nonexistent/samples", 48000.0, &err) == nullptr);
    CHECK(std::string(err.file) == "/nonexistent/samples");
    sample_dir dir;
    std::FILE *junk = std::fopen(dir.file("broken.wav").c_str(), "w");
    std::fputs("not a sound file", junk);
    std::fclose(junk);
    CHECK(tps_sample_set_load(dir.path.c_str(), 48000.0, &err) == nullptr);
    CHECK(std::string(err.file).find("broken.wav") != std::string::npos);
    CHECK(tps_sample_set_load(dir.file("broken.wav").c_str(), 48000.0, &err) == nullptr);
    write_wav(dir.file("good.wav"), 48000, 100, 100.0, 0.5);
    tps_sample_set *set = tps_sample_set_load(dir.path.c_str(), 48000.0, &err);
    REQUIRE(set != nullptr);
    CHECK(tps_sample_set_count(set) == 1);
    tps_sample_set_destroy(set);
    tps_sampler *sampler = tps_sampler_create(48000.0);
    tps_strike hit = {0.5, 0.0, 4.0, 20.0, 0.0};
    tps_sampler_strike(sampler, &hit); /* no set: silence, no crash */
    float block[64];
    tps_sampler_process(sampler, block, 64);
    CHECK(block[10] == 0.0f);
    tps_sampler_destroy(sampler);
}

TEST_CASE("the default sample set has 3 pitches x 4 velocity layers, each played at the law's "
          "level")
{
    /* data/samples, found from this file's path (the tests run from the top) */
    std::string source = __FILE__;
    std::string dir = source.substr(0, source.rfind("tests/unit/")) + "data/samples";
    tp_error err;
    tps_sample_set *set = tps_sample_set_load(dir.c_str(), 48000.0, &err);
    REQUIRE(set != nullptr);
    REQUIRE(tps_sample_set_count(set) == 12);
    tps_sampler *sampler = tps_sampler_create(48000.0);
    tps_sampler_use_set(sampler, set);
    for (int note : {41, 45, 50}) {
        double pitch = recorded_pitch_hz(set, note); /* played as recorded */
        tps_sampler_set_pitch(sampler, pitch, nullptr);
        int previous_layer = 0;
        for (double velocity_mps : {2.4, 4.7, 7.1, 9.4}) { /* the layers 30, 60, 90, 120 */
            double force_n = velocity_mps * TPS_REFERENCE_FORCE_N / TPS_REFERENCE_VELOCITY_MPS;
            tps_strike hit = {0.667, 0.0, velocity_mps, force_n, 0.0};
            struct tps_sample_info info;
            tps_sample_set_info(set, tps_sample_set_choose(set, &hit, pitch), &info);
            CHECK(info.pitch == note);
            CHECK(info.velocity > previous_layer);
            previous_layer = info.velocity;
            CHECK(info.frames <= 2 * 48000);
            tps_sampler_strike(sampler, &hit);
            /* the whole 2 s stroke: the voice is free again afterwards */
            std::vector<float> out = render(
                [sampler](float *o, int n) { tps_sampler_process(sampler, o, n); }, 96000);
            CHECK(peak_abs(out) ==
                  Approx(tps_stroke_peak(velocity_mps, force_n)).epsilon(1e-3));
        }
    }
    tps_sampler_destroy(sampler);
}

TEST_CASE("a stroke beyond the voices fades out the oldest one instead of cutting it")
{
    sample_dir dir;
    write_wav(dir.file("long.wav"), 48000, 48000, 200.0, 0.5);
    tps_sampler *sampler = tps_sampler_create(48000.0);
    tps_sampler_use_set(sampler, tps_sample_set_load(dir.path.c_str(), 48000.0, nullptr));
    tps_strike hit = {0.5, 0.0, 4.0, TPS_REFERENCE_FORCE_N, 0.0};
    std::vector<float> out(64 * (TPS_SAMPLER_VOICES + 8));
    for (int i = 0; i <= TPS_SAMPLER_VOICES; i++) { /* one more than the voices */
        tps_sampler_strike(sampler, &hit);
        tps_sampler_process(sampler, out.data() + 64 * i, 64);
    }
    tps_sampler_process(sampler, out.data() + 64 * (TPS_SAMPLER_VOICES + 1), 64 * 7);
    /* the mix moves by at most the sum of the sines' steps; a voice cut short
     * would jump by its level */
    double largest_step = 0.0;
    for (size_t t = 64 * TPS_SAMPLER_VOICES + 1; t < out.size(); t++)
        largest_step = std::fmax(largest_step, std::fabs(out[t] - out[t - 1]));
    double level = tps_stroke_peak(4.0, TPS_REFERENCE_FORCE_N);
    double sine_step = 2.0 * M_PI * 200.0 / 48000.0 * level * TPS_SAMPLER_VOICES;
    CHECK(largest_step < 1.2 * sine_step);
    CHECK(all_finite(out));
    tps_sampler_destroy(sampler);
}

TEST_CASE(
    "empty, non-audio, non-regular files and ones holding NaN or huge samples are refused")
{
    sample_dir dir;
    tp_error err;
    std::fclose(std::fopen(dir.file("empty.wav").c_str(), "w"));
    CHECK(tps_sample_set_load(dir.file("empty.wav").c_str(), 48000.0, &err) == nullptr);
    CHECK(std::string(err.msg).find("cannot read as a sound file") != std::string::npos);
    std::vector<float> data(480, 0.25f);
    data[100] = NAN;
    write_float_wav(dir.file("nan.wav"), data);
    CHECK(tps_sample_set_load(dir.file("nan.wav").c_str(), 48000.0, &err) == nullptr);
    CHECK(std::string(err.msg).find("sample 100 is nan: expected finite") != std::string::npos);
    data[100] = 1e30f;
    write_float_wav(dir.file("huge.wav"), data);
    CHECK(tps_sample_set_load(dir.file("huge.wav").c_str(), 48000.0, &err) == nullptr);
    CHECK(std::string(err.msg).find("within +-16") != std::string::npos);
    /* a FIFO is refused at once: opening it would wait for a writer forever */
    REQUIRE(mkfifo(dir.file("pipe.wav").c_str(), 0600) == 0);
    CHECK(tps_sample_set_load(dir.file("pipe.wav").c_str(), 48000.0, &err) == nullptr);
    CHECK(std::string(err.msg).find("expected a directory of samples or a sound file") !=
          std::string::npos);
    CHECK(tps_sample_set_load("/dev/null", 48000.0, &err) == nullptr);
    /* in a directory the good file loads, the four bad ones are counted */
    write_wav(dir.file("good.wav"), 48000, 100, 100.0, 0.5);
    tps_sample_set *set = tps_sample_set_load(dir.path.c_str(), 48000.0, &err);
    REQUIRE(set != nullptr);
    CHECK(tps_sample_set_count(set) == 1);
    tp_error first;
    CHECK(tps_sample_set_skipped(set, &first) == 4);
    CHECK(std::string(first.file).find("empty.wav") != std::string::npos);
    tps_sample_set_destroy(set);
}

TEST_CASE("a NaN or infinite sampler pitch is refused and plays the set's middle pitch")
{
    tps_sampler *sampler = tps_sampler_create(48000.0);
    tp_error err;
    REQUIRE(tps_sampler_set_pitch(sampler, 110.0, &err) == 0);
    CHECK(tps_sampler_pitch(sampler) == 110.0);
    for (double bad : {(double)NAN, (double)INFINITY, -(double)INFINITY, 1e30, 5.0}) {
        CHECK(tps_sampler_set_pitch(sampler, bad, &err) == -1);
        CHECK(std::string(err.msg).find("expected 20..4000 Hz") != std::string::npos);
    }
    CHECK(tps_sampler_pitch(sampler) == 20.0); /* 5 Hz: clamped */
    CHECK(tps_sampler_set_pitch(sampler, 1e30, &err) == -1);
    CHECK(tps_sampler_pitch(sampler) == 4000.0);
    CHECK(tps_sampler_set_pitch(sampler, NAN, &err) == -1);
    CHECK(tps_sampler_pitch(sampler) == -1.0);
    CHECK(tps_sampler_set_pitch(sampler, -3.0, &err) == 0); /* 0 or negative: the middle */
    CHECK(tps_sampler_pitch(sampler) == -1.0);
    CHECK(tps_sampler_set_pitch(sampler, 0.0, &err) == 0);
    CHECK(tps_sampler_pitch(sampler) == -1.0);
    tps_sampler_destroy(sampler);
}

TEST_CASE("10 000 sampler strikes in one block start the last 16, at a bounded cost")
{
    sample_dir dir;
    write_float_wav(dir.file("level.wav"), std::vector<float>(48000, 0.5f));
    tps_sampler *sampler = tps_sampler_create(48000.0);
    tps_sampler_use_set(sampler, tps_sample_set_load(dir.path.c_str(), 48000.0, nullptr));
    REQUIRE(tps_sampler_set(sampler) != nullptr);
    for (int i = 0; i < 10000; i++) {
        tps_strike hit = {0.5, 0.0, 4.0, (double)(i % 100), 0.0};
        tps_sampler_strike(sampler, &hit);
    }
    float block[64];
    tps_sampler_process(sampler, block, 64);
    /* forces 84..99 (strikes 9984..9999), each at the law's peak */
    double expected = 0.0;
    for (int force = 84; force <= 99; force++)
        expected += tps_stroke_peak(4.0, force);
    CHECK(block[10] == Approx(expected).epsilon(1e-5));

    tps_strike loudest = {0.5, 0.0, 10.0, NAN, 0.0};
    loudest.force_n = 1e30; /* clamped to the largest force */
    double peak = 0.0;
    bool finite = true;
    auto timed = [&](int strikes, int blocks) {
        auto start = std::chrono::steady_clock::now();
        for (int b = 0; b < blocks; b++) {
            for (int i = 0; i < strikes; i++)
                tps_sampler_strike(sampler, &loudest);
            tps_sampler_process(sampler, block, 64);
            for (float v : block) {
                finite = finite && std::isfinite(v);
                peak = std::fmax(peak, std::fabs(v));
            }
        }
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() /
               blocks;
    };
    double normal_s = 1e9, flood_s = 1e9;
    for (int repeat = 0; repeat < 5; repeat++) {
        normal_s = std::fmin(normal_s, timed(1, 200));
        flood_s = std::fmin(flood_s, timed(10000, 20));
    }
    INFO("one strike per block " << normal_s * 1e6 << " us, 10 000: " << flood_s * 1e6
                                 << " us");
    CHECK(flood_s / normal_s < 200.0); /* a copy per strike, 16 voices started */
    CHECK(finite);
    /* 16 voices and 16 fading ones, each at most the law's peak for 10 kN */
    CHECK(peak <= 2 * TPS_SAMPLER_VOICES * tps_stroke_peak(10.0, TPS_MAX_FORCE_N) * 1.0001);
    tps_sampler_destroy(sampler);
}

TEST_CASE("a set shared by two samplers plays in both until the last gives it up")
{
    sample_dir dir;
    write_wav(dir.file("one.wav"), 48000, 4800, 300.0, 0.25);
    tps_sample_set *set = tps_sample_set_load(dir.path.c_str(), 48000.0, nullptr);
    REQUIRE(set != nullptr);
    CHECK(tps_sample_set_owners(set) == 1);
    tps_sampler *a = tps_sampler_create(48000.0), *b = tps_sampler_create(48000.0);
    tps_sampler_use_set(a, set);
    tps_sampler_use_set(b, tps_sample_set_share(set));
    CHECK(tps_sample_set_owners(set) == 2);
    tps_sampler_destroy(a);
    CHECK(tps_sample_set_owners(set) == 1);
    tps_strike hit = {0.5, 0.0, 4.0, TPS_REFERENCE_FORCE_N, 0.0};
    tps_sampler_strike(b, &hit);
    std::vector<float> out =
        render([b](float *o, int n) { tps_sampler_process(b, o, n); }, 4800);
    CHECK(peak_abs(out) == Approx(tps_stroke_peak(4.0, TPS_REFERENCE_FORCE_N)).epsilon(0.01));
    tps_sampler_destroy(b); /* the last owner: the set goes with it */
}
