/* What the daemon prepares off its step loop (simulation.h, "preparation off
 * the real-time thread"): a prepared score plays the impacts that
 * tp_simulation_play_score plays, a prepared body swaps in only while the
 * hands are idle and brings its grip's live leads, and a cancelled
 * preparation gives up with an error. */
#include <catch2/catch.hpp>

#include "fixtures.hpp"

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

extern "C" {
#include "simulation.h"
}

namespace
{

struct parsed_score {
    tp_score score{};
    explicit parsed_score(const char *text)
    {
        const tp_gesture_db &db = shipped_database();
        std::vector<const char *> names(db.performer_count);
        tp_gesture_db_performer_names(&db, names.data());
        tp_performer_names performers = {names.data(), db.performer_count};
        tp_error err;
        REQUIRE(tp_score_parse(text, "text", &performers, &score, &err) == 0);
    }
    ~parsed_score()
    {
        tp_score_free(&score);
    }
};

tp_simulation_config prepare_config()
{
    tp_simulation_config config;
    tp_simulation_config_default(&config, &shipped_database());
    return config;
}

/* The primary impacts' onsets, s, of the simulation run until end_s. */
std::vector<double> primary_onsets(tp_simulation *sim, double end_s)
{
    std::vector<double> onsets;
    tp_event event;
    while (tp_simulation_time_s(sim) < end_s) {
        tp_simulation_step(sim);
        while (tp_simulation_next_event(sim, &event))
            if (event.kind == TP_EVENT_IMPACT && event.impact.primary)
                onsets.push_back(event.impact.time_s);
    }
    return onsets;
}

void run_idle(tp_simulation *sim, double seconds)
{
    primary_onsets(sim, tp_simulation_time_s(sim) + seconds);
}

int cancel_at_once(void *)
{
    return 1;
}

const char *const four_notes = "start 0.4\ntempo 120\nR legato one_third\nL accent one_third\n"
                               "R staccato centre\nL tenuto rim\n";

} // namespace

TEST_CASE("a prepared score plays the impacts that play_score plays, at the same times")
{
    parsed_score score(four_notes);
    tp_simulation_config config = prepare_config();
    tp_error err;
    tp_simulation *direct = tp_simulation_new(&config, &err);
    tp_simulation *prepared_sim = tp_simulation_new(&config, &err);
    REQUIRE(direct);
    REQUIRE(prepared_sim);
    run_idle(direct, 0.25);
    run_idle(prepared_sim, 0.25);
    tp_prepared_score *prepared =
        tp_simulation_prepare_score(&config, &score.score, NULL, &err);
    REQUIRE(prepared);
    double offset_s = tp_simulation_time_s(direct);
    REQUIRE(tp_simulation_play_score(direct, &score.score, offset_s, &err) == 0);
    REQUIRE(tp_simulation_play_prepared(prepared_sim, prepared, offset_s, &err) == 0);
    CHECK(tp_simulation_score_end_s(prepared_sim) ==
          Approx(tp_simulation_score_end_s(direct)).margin(1e-9));
    double end_s = offset_s + score.score.end_s + 0.5;
    std::vector<double> a = primary_onsets(direct, end_s),
                        b = primary_onsets(prepared_sim, end_s);
    REQUIRE(a.size() == 4);
    REQUIRE(b.size() == a.size());
    for (size_t i = 0; i < a.size(); i++)
        CHECK(b[i] == Approx(a[i]).margin(1e-6));
    tp_prepared_score_free(prepared);
    tp_simulation_free(direct);
    tp_simulation_free(prepared_sim);
}

TEST_CASE("a prepared body swaps in only while the hands are idle, with its grip's live leads")
{
    tp_simulation_config config = prepare_config();
    tp_error err;
    tp_simulation_config french = config;
    french.grip = TP_FRENCH;
    tp_simulation *sim = tp_simulation_new(&config, &err);
    tp_simulation *reference = tp_simulation_new(&french, &err);
    REQUIRE(sim);
    REQUIRE(reference);
    REQUIRE(tp_simulation_prepare_live(reference, &err) == 0);
    tp_prepared_body *body = tp_simulation_prepare_body(&config, TP_FRENCH, 0, NULL, &err);
    REQUIRE(body);
    tp_hit hit = {TP_RIGHT, TP_LEGATO, TP_ONE_THIRD, TP_MF, 90.0, -1.0, 1};
    double planned_s = 0;
    REQUIRE(tp_simulation_hit(sim, &hit, &planned_s, &err) == 0);
    CHECK(tp_simulation_swap_body(sim, body) == 0);
    run_idle(sim, planned_s - tp_simulation_time_s(sim) + 1.5);
    CHECK(tp_simulation_swap_body(sim, body) == 1);
    for (int v = 0; v < TP_SINGLE_VARIATION_COUNT; v++)
        CHECK(tp_simulation_hit_latency_s(sim, (tp_variation)v, TP_MF, 90.0) ==
              Approx(tp_simulation_hit_latency_s(reference, (tp_variation)v, TP_MF, 90.0))
                  .margin(1e-9));
    REQUIRE(tp_simulation_hit(sim, &hit, &planned_s, &err) == 0);
    std::vector<double> onsets = primary_onsets(sim, planned_s + 0.3);
    REQUIRE(onsets.size() == 1);
    CHECK(std::fabs(onsets[0] - planned_s) < 2e-3);
    tp_prepared_body_free(body);
    tp_simulation_free(sim);
    tp_simulation_free(reference);
}

TEST_CASE("a cancelled preparation gives up with an error and builds nothing")
{
    tp_simulation_config config = prepare_config();
    config.lead_passes = 1;
    parsed_score score(four_notes);
    tp_cancel cancel = {cancel_at_once, nullptr};
    tp_error err;
    CHECK(tp_simulation_prepare_body(&config, TP_FRENCH, 0, &cancel, &err) == nullptr);
    CHECK(std::string(err.msg).find("cancelled") != std::string::npos);
    CHECK(tp_simulation_prepare_score(&config, &score.score, &cancel, &err) == nullptr);
    CHECK(std::string(err.msg).find("cancelled") != std::string::npos);
}

TEST_CASE("a queued round begins where the last event ends, with no second start silence")
{
    parsed_score score(four_notes);
    tp_simulation_config config = prepare_config();
    tp_error err;
    tp_simulation *sim = tp_simulation_new(&config, &err);
    REQUIRE(sim);
    tp_prepared_score *prepared =
        tp_simulation_prepare_score(&config, &score.score, NULL, &err);
    REQUIRE(prepared);
    double offset_s = tp_simulation_time_s(sim);
    REQUIRE(tp_simulation_play_prepared(sim, prepared, offset_s, &err) == 0);
    std::vector<double> onsets = primary_onsets(sim, offset_s + 1.0);
    double next_s = offset_s + score.score.end_s;
    REQUIRE(tp_simulation_queue_prepared(sim, prepared, next_s, 1.0, &err) == 0);
    std::vector<double> later = primary_onsets(sim, next_s + score.score.end_s);
    onsets.insert(onsets.end(), later.begin(), later.end());
    REQUIRE(onsets.size() == 8);
    WARN("round 2's first onset - round 1's last event's end: " << (onsets[4] - next_s) * 1e3
                                                                << " ms");
    CHECK(std::fabs(onsets[4] - next_s) < 3e-3);
    for (size_t i = 1; i < onsets.size(); i++)
        CHECK(onsets[i] - onsets[i - 1] == Approx(0.5).margin(3e-3));
    tp_prepared_score_free(prepared);
    tp_simulation_free(sim);
}

TEST_CASE("a round queued at three quarters of the time plays its notes at 160 bpm")
{
    parsed_score score(four_notes);
    tp_simulation_config config = prepare_config();
    tp_error err;
    tp_simulation *sim = tp_simulation_new(&config, &err);
    REQUIRE(sim);
    tp_prepared_score *prepared =
        tp_simulation_prepare_score(&config, &score.score, NULL, &err);
    REQUIRE(prepared);
    double first_s = tp_simulation_time_s(sim) + 1.0;
    REQUIRE(tp_simulation_queue_prepared(sim, prepared, first_s, 0.75, &err) == 0);
    std::vector<double> onsets = primary_onsets(sim, first_s + 2.0);
    REQUIRE(onsets.size() == 4);
    CHECK(std::fabs(onsets[0] - first_s) < 3e-3);
    for (size_t i = 1; i < onsets.size(); i++) {
        WARN("onset spacing at 160 bpm: " << (onsets[i] - onsets[i - 1]) * 1e3 << " ms");
        CHECK(onsets[i] - onsets[i - 1] == Approx(60.0 / 160.0).margin(3e-3));
    }
    tp_prepared_score_free(prepared);
    tp_simulation_free(sim);
}

TEST_CASE("a simulation at rest skips ODE's steps, and a hit after them plays on time")
{
    tp_simulation_config config = prepare_config();
    tp_error err;
    tp_simulation *sim = tp_simulation_new(&config, &err);
    REQUIRE(sim);
    REQUIRE(tp_simulation_prepare_live(sim, &err) == 0);
    tp_simulation_skip_at_rest(sim, 1);
    run_idle(sim, 1.0);
    struct tp_simulation_stats before, after;
    tp_simulation_stats(sim, &before);
    run_idle(sim, 1.0);
    tp_simulation_stats(sim, &after);
    WARN("ODE time over 1 s at rest: " << (after.physics_s - before.physics_s) * 1e3 << " ms");
    CHECK(std::labs(after.steps - before.steps - 1000) <= 1);
    CHECK(after.physics_s == before.physics_s);
    tp_hit hit = {TP_LEFT, TP_ACCENT, TP_ONE_THIRD, TP_F, 90.0, -1.0, 1};
    double planned_s = 0;
    REQUIRE(tp_simulation_hit(sim, &hit, &planned_s, &err) == 0);
    std::vector<double> onsets = primary_onsets(sim, planned_s + 0.3);
    REQUIRE(onsets.size() == 1);
    CHECK(std::fabs(onsets[0] - planned_s) < 2e-3);
    tp_simulation_stats(sim, &after);
    CHECK(after.physics_s > before.physics_s);
    tp_simulation_free(sim);
}
