/* The renderer with a set of drums (tps_render.h): a voice per drum at its
 * size and tuning, retuned by the pedal between notes, the pitch heard in
 * the rendered audio within 1 % of the scored pitch for every drum and every
 * sound; mono for one drum, stereo for several with each drum placed as the
 * audience hears it; what a render refuses. */
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

extern "C" {
#include "tps_render.h"
}

#include "test_synth_analysis.hpp"
#include "test_synth_events.hpp"

using namespace synth_test;

namespace
{

const double rate_hz = TPS_RENDER_RATE_HZ;

/* The standard four (32, 29, 26, 23 inches) tuned D2 F2 A2 D3, the low drum
 * on the player's left (american setup): y < 0 is the player's left in the
 * engine's frame (server/engine/skeleton.h). */
struct drum {
    double size_in, pitch_hz, x_m, y_m;
};
const drum the_four[] = {{32, 73.42, -0.15, -0.95},
                         {29, 87.31, 0.05, -0.33},
                         {26, 110.0, 0.05, 0.33},
                         {23, 146.83, -0.15, 0.95}};

double radius_of(double size_in)
{
    return 0.5 * size_in * 0.0254;
}

/* A mf legato at the beating spot on drum d (1-based) of the_four, at pitch_hz. */
tps_render_event note_on(int d, double time_s, double pitch_hz)
{
    const drum &k = the_four[d - 1];
    return on_drum(impact_at(time_s, 0.667, 0.0, 4.0, 52.0), d, pitch_hz, radius_of(k.size_in),
                   k.x_m, k.y_m);
}

/* A passage over the four drums, a note every 1.2 s, with drum 2 retuned by
 * the pedal from F2 to G2 (98 Hz) between its notes. */
std::vector<tps_render_event> passage()
{
    std::vector<tps_render_event> notes;
    const int drums[] = {1, 2, 3, 4, 2, 1, 3, 2, 4};
    double t = 0.5;
    int seen_two = 0;
    for (int d : drums) {
        double pitch_hz = the_four[d - 1].pitch_hz;
        if (d == 2 && seen_two++ >= 1)
            pitch_hz = 98.0;
        notes.push_back(note_on(d, t, pitch_hz));
        t += 1.2;
    }
    return notes;
}

struct rendering {
    std::vector<float> samples;
    long frames = 0;
    int channels = 0;
};

rendering render_events(const std::vector<tps_render_event> &events, tps_render_options options)
{
    float *samples = nullptr;
    rendering out;
    tp_error err;
    INFO(err.msg);
    REQUIRE(tps_render_audio(events.data(), events.size(), &options, &samples, &out.frames,
                             &out.channels, &err) == 0);
    out.samples.assign(samples, samples + out.frames * out.channels);
    std::free(samples);
    return out;
}

/* One channel (or the sum of both) of 1 s of audio from 50 ms after time_s. */
std::vector<float> window_after(const rendering &r, double time_s, int channel)
{
    std::vector<float> x;
    long from = lrint((time_s + 0.05) * rate_hz);
    for (long t = from; t < from + (long)rate_hz && t < r.frames; t++) {
        double sum = 0.0;
        for (int c = 0; c < r.channels; c++)
            if (channel < 0 || c == channel)
                sum += r.samples[t * r.channels + c];
        x.push_back((float)sum);
    }
    return x;
}

tps_render_options options_for(enum tps_sound sound)
{
    tps_render_options options;
    tps_render_options_default(&options);
    options.sound = sound;
    options.tail_s = 1.5;
    std::string source = __FILE__;
    std::snprintf(options.samples_path, sizeof options.samples_path, "%s",
                  (source.substr(0, source.rfind("tests/unit/")) + "data/samples").c_str());
    return options;
}

} // namespace

TEST_CASE("every drum of a set rings at its own tuning, within 1 % of the scored pitch, in "
          "every sound")
{
    std::vector<tps_render_event> notes = passage();
    for (enum tps_sound sound : {TPS_SOUND_MODAL, TPS_SOUND_SIGNAL, TPS_SOUND_SAMPLE}) {
        const char *name = sound == TPS_SOUND_MODAL    ? "modal"
                           : sound == TPS_SOUND_SIGNAL ? "signal"
                                                       : "sample";
        rendering r = render_events(notes, options_for(sound));
        CHECK(r.channels == 2);
        std::ostringstream figures;
        figures << name << ": drum pitch -> heard (cents):";
        double worst = 0.0;
        for (const tps_render_event &note : notes) {
            std::vector<float> x = window_after(r, note.time_s, -1);
            double heard =
                strongest_between(x, rate_hz, 0.97 * note.pitch_hz, 1.03 * note.pitch_hz);
            double off = cents(heard, note.pitch_hz);
            INFO(name << ": drum " << note.drum << " at " << note.time_s << " s, scored "
                      << note.pitch_hz << " Hz, heard " << heard << " Hz");
            CHECK(std::fabs(off) < 17.2); /* 1 % */
            worst = std::fmax(worst, std::fabs(off));
            figures << std::fixed << std::setprecision(2) << "  " << note.drum << " "
                    << note.pitch_hz << " -> " << heard << " (" << std::setprecision(1) << off
                    << ")";
        }
        figures << "; worst " << std::setprecision(1) << worst << " cents";
        WARN(figures.str());
    }
}

TEST_CASE("the audience's right hears the player's left: equal-power gains by the drum's "
          "azimuth")
{
    double left, right;
    tps_render_pan(0.0, 0.0, TPS_RENDER_LISTENER_M, &left, &right);
    CHECK(left == Approx(std::sqrt(0.5)));
    CHECK(right == Approx(std::sqrt(0.5)));
    tps_render_pan(0.0, -0.5, TPS_RENDER_LISTENER_M, &left, &right); /* the player's left */
    CHECK(right > left);
    CHECK(left * left + right * right == Approx(1.0));
    tps_render_pan(0.0, 5.0, TPS_RENDER_LISTENER_M, &left, &right); /* beyond 30 degrees */
    CHECK(left == Approx(1.0));
    CHECK(right == Approx(0.0).margin(1e-12));
    tps_render_pan(0.0, -2.0 * std::tan(M_PI / 12.0), 2.0, &left, &right); /* 15 degrees */
    CHECK(right == Approx(std::sin(M_PI / 4.0 * 1.5)));
    std::ostringstream figures;
    figures << "pan gains L / R (listener " << TPS_RENDER_LISTENER_M << " m):";
    for (const drum &k : the_four) {
        tps_render_pan(k.x_m, k.y_m, TPS_RENDER_LISTENER_M, &left, &right);
        figures << std::fixed << std::setprecision(3) << "  " << std::setprecision(0)
                << k.size_in << "\" at y " << std::setprecision(2) << k.y_m
                << " m: " << std::setprecision(3) << left << " / " << right << " ("
                << std::setprecision(1) << 20 * std::log10(right / left) << " dB)";
    }
    WARN(figures.str());
}

TEST_CASE("one drum renders mono as before; several render stereo, each at its pan gains")
{
    tps_render_options options = options_for(TPS_SOUND_MODAL);
    std::vector<tps_render_event> plain = {impact_at(0.5, 0.667, 0.0, 4.0, 52.0)};
    std::vector<tps_render_event> named = {note_on(3, 0.5, 0.0)};
    named[0].radius_m = 0.0; /* drum 3 at the sound's own size and tuning */
    rendering a = render_events(plain, options), b = render_events(named, options);
    CHECK(a.channels == 1);
    CHECK(b.channels == 1);
    CHECK(a.samples == b.samples);

    options.channels = TPS_CHANNELS_STEREO;
    rendering stereo = render_events(named, options);
    REQUIRE(stereo.channels == 2);
    double left, right;
    tps_render_pan(the_four[2].x_m, the_four[2].y_m, options.listener_m, &left, &right);
    for (long t = 0; t < stereo.frames; t += 101) {
        REQUIRE(stereo.samples[2 * t] == (float)left * a.samples[t]);
        REQUIRE(stereo.samples[2 * t + 1] == (float)right * a.samples[t]);
    }

    /* two drums: each note in its channels at its drum's gains */
    options.channels = TPS_CHANNELS_AUTO;
    std::vector<tps_render_event> two = {note_on(1, 0.5, 73.42), note_on(4, 0.5, 146.83)};
    rendering both = render_events(two, options);
    CHECK(both.channels == 2);
    for (int d : {1, 4}) {
        rendering alone = render_events({note_on(d, 0.5, the_four[d - 1].pitch_hz)}, [&] {
            tps_render_options o = options;
            o.channels = TPS_CHANNELS_STEREO;
            return o;
        }());
        double l = 0.0, r = 0.0;
        for (long t = 0; t < alone.frames; t++) {
            l = std::fmax(l, std::fabs(alone.samples[2 * t]));
            r = std::fmax(r, std::fabs(alone.samples[2 * t + 1]));
        }
        tps_render_pan(the_four[d - 1].x_m, the_four[d - 1].y_m, options.listener_m, &left,
                       &right);
        CHECK(r / l == Approx(right / left).epsilon(1e-5));
        CHECK((d == 1 ? r > l : l > r)); /* the low drum on the player's left: audience right */
    }
    /* and the mix is the sum of the two voices */
    rendering one = render_events({note_on(1, 0.5, 73.42)}, [&] {
        tps_render_options o = options;
        o.channels = TPS_CHANNELS_STEREO;
        return o;
    }());
    rendering four = render_events({note_on(4, 0.5, 146.83)}, [&] {
        tps_render_options o = options;
        o.channels = TPS_CHANNELS_STEREO;
        return o;
    }());
    for (size_t i = 0; i < both.samples.size(); i += 97)
        REQUIRE(both.samples[i] == Approx(one.samples[i] + four.samples[i]).margin(1e-7));
}

TEST_CASE("a render refuses drums, pitches and heads it cannot play, naming the event")
{
    tps_render_options options = options_for(TPS_SOUND_MODAL);
    float *samples = nullptr;
    long frames = 0;
    int channels = 0;
    tp_error err;
    struct {
        tps_render_event event;
        const char *says;
    } bad[] = {
        {on_drum(impact_at(0.1, 0.5, 0, 4, 52), -1, 110, 0.3, 0, 0), "drum -1, expected 0..16"},
        {on_drum(impact_at(0.1, 0.5, 0, 4, 52), 17, 110, 0.3, 0, 0), "drum 17"},
        {on_drum(impact_at(0.1, 0.5, 0, 4, 52), 1, 5000, 0.3, 0, 0), "pitch 5000 Hz"},
        {on_drum(impact_at(0.1, 0.5, 0, 4, 52), 1, NAN, 0.3, 0, 0), "pitch nan Hz"},
        {on_drum(impact_at(0.1, 0.5, 0, 4, 52), 1, 110, 9.0, 0, 0), "head radius 9 m"}};
    for (auto &b : bad) {
        std::vector<tps_render_event> events = {impact_at(0.0, 0.5, 0, 4, 52), b.event};
        CHECK(tps_render_audio(events.data(), 2, &options, &samples, &frames, &channels,
                               &err) == -1);
        CHECK(samples == nullptr);
        CHECK(std::string(err.msg).find("event 1: ") == 0);
        CHECK(std::string(err.msg).find(b.says) != std::string::npos);
    }
    /* a pitch a head cannot be tensioned to: the drum and the time */
    std::vector<tps_render_event> high = {
        on_drum(impact_at(0.25, 0.5, 0, 4, 52), 2, 3900, 4.0, 0, 0)};
    CHECK(tps_render_audio(high.data(), 1, &options, &samples, &frames, &channels, &err) == -1);
    CHECK(std::string(err.msg).find("drum 2 at 0.250 s: pitch 3900 Hz needs a tension") == 0);
}

TEST_CASE("each stroke's peak alone is taken on its drum's size and tuning")
{
    tps_render_options options = options_for(TPS_SOUND_MODAL);
    std::vector<tps_render_event> strokes;
    for (int d = 1; d <= 4; d++)
        strokes.push_back(note_on(d, 0.0, the_four[d - 1].pitch_hz));
    std::vector<double> peaks(strokes.size());
    tp_error err;
    REQUIRE(tps_render_stroke_peaks(strokes.data(), strokes.size(), &options, 0.5, peaks.data(),
                                    &err) == 0);
    for (size_t i = 0; i < strokes.size(); i++) {
        tps_render_event later = strokes[i];
        later.time_s = 0.5;
        tps_render_options mono = options;
        mono.channels = TPS_CHANNELS_MONO;
        rendering r = render_events({later}, mono);
        double peak = 0.0;
        for (long t = lrint(0.5 * rate_hz); t < lrint(1.0 * rate_hz); t++)
            peak = std::fmax(peak, std::fabs(r.samples[t]));
        CHECK(peaks[i] == Approx(peak).epsilon(1e-6));
    }
}
