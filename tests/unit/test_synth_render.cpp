/* The offline audio renderer API (tps_render.h) that `timpanistd render
 * --audio` calls: files written, readable, deterministic; errors as values. */
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" {
#include <sndfile.h>
#include <unistd.h>
#include "tps_render.h"
}

#include "test_synth_events.hpp"

using namespace synth_test;

namespace
{

const tps_render_event impacts[] = {
    impact_at(0.5, 0.667, 0.1, 3.0, 15.0, 0.0),
    impact_at(1.0, 0.667, -0.1, 6.0, 30.0, 4.0),
    impact_at(0.75, 0.2, 0.0, 2.0, 10.0, 0.0),
};

std::string temp_path(const char *name)
{
    return std::string("/tmp/tps-render-") + std::to_string(getpid()) + "-" + name;
}

std::string bytes_of(const std::string &path)
{
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

} // namespace

TEST_CASE("the renderer writes a readable 48 kHz mono file covering every impact")
{
    tps_render_options options;
    tps_render_options_default(&options);
    options.tail_s = 1.0;
    for (const char *name : {"modal.wav", "modal.flac"}) {
        std::string path = temp_path(name);
        tp_error err;
        tps_render_report report;
        REQUIRE(tps_render_file(path.c_str(), impacts, 3, &options, &report, &err) == 0);
        SF_INFO info = {};
        SNDFILE *file = sf_open(path.c_str(), SFM_READ, &info);
        REQUIRE(file != nullptr);
        CHECK(info.samplerate == 48000);
        CHECK(info.channels == 1);
        CHECK(info.frames == 96000);
        std::vector<float> data(info.frames);
        sf_readf_float(file, data.data(), info.frames);
        sf_close(file);
        double before = 0.0, after = 0.0; /* the peaks before and after the first impact */
        for (long t = 0; t < info.frames; t++) {
            double &peak = t < 24000 ? before : after;
            peak = std::fmax(peak, std::fabs(data[t]));
        }
        CHECK(before == 0.0);
        CHECK(after > 0.001);
        CHECK(after == Approx(report.peak).epsilon(1e-4)); /* 24 bits */
        CHECK(report.beyond_full_scale == 0);
        unlink(path.c_str());
    }
}

TEST_CASE("the same impacts render to byte-identical files with every sound")
{
    tps_render_options options;
    tps_render_options_default(&options);
    options.tail_s = 0.5;
    for (enum tps_sound sound : {TPS_SOUND_MODAL, TPS_SOUND_SIGNAL}) {
        options.sound = sound;
        std::string a = temp_path("a.wav"), b = temp_path("b.wav");
        REQUIRE(tps_render_file(a.c_str(), impacts, 3, &options, nullptr, nullptr) == 0);
        REQUIRE(tps_render_file(b.c_str(), impacts, 3, &options, nullptr, nullptr) == 0);
        CHECK(bytes_of(a).size() > 1000);
        CHECK(bytes_of(a) == bytes_of(b));
        unlink(a.c_str());
        unlink(b.c_str());
    }
}

TEST_CASE("the renderer reports bad requests as errors")
{
    tps_render_options options;
    tps_render_options_default(&options);
    tp_error err;
    CHECK(tps_render_file("/tmp/x.mp3", impacts, 3, &options, nullptr, &err) == -1);
    CHECK(std::string(err.msg).find(".wav") != std::string::npos);
    options.sound = TPS_SOUND_SAMPLE;
    CHECK(tps_render_file(temp_path("s.wav").c_str(), impacts, 3, &options, nullptr, &err) ==
          -1);
    std::snprintf(options.samples_path, sizeof options.samples_path, "/nonexistent");
    CHECK(tps_render_file(temp_path("s.wav").c_str(), impacts, 3, &options, nullptr, &err) ==
          -1);
    tps_render_options_default(&options);
    options.modes = 0;
    float *samples = nullptr;
    long frames = 0;
    int channels = 0;
    CHECK(tps_render_audio(impacts, 3, &options, &samples, &frames, &channels, &err) == -1);
    CHECK(std::string(err.msg).find("modes") != std::string::npos);
    tps_render_options_default(&options);
    tps_render_event late = impact_at(NAN, 0.5, 0.0, 3.0, 10.0, 0.0);
    CHECK(tps_render_audio(&late, 1, &options, &samples, &frames, &channels, &err) == -1);
    CHECK(samples == nullptr);
    CHECK(tps_render_file("/nonexistent-dir/x.wav", impacts, 3, &options, nullptr, &err) == -1);
    enum tps_sound sound;
    CHECK(tps_sound_from_name("signal", &sound) == 0);
    CHECK(sound == TPS_SOUND_SIGNAL);
    CHECK(tps_sound_from_name("fm", &sound) == -1);
    enum tps_audio_format format;
    CHECK(tps_audio_format_from_name("float", &format) == 0);
    CHECK(format == TPS_AUDIO_FLOAT);
    CHECK(tps_audio_format_from_name("pcm32", &format) == -1);
    options.format = TPS_AUDIO_FLOAT;
    CHECK(tps_render_file(temp_path("f.flac").c_str(), impacts, 3, &options, nullptr, &err) ==
          -1);
    CHECK(std::string(err.msg).find("not float") != std::string::npos);
    tps_render_options_default(&options);
    options.gain_db = 61.0;
    CHECK(tps_render_audio(impacts, 3, &options, &samples, &frames, &channels, &err) == -1);
    CHECK(std::string(err.msg).find("gain 61 dB: expected -60..60 dB") != std::string::npos);
}

TEST_CASE("the sample feedback renders impacts with the default sample set")
{
    std::string source = __FILE__;
    std::string dir = source.substr(0, source.rfind("tests/unit/")) + "data/samples";
    tps_render_options options;
    tps_render_options_default(&options);
    options.sound = TPS_SOUND_SAMPLE;
    options.tail_s = 2.0;
    std::snprintf(options.samples_path, sizeof options.samples_path, "%s", dir.c_str());
    float *samples = nullptr;
    long frames = 0;
    int channels = 0;
    tp_error err;
    REQUIRE(tps_render_audio(impacts, 3, &options, &samples, &frames, &channels, &err) == 0);
    CHECK(channels == 1);
    CHECK(frames == 3 * 48000);
    double early = 0.0, late = 0.0;
    for (long t = 0; t < frames; t++)
        (t < 24000 ? early : late) += std::fabs(samples[t]);
    CHECK(early == 0.0);
    CHECK(late > 1.0);
    std::free(samples);
}

namespace
{

/* The peak magnitude of samples[from_s..to_s). */
double peak_between_s(const float *samples, long frames, double from_s, double to_s)
{
    double peak = 0.0;
    for (long t = lrint(from_s * 48000); t < lrint(to_s * 48000) && t < frames; t++)
        peak = std::fmax(peak, std::fabs(samples[t]));
    return peak;
}

} // namespace

TEST_CASE("a note has the same level alone and among ff accents that push the mix past 0 dBFS")
{
    const tps_render_event pp = impact_at(1.0, 0.667, 0.2, 1.5, 19.5, 0.0);
    std::vector<tps_render_event> loud = {pp};
    for (int i = 0; i < 12; i++) /* ff accents, 0.2 s apart, from 3 s on */
        loud.push_back(impact_at(3.0 + 0.2 * i, 0.667, 0.2, 17.0, 221.0, 0.0));
    for (enum tps_sound sound : {TPS_SOUND_MODAL, TPS_SOUND_SIGNAL}) {
        tps_render_options options;
        tps_render_options_default(&options);
        options.sound = sound;
        options.gain_db = 12.0;
        float *alone = nullptr, *mixed = nullptr;
        long alone_frames = 0, mixed_frames = 0;
        int channels = 0;
        tp_error err;
        REQUIRE(tps_render_audio(&pp, 1, &options, &alone, &alone_frames, &channels, &err) ==
                0);
        REQUIRE(tps_render_audio(loud.data(), loud.size(), &options, &mixed, &mixed_frames,
                                 &channels, &err) == 0);
        tps_render_report report;
        tps_render_measure(mixed, mixed_frames, &report);
        CHECK(report.peak > 1.0); /* the accents ring on into each other */
        CHECK(report.beyond_full_scale > 0);
        double note_alone = peak_between_s(alone, alone_frames, 1.0, 1.5);
        double note_mixed = peak_between_s(mixed, mixed_frames, 1.0, 1.5);
        CHECK(20.0 * std::log10(note_alone) ==
              Approx(tps_stroke_peak_dbfs(1.5, 19.5) + 12.0).margin(1.0));
        CHECK(note_mixed == note_alone);
        /* and the gain moves the whole file, the note with it */
        options.gain_db = 0.0;
        float *quieter = nullptr;
        long quieter_frames = 0;
        REQUIRE(tps_render_audio(loud.data(), loud.size(), &options, &quieter, &quieter_frames,
                                 &channels, &err) == 0);
        CHECK(peak_between_s(quieter, quieter_frames, 1.0, 1.5) ==
              Approx(note_alone * std::pow(10.0, -12.0 / 20.0)).epsilon(1e-5));
        std::free(alone);
        std::free(mixed);
        std::free(quieter);
    }
}

TEST_CASE("a float file keeps a mix beyond full scale; a 24-bit one clips it, and says so")
{
    const tps_render_event ff[] = {impact_at(0.1, 0.667, 0.2, 17.0, 221.0, 0.0)};
    tps_render_options options;
    tps_render_options_default(&options);
    options.tail_s = 0.5;
    options.gain_db = 18.0; /* -11.2 dBFS + 18 dB */
    for (enum tps_audio_format format : {TPS_AUDIO_FLOAT, TPS_AUDIO_PCM24, TPS_AUDIO_PCM16}) {
        options.format = format;
        std::string path = temp_path("loud.wav");
        tps_render_report report;
        tp_error err;
        REQUIRE(tps_render_file(path.c_str(), ff, 1, &options, &report, &err) == 0);
        CHECK(20.0 * std::log10(report.peak) > 3.0);
        CHECK(report.beyond_full_scale > 0);
        SF_INFO info = {};
        SNDFILE *file = sf_open(path.c_str(), SFM_READ, &info);
        REQUIRE(file != nullptr);
        CHECK((info.format & SF_FORMAT_SUBMASK) == (format == TPS_AUDIO_FLOAT ? SF_FORMAT_FLOAT
                                                    : format == TPS_AUDIO_PCM24
                                                        ? SF_FORMAT_PCM_24
                                                        : SF_FORMAT_PCM_16));
        std::vector<float> data(info.frames);
        sf_command(file, SFC_SET_NORM_FLOAT, nullptr, SF_TRUE);
        sf_readf_float(file, data.data(), info.frames);
        sf_close(file);
        double peak = 0.0;
        for (float v : data)
            peak = std::fmax(peak, std::fabs(v));
        if (format == TPS_AUDIO_FLOAT)
            CHECK(peak == Approx(report.peak).epsilon(1e-6));
        else
            CHECK(peak <= 1.0);
        unlink(path.c_str());
    }
}

TEST_CASE("each stroke's peak alone is the renderer's level for it")
{
    const tps_render_event strokes[] = {impact_at(0.0, 0.667, 0.0, 4.0, 52.0, 0.0),
                                        impact_at(0.0, 0.667, 0.0, 1.5, 19.5, 0.0)};
    tps_render_options options;
    tps_render_options_default(&options);
    double peaks[2];
    tp_error err;
    REQUIRE(tps_render_stroke_peaks(strokes, 2, &options, 0.5, peaks, &err) == 0);
    float *samples = nullptr;
    long frames = 0;
    int channels = 0;
    tps_render_event later = strokes[1];
    later.time_s = 1.0;
    REQUIRE(tps_render_audio(&later, 1, &options, &samples, &frames, &channels, &err) == 0);
    CHECK(peaks[1] == Approx(peak_between_s(samples, frames, 1.0, 1.5)).epsilon(1e-6));
    CHECK(20.0 * std::log10(peaks[0]) == Approx(tps_stroke_peak_dbfs(4.0, 52.0)).margin(0.25));
    std::free(samples);
    CHECK(tps_render_stroke_peaks(strokes, 2, &options, 0.0, peaks, &err) == -1);
}
