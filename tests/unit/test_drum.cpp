/* The drum head and rim: contact detection and features (server/engine/drum.h). */
#include <catch2/catch.hpp>

#include <cmath>
#include <ode/ode.h>
#include <sstream>
#include <vector>

extern "C" {
#include "drum.h"
}

struct drop_result {
    std::vector<tp_contact_report> peaks, ends;
};

/* The player's turning axis's distance from the drum in front (the spine's
 * x). */
static double axis_x_m()
{
    tp_skeleton sk;
    tp_skeleton_build(&sk, 1.78, 76.0, TP_GERMAN);
    return sk.spine_m[0];
}

/* Drops a free mallet with its tip's lowest point height_m above the heads'
 * plane at (x, y), for duration_s at 1 kHz, on the one head of config or on
 * a set placed around the player. */
static drop_result drop_mallet(const tp_drum_config &config, double x, double y,
                               double height_m, double duration_s = 0.5,
                               const tp_drum_set *set = nullptr)
{
    tp_skeleton sk;
    tp_skeleton_build(&sk, 1.78, 76.0, TP_GERMAN);
    const double tip[3] = {x, y, height_m + TP_MALLET_RADIUS_M};
    tp_body *body = tp_body_new_free_mallet(&sk, tip);
    tp_drum *drum = tp_drum_new(&config);
    if (set)
        tp_drum_place_set(drum, set, axis_x_m());
    drop_result result;
    const double step_s = 0.001;
    for (int i = 0; i < (int)(duration_s / step_s); i++) {
        tp_drum_collide(drum, body, i * step_s, step_s, 1u << TP_RIGHT);
        tp_body_step(body, step_s);
        tp_contact_report reports[TP_DRUM_MAX_REPORTS];
        int n = tp_drum_after_step(drum, step_s, reports);
        for (int k = 0; k < n; k++)
            (reports[k].kind == TP_CONTACT_PEAK ? result.peaks : result.ends)
                .push_back(reports[k]);
    }
    tp_drum_free(drum);
    tp_body_free(body);
    return result;
}

TEST_CASE("a falling mallet meets the head when free fall says it should")
{
    tp_drum_config config;
    tp_drum_config_default(&config);
    const double height_m = 0.2, g = 9.81;
    drop_result r = drop_mallet(config, 0.1, -0.05, height_m);
    REQUIRE(r.peaks.size() >= 1);
    /* ODE's semi-implicit Euler moves by v_{n+1} h each step: the fall runs
     * half a step ahead of the exact sqrt(2 H / g) */
    const double step_s = 0.001;
    double expected_s = std::sqrt(2 * height_m / g) - step_s / 2;
    double expected_mps = std::sqrt(2 * g * height_m);
    WARN("fall: onset " << r.peaks[0].onset_s << " s (free fall " << expected_s
                        << "), approach " << r.peaks[0].velocity_mps << " m/s (" << expected_mps
                        << ")");
    CHECK(r.peaks[0].onset_s == Approx(expected_s).margin(0.0001));
    CHECK(r.peaks[0].velocity_mps == Approx(expected_mps).epsilon(0.01));
    CHECK(r.peaks[0].x_m == Approx(0.1).margin(1e-3));
    CHECK(r.peaks[0].y_m == Approx(-0.05).margin(1e-3));
    CHECK(r.peaks[0].r == Approx(std::hypot(0.1, 0.05) / config.radius_m).margin(0.01));
    CHECK(r.peaks[0].theta_rad == Approx(std::atan2(-0.05, 0.1)).margin(0.01));
}

TEST_CASE("a mallet contact on the head lasts 3 to 8 ms and its impulse returns the momentum")
{
    tp_drum_config config;
    tp_drum_config_default(&config);
    for (double height_m : {0.05, 0.2, 0.8}) {
        drop_result r = drop_mallet(config, 0.15, 0.0, height_m, 0.45);
        REQUIRE(r.ends.size() >= 1);
        const tp_contact_report &c = r.ends[0];
        WARN("drop " << height_m << " m: contact " << c.contact_ms << " ms, peak " << c.force_n
                     << " N, impulse " << c.impulse_ns << " N s, depth " << 1000 * c.depth_m
                     << " mm");
        CHECK(c.contact_ms >= 3.0);
        CHECK(c.contact_ms <= 8.0);
        /* the impulse is between stopping the mallet and reversing it fully */
        double momentum = TP_MALLET_MASS_KG * c.velocity_mps;
        CHECK(c.impulse_ns > 0.2 * momentum);
        CHECK(c.impulse_ns < 2.0 * momentum);
    }
}

TEST_CASE("a harder drop gives a larger peak force and a tighter head a shorter contact")
{
    tp_drum_config config;
    tp_drum_config_default(&config);
    drop_result soft = drop_mallet(config, 0.15, 0.0, 0.05, 0.3);
    drop_result hard = drop_mallet(config, 0.15, 0.0, 0.5, 0.4);
    REQUIRE(soft.ends.size() >= 1);
    REQUIRE(hard.ends.size() >= 1);
    CHECK(hard.ends[0].force_n > 2.5 * soft.ends[0].force_n);
    tp_drum_config tight = config;
    tight.tension_npm *= 3;
    drop_result tense = drop_mallet(tight, 0.15, 0.0, 0.5, 0.4);
    REQUIRE(tense.ends.size() >= 1);
    CHECK(tense.ends[0].contact_ms < 0.8 * hard.ends[0].contact_ms);
    CHECK(tp_drum_stiffness_npm(&tight, 0.1) > tp_drum_stiffness_npm(&config, 0.1));
}

TEST_CASE("the head is stiffer and its contacts shorter towards the rim")
{
    tp_drum_config config;
    tp_drum_config_default(&config);
    double centre = tp_drum_stiffness_npm(&config, 0.0);
    double third = tp_drum_stiffness_npm(&config, 0.667 * config.radius_m);
    double rim = tp_drum_stiffness_npm(&config, 0.9 * config.radius_m);
    WARN("contact stiffness: centre " << centre << ", one third " << third << ", rim " << rim
                                      << " N/m");
    /* 2 pi T / ln(a / b) in series with the felt at the centre */
    double membrane =
        2 * M_PI * config.tension_npm / std::log(config.radius_m / config.contact_radius_m);
    CHECK(centre == Approx(1 / (1 / membrane + 1 / config.felt_stiffness_npm)));
    CHECK(third > centre);
    CHECK(rim > 1.5 * centre);
    drop_result middle = drop_mallet(config, 0.0, 0.0, 0.2, 0.3);
    drop_result edge = drop_mallet(config, 0.9 * config.radius_m, 0.0, 0.2, 0.3);
    REQUIRE(middle.ends.size() >= 1);
    REQUIRE(edge.ends.size() >= 1);
    CHECK(edge.ends[0].contact_ms < 0.85 * middle.ends[0].contact_ms);
}

TEST_CASE("a mallet falling outside the head is stopped by the rim and reports no contact")
{
    tp_drum_config config;
    tp_drum_config_default(&config);
    drop_result r = drop_mallet(config, config.radius_m + 0.012, 0.0, 0.1, 0.4);
    CHECK(r.peaks.empty());
    CHECK(r.ends.empty());
}

TEST_CASE("a rebound is reported as a contact of its own")
{
    tp_drum_config config;
    tp_drum_config_default(&config);
    drop_result r = drop_mallet(config, 0.15, 0.0, 0.3, 1.2);
    REQUIRE(r.ends.size() >= 2);
    CHECK(r.ends[1].onset_s > r.ends[0].onset_s + r.ends[0].contact_ms / 1000.0);
    CHECK(r.ends[1].velocity_mps < r.ends[0].velocity_mps);
    /* the mallet comes to rest on the head: the last contact may not end */
    CHECK(r.peaks.size() - r.ends.size() <= 1);
}

/* ---- a set of drums ------------------------------------------------------------ */

static tp_drum_set set_of(std::vector<double> sizes_in, tp_setup setup)
{
    tp_drum_set set;
    tp_drum_set_default(&set);
    set.count = (int)sizes_in.size();
    set.setup = setup;
    for (int i = 0; i < set.count; i++) {
        double low_hz, high_hz;
        tp_drum_range_hz(sizes_in[i], &low_hz, &high_hz);
        set.drums[i] = {sizes_in[i], tp_drum_radius_m(sizes_in[i]), low_hz};
    }
    return set;
}

TEST_CASE("a set stands in an arc about the player's turning axis, each drum's beating spot "
          "where the paper's drum's is, place 1 on the left in the american setup and on the "
          "right in the german")
{
    const double axis_m = axis_x_m();
    /* the paper's drum's one_third spot, on the side facing the player */
    const double spot_m = axis_m - 0.667 * TP_DEFAULT_DRUM_RADIUS_M;
    const std::vector<std::vector<double>> sets = {
        {29, 26}, {29, 26, 23}, {32, 29, 26, 23}, {32, 29, 26, 23, 20}, {34, 34, 34, 34, 34}};
    for (const auto &sizes : sets)
        for (tp_setup setup : {TP_SETUP_AMERICAN, TP_SETUP_GERMAN}) {
            tp_drum_set set = set_of(sizes, setup);
            tp_drum_place place[TP_DRUM_SET_MAX];
            tp_drum_set_place(&set, axis_m, place);
            int front = tp_drum_set_front(&set), n = set.count;
            std::ostringstream line;
            line << n << " drums, " << (setup == TP_SETUP_GERMAN ? "german" : "american")
                 << " (turning axis " << axis_m << " m from the origin):";
            double angle[TP_DRUM_SET_MAX];
            for (int i = 0; i < n; i++) {
                angle[i] = std::atan2(place[i].y_m, axis_m - place[i].x_m);
                line << " " << sizes[i] << "\" at (" << place[i].x_m << ", " << place[i].y_m
                     << ") " << angle[i] * 180 / M_PI << " deg";
            }
            WARN(line.str());
            INFO(line.str());
            if (n % 2) {
                CHECK(front == (setup == TP_SETUP_GERMAN ? n - 1 - n / 2 : n / 2));
                CHECK(place[front].y_m == 0.0);
                CHECK(place[front].towards_player[0] == 1.0);
                if (sizes[front] == 26)
                    CHECK(place[front].x_m == 0.0);
            } else {
                CHECK(front == -1);
                int a = n / 2 - 1, b = n / 2;
                CHECK(place[a].y_m * place[b].y_m < 0);
                CHECK(angle[a] == Approx(-angle[b]));
            }
            for (int i = 0; i < n; i++) {
                double to_axis[2] = {axis_m - place[i].x_m, -place[i].y_m};
                double distance = std::hypot(to_axis[0], to_axis[1]);
                /* the beating spot at the paper's drum's spot's distance */
                CHECK(distance - 0.667 * set.drums[i].radius_m == Approx(spot_m));
                CHECK(place[i].towards_player[0] == Approx(to_axis[0] / distance));
                CHECK(place[i].towards_player[1] ==
                      Approx(to_axis[1] / distance).margin(1e-12));
                for (int j = 0; j < i; j++) {
                    double apart =
                        std::hypot(place[i].x_m - place[j].x_m, place[i].y_m - place[j].y_m);
                    double touching = set.drums[i].radius_m + set.drums[j].radius_m;
                    CHECK(apart >= touching + TP_DRUM_SET_GAP_M - 1e-9);
                    if (i == j + 1)
                        CHECK(apart == Approx(touching + TP_DRUM_SET_GAP_M));
                }
                /* +y is the player's right */
                if (i > 0 && setup == TP_SETUP_AMERICAN)
                    CHECK(angle[i] > angle[i - 1]);
                if (i > 0 && setup == TP_SETUP_GERMAN)
                    CHECK(angle[i] < angle[i - 1]);
            }
        }
}

TEST_CASE("a mallet dropped on a side drum is a contact of that drum, in that drum's frame")
{
    tp_drum_config config;
    tp_drum_config_default(&config);
    tp_drum_set set = set_of({32, 29, 26, 23}, TP_SETUP_AMERICAN);
    tp_drum_place place[TP_DRUM_SET_MAX];
    tp_drum_set_place(&set, axis_x_m(), place);
    for (int drum : {0, 1, 2, 3}) {
        /* 0.1 m towards the player and 0.05 m to the player's left of its centre */
        const double *u = place[drum].towards_player, v[2] = {-u[1], u[0]};
        double x = place[drum].x_m + 0.1 * u[0] - 0.05 * v[0];
        double y = place[drum].y_m + 0.1 * u[1] - 0.05 * v[1];
        drop_result r = drop_mallet(config, x, y, 0.2, 0.4, &set);
        INFO("drum " << drum + 1);
        REQUIRE(r.peaks.size() >= 1);
        CHECK(r.peaks[0].drum == drum);
        CHECK(r.peaks[0].x_m == Approx(0.1).margin(1e-3));
        CHECK(r.peaks[0].y_m == Approx(-0.05).margin(1e-3));
        CHECK(r.peaks[0].r ==
              Approx(std::hypot(0.1, 0.05) / set.drums[drum].radius_m).margin(0.01));
        CHECK(r.ends[0].drum == drum);
    }
    /* in the gap between drums 1 and 2: their rims stop it, no head is struck */
    double dx = place[1].x_m - place[0].x_m, dy = place[1].y_m - place[0].y_m;
    double along = (set.drums[0].radius_m + TP_DRUM_SET_GAP_M / 2) / std::hypot(dx, dy);
    drop_result between = drop_mallet(config, place[0].x_m + along * dx,
                                      place[0].y_m + along * dy, 0.05, 0.15, &set);
    CHECK(between.peaks.empty());
    tp_drum *drum = tp_drum_new(&config);
    tp_drum_place_set(drum, &set, axis_x_m());
    CHECK(tp_drum_head_count(drum) == 4);
    CHECK(tp_drum_pitch_hz(drum, 1) == set.drums[1].pitch_hz);
    double centre[2], radius_m;
    tp_drum_head_place(drum, 3, centre, &radius_m);
    CHECK(centre[0] == place[3].x_m);
    CHECK(radius_m == set.drums[3].radius_m);
    tp_drum_free(drum);
}

TEST_CASE("the default set is the one head at the origin, with the same contacts")
{
    tp_drum_config config;
    tp_drum_config_default(&config);
    tp_drum_set set;
    tp_drum_set_default(&set);
    drop_result one = drop_mallet(config, 0.15, -0.05, 0.3, 1.0);
    drop_result placed = drop_mallet(config, 0.15, -0.05, 0.3, 1.0, &set);
    REQUIRE(one.ends.size() >= 2);
    REQUIRE(placed.ends.size() == one.ends.size());
    for (size_t i = 0; i < one.ends.size(); i++) {
        CHECK(placed.ends[i].onset_s == one.ends[i].onset_s);
        CHECK(placed.ends[i].x_m == one.ends[i].x_m);
        CHECK(placed.ends[i].force_n == one.ends[i].force_n);
        CHECK(placed.ends[i].contact_ms == one.ends[i].contact_ms);
        CHECK(placed.ends[i].drum == 0);
    }
}
