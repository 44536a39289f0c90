/* The one validation of a score before anything plays (playable.h): every
 * note is played as written, or the score is refused at the note that
 * cannot be, with the shortest time that would work. */
#include <catch2/catch.hpp>

#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "planner.h"
#include "playable.h"
#include "score.h"

namespace
{

/* A score parsed against the shipped database and validated. */
struct Validated {
    tp_score score{};
    tp_error err{};
    int parsed = -1, status = -1;

    explicit Validated(const std::string &text)
    {
        const tp_gesture_db &db = shipped_database();
        std::vector<const char *> names(db.performer_count + 1);
        tp_gesture_db_performer_names(&db, names.data());
        tp_performer_names performers = {names.data(), db.performer_count};
        parsed = tp_score_parse(text.c_str(), "t.score", &performers, &score, &err);
        if (parsed == 0)
            status = tp_score_validate(&score, &db, "t.score", &err);
    }
    ~Validated()
    {
        tp_score_free(&score);
    }
    std::string message() const
    {
        return err.msg;
    }
};

/* `count` strokes, each `beats` long, at a tempo: one hand, or alternating. */
std::string strokes(double tempo_bpm, const char *variation, const char *dynamic, double beats,
                    int count, bool alternate)
{
    std::ostringstream text;
    text << "tempo " << tempo_bpm << "\n";
    for (int i = 0; i < count; i++)
        text << (alternate && i % 2 ? "L " : "R ") << variation << " one_third " << dynamic
             << " " << beats << "\n";
    return text.str();
}

/* The shipped database's German stroke of the default performer at the
 * beating spot. */
tp_stroke stroke_of(tp_variation variation, tp_dynamic dynamic, double tempo_bpm)
{
    tp_stroke stroke{};
    stroke.hand = TP_RIGHT;
    stroke.unit =
        tp_gesture_db_find(&shipped_database(), TP_GERMAN, variation, TP_ONE_THIRD, 0);
    stroke.tempo_bpm = tempo_bpm;
    stroke.dynamic = dynamic;
    stroke.target_r = tp_location_radius(TP_ONE_THIRD);
    return stroke;
}

/* The shortest interval after a stroke of the same kind (or of another,
 * before), s. */
double shortest_gap_s(tp_variation variation, tp_dynamic dynamic, double tempo_bpm,
                      const tp_stroke *before = nullptr)
{
    tp_planner *planner = tp_planner_new(&shipped_database(), 0, TP_GERMAN, 0.33);
    tp_stroke stroke = stroke_of(variation, dynamic, tempo_bpm);
    double gap_s = tp_planner_shortest_gap_s(planner, before ? before : &stroke, &stroke);
    tp_planner_free(planner);
    return gap_s;
}

const char *const variations[] = {"legato", "tenuto", "accent", "vertical_accent", "staccato"};

} // namespace

TEST_CASE("twelve legato mf strokes of one hand 0.15 s apart at 60 bpm are refused at the "
          "second, with its line, column and the time it needs")
{
    Validated v(strokes(60, "legato", "mf", 0.15, 12, false));
    REQUIRE(v.parsed == 0);
    REQUIRE(v.status == -1);
    CHECK(v.err.line == 3);
    CHECK(v.err.col == 1);
    CHECK_THAT(v.message(), Catch::Contains("note 1: the right hand's previous stroke (note 0) "
                                            "is 0.150 s before; a legato mf stroke at 60 bpm "
                                            "needs"));
    CHECK_THAT(v.message(), Catch::Contains("play it with the other hand"));
}

TEST_CASE("the shortest interval named in the refusal is itself accepted")
{
    double need_s = shortest_gap_s(TP_LEGATO, TP_MF, 60);
    REQUIRE(need_s > 0.15);
    double beats = need_s * 60 / 60.0 + 1e-6;
    Validated enough(strokes(60, "legato", "mf", beats, 4, false));
    CHECK(enough.status == 0);
    Validated short_of_it(strokes(60, "legato", "mf", beats - 0.01, 4, false));
    CHECK(short_of_it.status == -1);
}

TEST_CASE("the rule is per hand: alternating hands at the shortest interval of one hand "
          "halves the time between notes")
{
    for (double tempo_bpm : {60.0, 120.0, 200.0}) {
        double need_beats = shortest_gap_s(TP_LEGATO, TP_MF, tempo_bpm) * tempo_bpm / 60.0;
        double half = need_beats / 2 + 1e-6;
        Validated alternating(strokes(tempo_bpm, "legato", "mf", half, 16, true));
        CHECK(alternating.status == 0);
        Validated one_hand(strokes(tempo_bpm, "legato", "mf", half, 16, false));
        CHECK(one_hand.status == -1);
    }
}

TEST_CASE("every variation has a shortest interval within its full preparation, and a score "
          "at it is accepted where one a tenth closer is refused")
{
    tp_planner *planner = tp_planner_new(&shipped_database(), 0, TP_GERMAN, 0.33);
    for (int v = 0; v < TP_SINGLE_VARIATION_COUNT; v++)
        for (double tempo_bpm : {40.0, 90.0, 150.0}) {
            const tp_gesture_unit *unit = tp_gesture_db_find(&shipped_database(), TP_GERMAN,
                                                             (tp_variation)v, TP_ONE_THIRD, 0);
            REQUIRE(unit);
            double full_s = tp_planner_preparation_s(planner, unit, tempo_bpm, TP_MF);
            double need_s = shortest_gap_s((tp_variation)v, TP_MF, tempo_bpm);
            INFO(variations[v] << " at " << tempo_bpm << " bpm: " << need_s << " of "
                               << full_s);
            CHECK(need_s <= full_s + 1e-9);
            CHECK(need_s > 0.1);
            Validated at(strokes(tempo_bpm, variations[v], "mf",
                                 need_s * tempo_bpm / 60.0 + 1e-6, 3, false));
            CHECK(at.status == 0);
            Validated under(strokes(tempo_bpm, variations[v], "mf",
                                    need_s * tempo_bpm / 60.0 * 0.9, 3, false));
            CHECK(under.status == -1);
        }
    tp_planner_free(planner);
}

TEST_CASE("the shortest interval is the same at every tempo and each dynamic has its own")
{
    /* A stroke strikes at its dynamic's speed whatever the tempo, and only
     * its preparation is shortened to fit: the time a stroke needs does not
     * follow the tempo, and a louder, faster downstroke needs less. */
    for (int d = 0; d < TP_DYNAMIC_COUNT; d++) {
        double at_90_s = shortest_gap_s(TP_LEGATO, (tp_dynamic)d, 90.0);
        CHECK(at_90_s > 0.1);
        for (double tempo_bpm : {40.0, 60.0, 120.0, 180.0, 240.0, 300.0})
            CHECK(shortest_gap_s(TP_LEGATO, (tp_dynamic)d, tempo_bpm) ==
                  Approx(at_90_s).epsilon(1e-9));
    }
    CHECK(shortest_gap_s(TP_LEGATO, TP_FF, 90.0) < shortest_gap_s(TP_LEGATO, TP_PP, 90.0));
}

TEST_CASE("at 300 bpm one hand's notes a beat apart are refused")
{
    /* A beat is 0.2 s: less than the preparation at its fastest and the
     * downstroke need. */
    Validated v(strokes(300, "legato", "mf", 1, 3, false));
    REQUIRE(v.parsed == 0);
    CHECK(v.status == -1);
    CHECK_THAT(v.message(), Catch::Contains("note 1"));
}

TEST_CASE("a grip that changes within the score is refused at the note that changes it")
{
    Validated v("grip german\nR legato rim\ngrip french\nL legato rim\n");
    REQUIRE(v.parsed == 0);
    CHECK(v.status == -1);
    CHECK(v.err.line == 4);
    CHECK_THAT(v.message(), Catch::Contains("the grip changes from german (line 2) to french"));
}

TEST_CASE("a performer that changes within the score is refused")
{
    Validated v("performer anna\nR legato rim\nperformer boris\nL legato rim 2\n");
    REQUIRE(v.parsed == 0);
    CHECK(v.status == -1);
    CHECK_THAT(v.message(), Catch::Contains("the performer changes from anna"));
}

TEST_CASE("every shipped score is playable as written")
{
    for (const char *path :
         {"data/scores/demo.score", "data/scores/consistency.score",
          "data/scores/dynamics.score", "data/scores/fig6-legato.score",
          "data/scores/fig7-accel-decel.score", "data/scores/fig8-mixed.score",
          "data/scores/impact-map.score", "data/scores/timing.score",
          "data/scores/bench-240.score", "tests/scores/grip-french.score",
          "tests/scores/grip-german.score", "tests/pd/frontend/sample.score"}) {
        const tp_gesture_db &db = shipped_database();
        std::vector<const char *> names(db.performer_count + 1);
        tp_gesture_db_performer_names(&db, names.data());
        tp_performer_names performers = {names.data(), db.performer_count};
        tp_score score;
        tp_error err;
        REQUIRE(tp_score_load(path, &performers, &score, &err) == 0);
        INFO(path << ": " << err.msg);
        CHECK(tp_score_validate(&score, &db, path, &err) == 0);
        tp_score_free(&score);
    }
}

TEST_CASE("every drum of a set is reachable; a note is refused when the torso cannot turn "
          "to its drum in the time the score leaves")
{
    Validated side("drums 29:F2 26:A2 23:D3\nR legato one_third A2\nL legato one_third F2\n");
    CHECK(side.status == 0);
    Validated four("drums 32:D2 29:F2 26:A2 23:D3 20:G3\nsetup german\nR legato rim 2 @1\n"
                   "L legato rim 2 @5\nR legato one_third @3\n");
    CHECK(four.status == 0);
    Validated other_size("drums 29:F2\nR legato one_third\n");
    CHECK(other_size.status == 0);
    /* outer to outer, one hand to the other, in a quarter of a second */
    Validated fast("drums 32:D2 29:F2 26:A2 23:D3\ntempo 240\nL legato one_third @1\n"
                   "R legato one_third @4\n");
    REQUIRE(fast.parsed == 0);
    REQUIRE(fast.status == -1);
    CHECK(fast.err.line == 4);
    CHECK(fast.err.col == 1);
    CHECK_THAT(fast.message(), Catch::Contains("note 1: the torso turns"));
    CHECK_THAT(fast.message(), Catch::Contains("from the left hand's drum 1 (note 0) to the "
                                               "right hand's drum 4 in 0.250 s, and needs"));
    /* the same turn with a beat of room plays */
    Validated slow("drums 32:D2 29:F2 26:A2 23:D3\ntempo 60\nL legato one_third @1\n"
                   "R legato one_third @4\n");
    CHECK(slow.status == 0);
    /* the middle two, each hand on the drum of its side: a small turn */
    Validated pair("drums 32:D2 29:F2 26:A2 23:D3\ntempo 240\nL legato one_third @2\n"
                   "R legato one_third @3\n");
    CHECK(pair.status == 0);
}
