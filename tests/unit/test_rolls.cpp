/* Single-stroke rolls: the score's `roll`, hairpins, `rate` and `to`
 * (server/doc/score-format.md), the playable rule on a roll's strokes, and
 * the roll played by the physics: even onsets and forces on every drum size
 * at 6 to 12 strokes per second, for either grip, every performer, soft and
 * loud, each stroke on time, a hairpin's force growing or falling
 * across the single strokes' pp-to-ff range, no double contacts. The
 * figures are printed (WARN); tests/bench/bench-rolls.sh prints the same. */
#include <catch2/catch.hpp>

#include "fixtures.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

extern "C" {
#include "playable.h"
#include "score.h"
#include "simulation.h"
}

namespace
{

struct parsed : score_from_text {
    explicit parsed(const std::string &text) : score_from_text(text, "roll.score")
    {
    }
};

/* The primary contacts of a played score in time order, and everything else. */
struct played {
    std::vector<tp_impact> primaries, rebounds;
    int watchdogs = 0;
};

played play_score(const tp_score &score)
{
    tp_simulation_config config;
    tp_simulation_config_default(&config, &shipped_database());
    tp_error err;
    tp_simulation *sim = tp_simulation_new(&config, &err);
    REQUIRE(sim);
    REQUIRE(tp_simulation_play_score(sim, &score, tp_simulation_time_s(sim), &err) == 0);
    double end_s = tp_simulation_score_end_s(sim) + 0.3;
    played out;
    while (tp_simulation_time_s(sim) < end_s) {
        tp_simulation_step(sim);
        tp_event event;
        while (tp_simulation_next_event(sim, &event)) {
            if (event.kind == TP_EVENT_WATCHDOG)
                out.watchdogs++;
            if (event.kind == TP_EVENT_CONTACT_END)
                (event.impact.primary ? out.primaries : out.rebounds).push_back(event.impact);
        }
    }
    tp_simulation_free(sim);
    auto by_time = [](const tp_impact &a, const tp_impact &b) { return a.time_s < b.time_s; };
    std::sort(out.primaries.begin(), out.primaries.end(), by_time);
    return out;
}

double cv(const std::vector<double> &v)
{
    double m = 0, s = 0;
    for (double x : v)
        m += x / v.size();
    for (double x : v)
        s += (x - m) * (x - m);
    return v.size() > 1 ? std::sqrt(s / (v.size() - 1)) / m : 0.0;
}

/* The closest rebound after any primary contact, s. */
double closest_rebound_s(const played &p)
{
    double closest = INFINITY;
    for (const tp_impact &r : p.rebounds)
        for (const tp_impact &q : p.primaries)
            if (q.hand == r.hand && r.time_s > q.time_s)
                closest = std::min(closest, r.time_s - q.time_s);
    return closest;
}

struct evenness {
    int strokes;
    double onset_cv, force_cv, mean_force_n, closest_rebound_s;
    int watchdogs;
};

/* A 3-second roll at mf on a one-drum set at rate strokes/s. */
evenness roll_evenness(const char *drum, double rate)
{
    std::string text = std::string("drums ") + drum + "\ntempo 60\nrate " +
                       std::to_string(rate) + "\nR roll one_third mf 3\n";
    parsed s(text);
    REQUIRE(s.status == 0);
    played p = play_score(s.score);
    std::vector<double> intervals, forces;
    for (size_t i = 0; i < p.primaries.size(); i++) {
        forces.push_back(p.primaries[i].force_n);
        if (i > 0)
            intervals.push_back(p.primaries[i].time_s - p.primaries[i - 1].time_s);
    }
    double mean = 0;
    for (double f : forces)
        mean += f / forces.size();
    return {(int)p.primaries.size(), cv(intervals), cv(forces), mean,
            closest_rebound_s(p),    p.watchdogs};
}

std::vector<double> roll_forces(const std::string &roll_line)
{
    parsed s("drums 26:A2\ntempo 60\nrate 8\n" + roll_line + "\n");
    REQUIRE(s.status == 0);
    played p = play_score(s.score);
    CHECK(p.watchdogs == 0);
    CHECK(closest_rebound_s(p) > 0.030);
    std::vector<double> forces;
    for (const tp_impact &i : p.primaries)
        forces.push_back(i.force_n);
    REQUIRE((int)forces.size() == s.score.note_count);
    return forces;
}

double single_force_n(const char *dynamic)
{
    parsed s(std::string("drums 26:A2\ntempo 60\nR legato one_third ") + dynamic + " 2\n");
    REQUIRE(s.status == 0);
    played p = play_score(s.score);
    REQUIRE(p.primaries.size() == 1);
    return p.primaries[0].force_n;
}

} // namespace

TEST_CASE("a roll is one note of strokes evenly spaced over its beats, hands alternating")
{
    parsed s("tempo 60\nrate 8\nR roll one_third mf 2\nL legato centre\n");
    REQUIRE(s.status == 0);
    REQUIRE(s.score.note_count == 17);
    for (int k = 0; k < 16; k++) {
        const tp_score_note &n = s.score.notes[k];
        CHECK(n.index == 0);
        CHECK(n.stroke == k);
        CHECK(n.variation == TP_ROLL);
        CHECK(n.hand == (k % 2 ? TP_LEFT : TP_RIGHT));
        CHECK(n.onset_s == Approx(1.0 + k / 8.0));
        CHECK(n.rate_hz == Approx(8.0));
        CHECK(n.dynamic == TP_MF);
    }
    CHECK(s.score.notes[16].index == 1);
    CHECK(s.score.notes[16].stroke == 0);
    CHECK(s.score.notes[16].onset_s == Approx(3.0));
}

TEST_CASE("a roll starts with the hand written and fits whole strokes into its length")
{
    parsed s("tempo 90\nrate 7\nL roll rim p 1.5\n");
    REQUIRE(s.status == 0);
    /* 1 s at 7 strokes/s: 7 strokes 1/7 s apart */
    REQUIRE(s.score.note_count == 7);
    CHECK(s.score.notes[0].hand == TP_LEFT);
    CHECK(s.score.notes[1].hand == TP_RIGHT);
    CHECK(s.score.notes[6].onset_s - s.score.notes[0].onset_s == Approx(6.0 / 7.0));
}

TEST_CASE("a roll's default rate follows its drum's pitch: slower on low drums",
          "[roll-figures]")
{
    CHECK(tp_roll_rate_hz(73.42) == Approx(7.0).margin(0.01));   /* D2 */
    CHECK(tp_roll_rate_hz(146.83) == Approx(10.5).margin(0.01)); /* D3 */
    CHECK(tp_roll_rate_hz(40.0) == 6.0);
    CHECK(tp_roll_rate_hz(400.0) == 12.0);
    parsed low("drums 32:D2\ntempo 60\nR roll one_third mf 2\n");
    parsed high("drums 23:D3\ntempo 60\nR roll one_third mf 2\n");
    REQUIRE(low.status == 0);
    REQUIRE(high.status == 0);
    CHECK(low.score.note_count == 14);
    CHECK(high.score.note_count == 21);
    WARN("default roll rates: 32-inch D2 " << low.score.notes[0].rate_hz << " strokes/s, "
                                           << "23-inch D3 " << high.score.notes[0].rate_hz);
}

TEST_CASE("a hairpin moves a roll's strokes from its first dynamic to its last")
{
    parsed up("rate 8\ntempo 60\nR roll one_third p<ff 2\n");
    REQUIRE(up.status == 0);
    const tp_score &u = up.score;
    auto level = [](const tp_score_note &n) { return n.dynamic + n.dynamic_step; };
    CHECK(level(u.notes[0]) == Approx(TP_P));
    CHECK(level(u.notes[u.note_count - 1]) == Approx(TP_FF));
    for (int k = 1; k < u.note_count; k++)
        CHECK(level(u.notes[k]) > level(u.notes[k - 1]));
    parsed down("rate 8\ntempo 60\nR roll one_third f>pp 2\n");
    REQUIRE(down.status == 0);
    const tp_score &d = down.score;
    CHECK(level(d.notes[0]) == Approx(TP_F));
    CHECK(level(d.notes[d.note_count - 1]) == Approx(TP_PP));
    for (int k = 1; k < d.note_count; k++)
        CHECK(level(d.notes[k]) < level(d.notes[k - 1]));
}

TEST_CASE("a roll written `to` the next note ends on it: the note is its last stroke")
{
    parsed s("tempo 60\nrate 7\nR roll one_third p<f 2 to\nL legato one_third f\n"
             "R legato centre mf\n");
    REQUIRE(s.status == 0);
    const tp_score &score = s.score;
    const tp_score_note &tied = score.notes[score.note_count - 2];
    const tp_score_note &before = score.notes[score.note_count - 3];
    CHECK(tied.index == 0);
    CHECK(tied.variation == TP_LEGATO);
    CHECK(tied.stroke == before.stroke + 1);
    CHECK(before.hand == TP_RIGHT); /* the alternation goes on into the note */
    CHECK(tied.onset_s == Approx(3.0));
    CHECK(tied.onset_s - before.onset_s == Approx(before.duration_s));
    CHECK(score.notes[score.note_count - 1].index == 1);
}

TEST_CASE("malformed rolls, hairpins and rates are refused at their line and column")
{
    struct bad {
        const char *text, *where, *says;
    } cases[] = {
        {"rate 2\n", "roll.score:1:6:", "at least 3 strokes per second"},
        {"rate 20\n", "roll.score:1:6:", "at most 16 strokes per second"},
        {"rate fast\n", "roll.score:1:6:", "expected a decimal number"},
        {"rate\n", "roll.score:1:5:", "missing strokes per second"},
        {"R roll rim p<pp 2\n", "roll.score:1:12:", "a crescendo (<) ends louder"},
        {"R roll rim p>ff 2\n", "roll.score:1:12:", "a diminuendo (>) ends softer"},
        {"R roll rim p<loud 2\n", "roll.score:1:12:", "bad hairpin 'p<loud'"},
        {"R legato rim p<ff\n", "roll.score:1:14:", "a hairpin ('p<ff') is for a roll"},
        {"R legato rim mf 1 to\n", "roll.score:1:19:", "expected a roll"},
        {"R roll rim mf 2 to\nrest\n", "roll.score:1:17:", "needs a struck note next"},
        {"R roll rim mf 2 to\n", "roll.score:1:17:", "needs a struck note next"},
        {"R roll rim mf 2 to\nL roll rim mf 1\n", "roll.score:2:1:", "not on another roll"},
    };
    for (const bad &c : cases) {
        parsed s(c.text);
        INFO(c.text);
        CHECK(s.status == -1);
        CHECK(s.error().find(c.where) == 0);
        CHECK(s.error().find(c.says) != std::string::npos);
    }
}

TEST_CASE("the playable rule accepts a roll's alternating strokes and refuses one too fast "
          "for each hand")
{
    const tp_gesture_db &db = shipped_database();
    tp_error err;
    for (double rate : {6.0, 9.0, 12.0, 16.0}) {
        parsed s("tempo 60\nrate " + std::to_string(rate) + "\nR roll one_third mf 2\n");
        REQUIRE(s.status == 0);
        INFO(rate << " strokes/s");
        CHECK(tp_score_validate(&s.score, &db, "roll.score", &err) == 0);
    }
    /* the same strokes as legato notes of one hand cannot be played */
    parsed one_hand("tempo 60\nR legato one_third mf 0.2\nR legato one_third mf 0.2\n");
    REQUIRE(one_hand.status == 0);
    CHECK(tp_score_validate(&one_hand.score, &db, "roll.score", &err) == -1);
    /* a roll tied to an accent that its hand cannot prepare in time */
    parsed tied("tempo 60\nrate 16\nR roll one_third p<f 2 to\nL accent one_third ff\n");
    REQUIRE(tied.status == 0);
    REQUIRE(tp_score_validate(&tied.score, &db, "roll.score", &err) == -1);
    char buf[600];
    std::string says = tp_error_format(&err, buf, sizeof buf);
    CHECK(says.find("roll.score:4:1:") == 0);
    CHECK(says.find("needs") != std::string::npos);
    WARN("a roll tied too close: " << says);
}

TEST_CASE("a roll's strokes are primary impacts numbered in order, all of the roll's note")
{
    parsed s("tempo 60\nrate 10\nR legato centre mf\nL roll one_third mf 2\n");
    REQUIRE(s.status == 0);
    played p = play_score(s.score);
    REQUIRE(p.primaries.size() == 21);
    CHECK(p.primaries[0].note == 0);
    for (int k = 0; k < 20; k++) {
        const tp_impact &i = p.primaries[k + 1];
        CHECK(i.note == 1);
        CHECK(i.stroke == k);
        CHECK(i.hand == (k % 2 ? TP_RIGHT : TP_LEFT));
        CHECK(i.time_s - p.primaries[1].time_s == Approx(k / 10.0).margin(0.003));
    }
}

TEST_CASE("a roll at a constant dynamic is even on every drum size at 6 to 12 strokes/s",
          "[roll-figures]")
{
    const char *drums[] = {"32:D2", "29:F2", "26:A2", "23:D3"};
    double worst_onset = 0, worst_force = 0, closest = INFINITY;
    int watchdogs = 0;
    for (const char *drum : drums)
        for (double rate : {6.0, 9.0, 12.0}) {
            evenness e = roll_evenness(drum, rate);
            WARN("roll mf on " << drum << " at " << rate << " strokes/s: " << e.strokes
                               << " strokes, inter-onset CV " << 100 * e.onset_cv
                               << " %, force CV " << 100 * e.force_cv << " % (mean "
                               << e.mean_force_n << " N), "
                               << (std::isinf(e.closest_rebound_s)
                                       ? std::string("no rebound contact")
                                       : "closest rebound " +
                                             std::to_string(1000 * e.closest_rebound_s) +
                                             " ms"));
            CHECK(e.strokes == (int)std::lround(3 * rate));
            worst_onset = std::max(worst_onset, e.onset_cv);
            worst_force = std::max(worst_force, e.force_cv);
            closest = std::min(closest, e.closest_rebound_s);
            watchdogs += e.watchdogs;
        }
    CHECK(worst_onset <= 0.08);
    CHECK(worst_force <= 0.08);
    CHECK(closest > 0.030);
    CHECK(watchdogs == 0);
}

TEST_CASE("rolls of either grip and every performer are even at pp, p and ff, at 6 to 12 "
          "strokes/s, each stroke striking once and on time",
          "[roll-figures]")
{
    struct condition {
        const char *dynamic;
        double rate;
    };
    /* the soft fast rolls and loud ones are where a stick held firmly
     * throughout came back onto the head, or stayed on it */
    const condition conditions[] = {{"pp", 6}, {"pp", 12}, {"p", 12}, {"ff", 9}, {"ff", 12}};
    double worst_onset_cv = 0, worst_force_cv = 0, closest = INFINITY, worst_late_s = 0;
    int watchdogs = 0, wrong_counts = 0;
    for (const char *grip : {"german", "french"})
        for (const char *performer : {"anna", "boris", "carl"})
            for (const condition &c : conditions) {
                std::string text = std::string("performer ") + performer + "\ngrip " + grip +
                                   "\ndrums 26:A2\ntempo 60\nrate " + std::to_string(c.rate) +
                                   "\nR roll one_third " + c.dynamic + " 3\n";
                parsed s(text);
                REQUIRE(s.status == 0);
                played p = play_score(s.score);
                std::vector<double> intervals, forces;
                double late_s = 0;
                for (size_t i = 0; i < p.primaries.size(); i++) {
                    late_s = std::max(
                        late_s, std::fabs(p.primaries[i].time_s - s.score.notes[i].onset_s));
                    if (i < 2)
                        continue; /* the first two start from rest */
                    forces.push_back(p.primaries[i].force_n);
                    intervals.push_back(p.primaries[i].time_s - p.primaries[i - 1].time_s);
                }
                double rebound_s = closest_rebound_s(p);
                WARN("roll " << c.dynamic << " at " << c.rate << " strokes/s, " << grip << ", "
                             << performer << ": " << p.primaries.size()
                             << " strokes, inter-onset CV " << 100 * cv(intervals)
                             << " %, force CV " << 100 * cv(forces) << " %, worst onset "
                             << 1000 * late_s << " ms, "
                             << (std::isinf(rebound_s)
                                     ? std::string("no rebound contact")
                                     : "closest rebound " + std::to_string(1000 * rebound_s) +
                                           " ms"));
                wrong_counts += (int)p.primaries.size() != s.score.note_count;
                worst_onset_cv = std::max(worst_onset_cv, cv(intervals));
                worst_force_cv = std::max(worst_force_cv, cv(forces));
                worst_late_s = std::max(worst_late_s, late_s);
                closest = std::min(closest, rebound_s);
                watchdogs += p.watchdogs;
            }
    CHECK(wrong_counts == 0);
    CHECK(worst_onset_cv <= 0.08);
    CHECK(worst_force_cv <= 0.08);
    CHECK(worst_late_s <= 0.005);
    CHECK(closest > 0.030);
    CHECK(watchdogs == 0);
}

TEST_CASE("a crescendo roll grows in force across the single strokes' pp-to-ff range; a "
          "diminuendo falls",
          "[roll-figures]")
{
    double pp_n = single_force_n("pp"), ff_n = single_force_n("ff");
    std::vector<double> up = roll_forces("R roll one_third pp<ff 4");
    std::vector<double> down = roll_forces("R roll one_third ff>pp 4");
    int rises = 0, falls = 0;
    for (size_t k = 1; k < up.size(); k++)
        rises += up[k] > up[k - 1];
    for (size_t k = 1; k < down.size(); k++)
        falls += down[k] < down[k - 1];
    WARN("roll pp<ff at 8 strokes/s: "
         << up.front() << " N to " << up.back() << " N, " << rises << " of " << up.size() - 1
         << " steps louder; single legato pp " << pp_n << " N, ff " << ff_n << " N; ff>pp "
         << down.front() << " N to " << down.back() << " N, " << falls << " of "
         << down.size() - 1 << " steps softer");
    CHECK(rises == (int)up.size() - 1);
    CHECK(falls == (int)down.size() - 1);
    /* the roll strokes' speeds matched by the physics to the single
     * strokes' forces (simulation_rolls.c): its ends at the single strokes'
     * within 1 % (4.9 % short at ff before) */
    CHECK(up.front() <= 1.01 * pp_n);
    CHECK(up.back() >= 0.99 * ff_n);
    CHECK(down.front() >= 0.99 * ff_n);
    CHECK(down.back() <= 1.01 * pp_n);
}

TEST_CASE("a roll at a steady dynamic strikes as hard as single strokes of it, at 6 to 12 "
          "strokes/s",
          "[roll-figures]")
{
    double worst = 0;
    for (const char *dynamic : {"pp", "mf", "ff"}) {
        double single_n = single_force_n(dynamic);
        for (int rate : {6, 9, 12}) {
            parsed s("drums 26:A2\ntempo 60\nrate " + std::to_string(rate) +
                     "\nR roll one_third " + dynamic + " 3\n");
            REQUIRE(s.status == 0);
            played p = play_score(s.score);
            REQUIRE(p.primaries.size() > 3);
            double mean = 0;
            for (const tp_impact &i : p.primaries)
                mean += i.force_n / p.primaries.size();
            WARN("roll " << dynamic << " at " << rate << " strokes/s: mean " << mean
                         << " N; single legato " << single_n << " N");
            worst = std::max(worst, std::fabs(mean / single_n - 1));
        }
    }
    /* before the match the roll's mean fell 2-12 % short at ff; the ff roll
     * at 9 strokes/s, which struck harder comes back onto the head within
     * 35 ms, keeps 3.1 % of it */
    CHECK(worst <= 0.04);
}
