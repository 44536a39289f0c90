/* The sticking of `auto` notes (sticking.h; the rules in
 * server/doc/score-format.md, "Sticking: auto") and the double stop `both`:
 * the chooser alone, with a fixed time one hand needs between strokes, on
 * the standard four drums in both setups; then with the planner's own rule
 * on the one drum the body plays today. */
#include <catch2/catch.hpp>

#include "fixtures.hpp"

#include <string>

extern "C" {
#include "playable.h"
#include "score.h"
#include "sticking.h"
}

namespace
{

const char *const FOUR = "drums 32:D2 29:F2 26:A2 23:D3\n";

struct parsed : score_from_text {
    explicit parsed(const std::string &text) : score_from_text(text, "t.score")
    {
    }
};

/* One hand needs this long between two strokes, whatever they are. */
double fixed_need_s(const void *context, const tp_score_note *, const tp_score_note *)
{
    return *static_cast<const double *>(context);
}

/* The hands of the entries after sticking, "L"/"R" each; "error" and the
 * message in *error when the chooser refuses. */
std::string hands(parsed &s, double need_s = 0.3, std::string *error = nullptr)
{
    REQUIRE(s.status == 0);
    if (tp_sticking_choose(&s.score, fixed_need_s, &need_s, "t.score", &s.err) != 0) {
        if (error)
            *error = s.error();
        return "error";
    }
    std::string out;
    for (int i = 0; i < s.score.note_count; i++)
        out += s.score.notes[i].hand == TP_LEFT ? "L" : "R";
    return out;
}

/* An auto legato note of beats on pitch. */
std::string note(const char *pitch, double beats = 1.0)
{
    return "auto legato one_third mf " + std::to_string(beats) + " " + pitch + "\n";
}

} // namespace

TEST_CASE("auto never crosses the arms: between two drums the one further left is the left "
          "hand's, in either setup")
{
    std::string passage = std::string("tempo 60\n") + note("D2") + note("F2") + note("A2") +
                          note("D3") + note("D3") + note("A2") + note("F2") + note("D2");
    parsed american(FOUR + passage);
    CHECK(hands(american) == "LRRRRLLL");
    /* german: the low drum on the right, every choice mirrored */
    parsed german(std::string(FOUR) + "setup german\n" + passage);
    CHECK(hands(german) == "RLLLLRRR");
}

TEST_CASE("auto alternates when the tempo asks for it and keeps the hand otherwise")
{
    std::string fast = "tempo 120\n", slow = "tempo 60\n";
    for (int i = 0; i < 6; i++) {
        fast += "auto legato one_third mf 0.5\n"; /* 0.25 s apart: less than 0.3 s */
        slow += "auto legato one_third mf 1\n";   /* 1 s apart */
    }
    parsed quick(fast), calm(slow);
    CHECK(hands(quick) == "RLRLRL");
    CHECK(hands(calm) == "RRRRRR");
    /* on four drums, a repeated note too soon for the hand goes to the other */
    parsed repeated(std::string(FOUR) + "tempo 120\n" + note("A2", 0.5) + note("A2", 0.5) +
                    note("A2", 0.5));
    CHECK(hands(repeated) == "RLR");
}

TEST_CASE("auto keeps the hand nearer the drum, and on a tie the hand that played last")
{
    /* the left hand has just played D2, the right D3: another D2 is the left's */
    parsed nearer(std::string(FOUR) + "R legato one_third mf D3\nL legato one_third mf D2\n" +
                  note("D2"));
    CHECK(hands(nearer) == "RLL");
    /* after a double stop on F2 and A2, each hand stays on its drum */
    parsed after_both(std::string(FOUR) + "both legato one_third mf F2+A2\n" + note("A2") +
                      note("A2") + "rest\n" + note("F2"));
    CHECK(hands(after_both) == "LRRRL");
    /* one drum, slow: the written hand goes on */
    parsed tie("L legato one_third mf\nauto legato one_third mf\nauto legato one_third mf\n");
    CHECK(hands(tie) == "LLL");
}

TEST_CASE("an auto roll starts from the hand the rules give and alternates")
{
    parsed roll(std::string(FOUR) + "tempo 60\nL legato one_third mf D2\nrate 4\n" +
                "auto roll one_third mf 1 F2\n");
    CHECK(hands(roll, 0.2) == "LRLRL"); /* F2 right of D2: the right hand first */
    /* a roll tied to a note of a written hand ends so that the hand plays it */
    parsed tied("tempo 60\nrate 4\nauto roll one_third mf 1 to\nL legato one_third f\n");
    std::string h = hands(tied, 0.2);
    REQUIRE(h.size() >= 3);
    CHECK(h.back() == 'L');
    for (size_t i = 1; i < h.size(); i++)
        CHECK(h[i] != h[i - 1]);
}

TEST_CASE("auto refuses a note no hand can play, at its line and column, saying why")
{
    std::string why;
    /* D2 (left), F2 (right), A2 must be the right hand's but it has just played */
    parsed crossing(std::string(FOUR) + "tempo 240\n" + note("D2") + note("F2") + note("A2"));
    CHECK(hands(crossing, 0.3, &why) == "error");
    CHECK(why.find("t.score:5:1: error: note 2 (auto): drum 3 stands to the right of drum 2") ==
          0);
    CHECK(why.find("the arms never cross") != std::string::npos);
    parsed crowded("tempo 240\nauto legato one_third mf 0.5\nauto legato one_third mf 0.5\n"
                   "auto legato one_third mf 0.5\n");
    CHECK(hands(crowded, 0.3, &why) == "error");
    CHECK(why.find("t.score:4:1: error: note 2 (auto): neither hand can play it") == 0);
}

TEST_CASE("both is one score note: an entry for each hand at one onset, the left hand on "
          "the drum further left")
{
    parsed two(std::string(FOUR) + "both legato one_third f F2+D3\n");
    REQUIRE(two.status == 0);
    REQUIRE(two.score.note_count == 2);
    const tp_score_note *n = two.score.notes;
    CHECK(n[0].index == 0);
    CHECK(n[1].index == 0);
    CHECK(n[0].onset_s == n[1].onset_s);
    CHECK((n[0].hand == TP_LEFT && n[0].drum == 1));
    CHECK((n[1].hand == TP_RIGHT && n[1].drum == 3));
    CHECK(n[0].sticking == TP_STICK_BOTH);
    parsed german(std::string(FOUR) + "setup german\nboth legato one_third f @2+@4\n");
    REQUIRE(german.status == 0);
    CHECK(german.score.notes[0].drum == 3); /* D3 stands on the left in the german setup */
    CHECK(german.score.notes[1].drum == 1);
    parsed one(std::string(FOUR) + "both legato one_third f A2\n");
    REQUIRE(one.status == 0);
    CHECK(one.score.notes[0].drum == 2);
    CHECK(one.score.notes[1].drum == 2);
    parsed plain("both legato one_third f\nR legato one_third f\n");
    REQUIRE(plain.status == 0);
    CHECK(plain.score.note_count == 3);
    CHECK(plain.score.notes[2].index == 1);
}

/* A five-drum set's outer drums stand past the player's sides (the arc
 * turns back towards the middle there): left and right go by the place
 * around the arc, not by the distance to the side. */
TEST_CASE("on a five-drum set the hands keep to the order around the arc: both and auto")
{
    const char *five = "drums 32:D2 29:F2 26:A2 23:D3 20:G3\n";
    for (const char *setup : {"american", "german"}) {
        INFO(setup);
        const bool german = std::string(setup) == "german";
        std::string text = std::string(five) + "setup " + setup + "\n";
        for (int k = 1; k <= 4; k++)
            text += "both legato one_third f @" + std::to_string(k) + "+@" +
                    std::to_string(k + 1) + "\n";
        parsed s(text);
        REQUIRE(s.status == 0);
        REQUIRE(s.score.note_count == 8);
        for (int k = 0; k < 4; k++) {
            /* american: the lower place on the left; german mirrored */
            CHECK(s.score.notes[2 * k].drum == (german ? k + 1 : k));
            CHECK(s.score.notes[2 * k + 1].drum == (german ? k : k + 1));
        }
        for (int a = 0; a < 5; a++)
            for (int b = 0; b < 5; b++)
                CHECK(tp_sticking_further_left(&s.score.set, a, b) == (german ? a > b : a < b));
    }
    /* alternating between the two leftmost drums, the left hand on the outer */
    std::string passage =
        std::string("tempo 240\n") + note("D2") + note("F2") + note("D2") + note("F2");
    parsed american(std::string(five) + passage);
    CHECK(hands(american) == "LRLR");
}

TEST_CASE("both refuses a roll, an unnamed drum in a set of tunings, and pitches not in the "
          "set, at the line and column")
{
    struct {
        std::string text, says;
    } cases[] = {
        {"both roll one_third f 2\n", "t.score:1:1: error: a double stop cannot be a roll"},
        {std::string(FOUR) + "both legato one_third f\n",
         "t.score:2:1: error: a double stop names its drums"},
        {std::string(FOUR) + "both legato one_third f F2+C3\n",
         "t.score:2:28: error: no drum is tuned to C3"},
        {std::string(FOUR) + "both legato one_third f F2+\n",
         "t.score:2:28: error: a double stop's drums are PITCH+PITCH"},
    };
    for (const auto &c : cases) {
        parsed s(c.text);
        INFO(c.text);
        CHECK(s.status == -1);
        CHECK(s.error().find(c.says) == 0);
    }
}

TEST_CASE("validate sticks auto notes with the planner's gap rule on the one drum")
{
    const tp_gesture_db &db = shipped_database();
    std::string fast = "tempo 150\n", slow = "tempo 60\n";
    for (int i = 0; i < 8; i++) {
        fast += "auto legato one_third f 0.5\n"; /* 0.2 s apart */
        slow += "auto legato one_third f\n";
    }
    parsed quick(fast), calm(slow);
    REQUIRE(quick.status == 0);
    REQUIRE(calm.status == 0);
    CHECK(tp_score_validate(&quick.score, &db, "t.score", &quick.err) == 0);
    CHECK(tp_score_validate(&calm.score, &db, "t.score", &calm.err) == 0);
    for (int i = 0; i < 8; i++) {
        CHECK(quick.score.notes[i].hand == (i % 2 ? TP_LEFT : TP_RIGHT));
        CHECK(calm.score.notes[i].hand == TP_RIGHT);
        CHECK(quick.score.notes[i].sticking == TP_STICK_CHOSEN);
    }
}
