/* The score parser (server/engine/score.h): every error class with its line and
 * column, the contract's onset rule on hand-computed cases, defaults and
 * aliases, and the text forms a score may come in (comments, CRLF, BOM, tabs).
 */
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>
#include <vector>

extern "C" {
#include "score.h"
}

namespace
{

const char *const performer_list[] = {"anna", "boris", "zoë"};
const tp_performer_names performers = {performer_list, 3};

/* A parse and its result, freed on scope exit. */
struct Parsed {
    int status;
    tp_score score;
    tp_error err;
    explicit Parsed(const std::string &text, const tp_performer_names *names = &performers)
    {
        status = tp_score_parse(text.c_str(), "t.score", names, &score, &err);
    }
    ~Parsed()
    {
        tp_score_free(&score);
    }
    Parsed(const Parsed &) = delete;
    Parsed &operator=(const Parsed &) = delete;
    const tp_score_note &note(int i) const
    {
        return score.notes[i];
    }
    std::string message() const
    {
        return err.msg;
    }
};

void check_error(const std::string &text, int line, int col, const std::string &words)
{
    Parsed p(text);
    INFO("score: " << text);
    INFO("message: " << p.message());
    REQUIRE(p.status == -1);
    CHECK(std::string(p.err.file) == "t.score");
    CHECK(p.err.line == line);
    CHECK(p.err.col == col);
    CHECK(p.message().find(words) != std::string::npos);
    CHECK(p.score.notes == nullptr);
    CHECK(p.score.note_count == 0);
}

std::string temp_file(const std::string &bytes)
{
    char path[] = "/tmp/test-score-XXXXXX";
    int fd = mkstemp(path);
    REQUIRE(fd >= 0);
    REQUIRE(write(fd, bytes.data(), bytes.size()) == (ssize_t)bytes.size());
    close(fd);
    return path;
}

} // namespace

/* ---- error classes ---------------------------------------------------------- */

TEST_CASE("an unknown word is reported at its line and column")
{
    check_error("tempo 90\n\n   roll 4\n", 3, 4, "unknown word 'roll'");
    check_error("R legato rim\nhit\n", 2, 1, "unknown word 'hit'");
}

TEST_CASE("a bad number is reported where it starts, and only whole finite decimals pass")
{
    check_error("tempo 9x0\n", 1, 7, "bad number '9x0'");
    check_error("R legato rim mf 1.5.2\n", 1, 17, "bad number");
    check_error("tempo 0x40\n", 1, 7, "bad number");
    check_error("tempo inf\n", 1, 7, "bad number");
    check_error("rest nan\n", 1, 6, "bad number");
    check_error("tempo 1e999\n", 1, 7, "too large");
    check_error("tempo .\n", 1, 7, "bad number");
    check_error("tempo 1e\n", 1, 7, "bad number");
    check_error("start 1,5\n", 1, 7, "bad number");
    Parsed ok("tempo +1.2e2\nR legato rim .5\n");
    REQUIRE(ok.status == 0);
    CHECK(ok.note(0).tempo_bpm == 120.0);
    CHECK(ok.note(0).beats == 0.5);
}

TEST_CASE("an unknown hand before a variation is named as a hand")
{
    check_error("X legato rim\n", 1, 1, "unknown hand 'X'");
    check_error("\tLeft staccato centre\n", 1, 2, "unknown hand 'Left'");
}

TEST_CASE("an unknown variation, location, grip or dynamic is reported at its word")
{
    check_error("R legatto rim\n", 1, 3, "unknown variation 'legatto'");
    check_error("L accent middle\n", 1, 10, "unknown location 'middle'");
    check_error("grip italian\n", 1, 6, "unknown grip 'italian'");
    check_error("dynamic fff\n", 1, 9, "unknown dynamic 'fff'");
    check_error("R legato rim loud 2\n", 1, 14, "unknown dynamic 'loud'");
}

TEST_CASE("an unknown performer is reported with the names the database knows")
{
    check_error("performer zed\n", 1, 11, "expected one of anna, boris, zoë");
    Parsed none("performer anna\n", nullptr);
    CHECK(none.status == -1);
    CHECK(none.message().find("names none") != std::string::npos);
    tp_performer_names empty = {nullptr, 0};
    Parsed empty_list("R legato rim\n", &empty);
    CHECK(empty_list.status == 0);
    CHECK(empty_list.note(0).performer == 0);
}

TEST_CASE("a missing field is reported just past the end of the line")
{
    check_error("R legato\n", 1, 9, "missing location");
    check_error("  R\n", 1, 4, "missing variation");
    check_error("tempo\n", 1, 6, "missing tempo");
    check_error("ramp 120   # to allegro\n", 1, 9, "missing ramp length");
    check_error("ramp\n", 1, 5, "missing ramp target");
    check_error("grip\n", 1, 5, "missing grip");
    check_error("dynamic\n", 1, 8, "missing dynamic");
    check_error("performer\n", 1, 10, "missing performer");
    check_error("start\n", 1, 6, "missing start");
}

TEST_CASE("an extra field is reported where it starts")
{
    check_error("R legato rim mf 1 2\n", 1, 19, "extra field '2'");
    check_error("R legato rim 1 mf\n", 1, 16, "extra field 'mf'");
    check_error("tempo 90 100\n", 1, 10, "extra field '100'");
    check_error("rest 1 2\n", 1, 8, "extra field");
    check_error("grip german french\n", 1, 13, "extra field");
    check_error("ramp 120 4 8\n", 1, 12, "extra field");
}

TEST_CASE("zero, negative or absurd beats are refused")
{
    check_error("R legato rim 0\n", 1, 14, "beats must be positive");
    check_error("R legato rim mf -0.5\n", 1, 17, "beats must be positive");
    check_error("rest 0\n", 1, 6, "beats must be positive");
    check_error("L tenuto centre 65\n", 1, 17, "at most 64");
    check_error("rest 100\n", 1, 6, "at most 64");
}

TEST_CASE("zero, negative or absurd tempi are refused")
{
    check_error("tempo 0\n", 1, 7, "tempo must be positive");
    check_error("tempo -90\n", 1, 7, "tempo must be positive");
    check_error("tempo 301\n", 1, 7, "at most 300");
    check_error("tempo 29.9\n", 1, 7, "at least 30");
    check_error("ramp 500 4\n", 1, 6, "at most 300");
}

TEST_CASE("a ramp of zero beats is refused")
{
    check_error("tempo 60\nramp 120 0\n", 2, 10, "ramp of zero beats");
    check_error("ramp 120 -2\n", 1, 10, "ramp beats");
}

TEST_CASE("a negative start and a start after the first event are refused")
{
    check_error("start -0.5\n", 1, 7, "must not be negative");
    check_error("R legato rim\n  start 2\n", 2, 3, "start after the first event (line 1)");
    check_error("rest\nstart 2\n", 2, 1, "start after the first event");
    check_error("start 1\nstart 2\n", 2, 1, "start given twice");
}

TEST_CASE("invalid UTF-8 is reported at its character column")
{
    check_error("R legato rim\ndynamic p\xff\n", 2, 10, "invalid UTF-8");
    check_error("# é\nperformer zoë \xc3\n", 2, 15, "invalid UTF-8");
    check_error("tempo 90 \xed\xa0\x80\n", 1, 10, "invalid UTF-8"); /* a surrogate */
    check_error("tempo 90 \xc0\xaf\n", 1, 10, "invalid UTF-8");     /* overlong */
}

TEST_CASE("columns count characters, not bytes, and a tab is one character")
{
    check_error("performer zoë extra\n", 1, 15, "extra field 'extra'");
    check_error("R\tlegato\tmiddle\n", 1, 10, "unknown location");
}

TEST_CASE("more than 100000 events are refused at the first one too many")
{
    std::string text = "tempo 300\n";
    for (int i = 0; i < 100000; i++)
        text += i % 2 ? "rest 0.25\n" : "R legato rim 0.25\n";
    Parsed full(text);
    REQUIRE(full.status == 0);
    CHECK(full.score.note_count == 50000);
    CHECK(full.score.rest_count == 50000);
    text += "L legato rim\n";
    check_error(text, 100002, 1, "too many events");
}

TEST_CASE("very long lines and words are handled and quoted short")
{
    std::string word(200000, 'x');
    Parsed p(word + "\n");
    REQUIRE(p.status == -1);
    CHECK(p.err.col == 1);
    CHECK(p.message().find("unknown word 'xxxx") != std::string::npos);
    CHECK(p.message().find("...'") != std::string::npos);
    Parsed spaced("R" + std::string(100000, ' ') + "legato rim # " + word + "\n");
    REQUIRE(spaced.status == 0);
    CHECK(spaced.score.note_count == 1);
    check_error(std::string(70000, ' ') + "R legato middle\n", 1, 70010, "unknown location");
    std::string many_words = "R legato rim mf 1";
    for (int i = 0; i < 500000; i++)
        many_words += " x";
    check_error(many_words + "\n", 1, 19, "extra field 'x'");
}

/* ---- onsets ---------------------------------------------------------------- */

TEST_CASE("without directives a note starts at 1 s at 90 bpm, german, mf, first performer")
{
    Parsed p("R legato one_third\n");
    REQUIRE(p.status == 0);
    REQUIRE(p.score.note_count == 1);
    const tp_score_note &n = p.note(0);
    CHECK(n.index == 0);
    CHECK(n.line == 1);
    CHECK(n.onset_s == 1.0);
    CHECK(n.tempo_bpm == 90.0);
    CHECK(n.beats == 1.0);
    CHECK(n.duration_s == Approx(60.0 / 90.0));
    CHECK(n.hand == TP_RIGHT);
    CHECK(n.variation == TP_LEGATO);
    CHECK(n.location == TP_ONE_THIRD);
    CHECK(n.grip == TP_GERMAN);
    CHECK(n.dynamic == TP_MF);
    CHECK(n.performer == 0);
    CHECK(p.score.start_s == 1.0);
    CHECK(p.score.end_s == Approx(1.0 + 60.0 / 90.0));
}

TEST_CASE("grip, dynamic and performer lines set the defaults of the notes that follow")
{
    Parsed p("R legato rim\ngrip french\ndynamic ff\nperformer zoë\n"
             "L accent centre\nL accent centre pp\nR staccato rim\n");
    REQUIRE(p.status == 0);
    REQUIRE(p.score.note_count == 4);
    CHECK(p.note(0).grip == TP_GERMAN);
    CHECK(p.note(0).dynamic == TP_MF);
    CHECK(p.note(0).performer == 0);
    CHECK(p.note(1).grip == TP_FRENCH);
    CHECK(p.note(1).dynamic == TP_FF);
    CHECK(p.note(1).performer == 2);
    CHECK(p.note(2).dynamic == TP_PP);
    CHECK(p.note(3).dynamic == TP_FF);
}

TEST_CASE("hands and locations accept their aliases")
{
    Parsed p("L legato centre\nleft tenuto center\nR accent rim\n"
             "right vertical_accent one_third\n");
    REQUIRE(p.status == 0);
    CHECK(p.note(0).hand == TP_LEFT);
    CHECK(p.note(1).hand == TP_LEFT);
    CHECK(p.note(2).hand == TP_RIGHT);
    CHECK(p.note(3).hand == TP_RIGHT);
    CHECK(p.note(0).location == TP_CENTRE);
    CHECK(p.note(1).location == TP_CENTRE);
    CHECK(p.note(3).variation == TP_VERTICAL_ACCENT);
}

TEST_CASE("at a steady tempo onsets step by 60 / tempo per beat from start")
{
    Parsed p("start 0.5\ntempo 120\nR legato rim\nL legato rim\nR legato rim\n");
    REQUIRE(p.status == 0);
    CHECK(p.note(0).onset_s == 0.5);
    CHECK(p.note(1).onset_s == 1.0);
    CHECK(p.note(2).onset_s == 1.5);
    CHECK(p.score.end_s == 2.0);
    Parsed zero("start 0\nR legato rim\n");
    CHECK(zero.note(0).onset_s == 0.0);
}

TEST_CASE("rests take time but are not numbered")
{
    Parsed p("tempo 60\nR legato rim\nrest\nL legato rim\nrest 2\nR legato rim 0.5\n");
    REQUIRE(p.status == 0);
    REQUIRE(p.score.note_count == 3);
    CHECK(p.score.rest_count == 2);
    CHECK(p.note(0).onset_s == 1.0);
    CHECK(p.note(1).index == 1);
    CHECK(p.note(1).onset_s == 3.0);
    CHECK(p.note(1).line == 4);
    CHECK(p.note(2).index == 2);
    CHECK(p.note(2).onset_s == 6.0);
    CHECK(p.note(2).duration_s == 0.5);
    CHECK(p.score.end_s == 6.5);
    Parsed rest_first("rest\nR legato rim\n");
    CHECK(rest_first.score.start_s == 1.0);
    CHECK(rest_first.note(0).onset_s == Approx(1.0 + 60.0 / 90.0));
}

TEST_CASE("fractional beats last their fraction of a beat")
{
    Parsed p("tempo 120\nR legato rim 0.5\nL legato rim 1.5\nR legato rim 0.25\n");
    REQUIRE(p.status == 0);
    CHECK(p.note(0).onset_s == 1.0);
    CHECK(p.note(1).onset_s == 1.25);
    CHECK(p.note(2).onset_s == 2.0);
    CHECK(p.note(2).duration_s == 0.125);
    CHECK(p.score.end_s == 2.125);
}

TEST_CASE("a ramp up moves the tempo linearly per beat and then holds the target")
{
    /* from 60 to 120 over 4 beats: events at j = 0..5 beats have
     * 60, 75, 90, 105, 120, 120 bpm */
    Parsed p("tempo 60\nramp 120 4\n"
             "R legato rim\nL legato rim\nR legato rim\nL legato rim\nR legato rim\n"
             "L legato rim\n");
    REQUIRE(p.status == 0);
    const double tempo[] = {60, 75, 90, 105, 120, 120};
    double onset = 1.0;
    for (int k = 0; k < 6; k++) {
        INFO("note " << k);
        CHECK(p.note(k).tempo_bpm == Approx(tempo[k]));
        CHECK(p.note(k).onset_s == Approx(onset));
        onset += 60.0 / tempo[k];
    }
    CHECK(p.note(3).onset_s == Approx(1.0 + 1.0 + 0.8 + 2.0 / 3.0));
    CHECK(p.score.end_s == Approx(onset));
}

TEST_CASE("a ramp down counts fractional beats from the ramp's first event")
{
    /* 120 -> 60 over 2 beats, half-beat notes: j = 0, 0.5, 1, 1.5, 2 */
    Parsed p("tempo 120\nramp 60 2\nR legato rim 0.5\nL legato rim 0.5\n"
             "R legato rim 0.5\nL legato rim 0.5\nR legato rim 0.5\n");
    REQUIRE(p.status == 0);
    const double tempo[] = {120, 105, 90, 75, 60};
    const double onset[] = {1.0, 1.25, 1.25 + 30.0 / 105.0, 1.25 + 30.0 / 105.0 + 1.0 / 3.0,
                            1.25 + 30.0 / 105.0 + 1.0 / 3.0 + 0.4};
    for (int k = 0; k < 5; k++) {
        INFO("note " << k);
        CHECK(p.note(k).tempo_bpm == Approx(tempo[k]));
        CHECK(p.note(k).onset_s == Approx(onset[k]));
    }
    CHECK(p.score.end_s == Approx(onset[4] + 0.5));
}

TEST_CASE("a ramp counts rests, and an event past the ramp's end takes the target")
{
    /* 60 -> 120 over 3 beats: j = 0, 2 (a rest), 4 */
    Parsed p("tempo 60\nramp 120 3\nR legato rim 2\nrest 2\nL legato rim\n");
    REQUIRE(p.status == 0);
    CHECK(p.note(0).tempo_bpm == 60.0);
    CHECK(p.note(1).onset_s == Approx(1.0 + 2.0 + 2.0 * 60.0 / 100.0));
    CHECK(p.note(1).tempo_bpm == Approx(120.0));
}

TEST_CASE("a tempo line cuts a running ramp")
{
    Parsed p("tempo 60\nramp 120 4\nR legato rim\nL legato rim\ntempo 100\n"
             "R legato rim\nL legato rim\n");
    REQUIRE(p.status == 0);
    CHECK(p.note(1).tempo_bpm == Approx(75.0));
    CHECK(p.note(2).tempo_bpm == 100.0);
    CHECK(p.note(3).tempo_bpm == 100.0);
    CHECK(p.note(3).onset_s == Approx(1.0 + 1.0 + 0.8 + 0.6));
}

TEST_CASE("a ramp inside a ramp starts from the tempo reached")
{
    /* 60 -> 120 over 4 beats, two notes in (next would be 90), then 90 -> 60 over 2 */
    Parsed p("tempo 60\nramp 120 4\nR legato rim\nL legato rim\nramp 60 2\n"
             "R legato rim\nL legato rim\nR legato rim\nL legato rim\n");
    REQUIRE(p.status == 0);
    const double tempo[] = {60, 75, 90, 75, 60, 60};
    for (int k = 0; k < 6; k++) {
        INFO("note " << k);
        CHECK(p.note(k).tempo_bpm == Approx(tempo[k]));
    }
}

/* ---- text forms ------------------------------------------------------------ */

TEST_CASE("comments, blank lines, CRLF, a BOM and tabs are read as plain text")
{
    Parsed p("\xEF\xBB\xBF# a score\r\n\r\n\ttempo\t120  # allegro\r\n"
             "R legato rim#no space\r\n   \t\r\nL accent centre ff 2\r\n");
    REQUIRE(p.status == 0);
    REQUIRE(p.score.note_count == 2);
    CHECK(p.note(0).tempo_bpm == 120.0);
    CHECK(p.note(0).line == 4);
    CHECK(p.note(1).dynamic == TP_FF);
    CHECK(p.note(1).beats == 2.0);
    check_error("\xEF\xBB\xBF"
                "drum\r\n",
                1, 1, "unknown word 'drum'");
    check_error("R legato\r\n", 1, 9, "missing location");
}

TEST_CASE("a score with no events is valid and ends where it starts")
{
    Parsed p("# nothing yet\nstart 2\ntempo 100\n");
    REQUIRE(p.status == 0);
    CHECK(p.score.note_count == 0);
    CHECK(p.score.notes == nullptr);
    CHECK(p.score.start_s == 2.0);
    CHECK(p.score.end_s == 2.0);
    Parsed empty("");
    CHECK(empty.status == 0);
    CHECK(empty.score.end_s == 1.0);
}

TEST_CASE("loading a file parses it and names the file in errors")
{
    std::string good = temp_file("tempo 120\nR legato rim\nL legato rim\n");
    tp_score score;
    tp_error err;
    REQUIRE(tp_score_load(good.c_str(), &performers, &score, &err) == 0);
    CHECK(score.note_count == 2);
    CHECK(score.notes[1].onset_s == 1.5);
    tp_score_free(&score);

    std::string bad = temp_file("R legato\n");
    CHECK(tp_score_load(bad.c_str(), &performers, &score, &err) == -1);
    CHECK(std::string(err.file) == bad);
    CHECK(err.line == 1);
    CHECK(err.col == 9);

    std::string nul = temp_file(std::string("tempo 90\nR leg\0ato rim\n", 22));
    CHECK(tp_score_load(nul.c_str(), &performers, &score, &err) == -1);
    CHECK(err.line == 2);
    CHECK(err.col == 6);
    CHECK(std::string(err.msg).find("NUL") != std::string::npos);
    CHECK(score.notes == nullptr);

    std::string latin1 = temp_file("# caf\xe9\n");
    CHECK(tp_score_load(latin1.c_str(), &performers, &score, &err) == -1);
    CHECK(std::string(err.file) == latin1);
    CHECK(std::string(err.msg).find("UTF-8") != std::string::npos);

    for (const std::string &path : {good, bad, nul, latin1})
        unlink(path.c_str());
    CHECK(tp_score_load(good.c_str(), &performers, &score, &err) == -1);
    CHECK(std::string(err.file) == good);
    CHECK(std::string(err.msg).find("cannot open") != std::string::npos);
}

/* ---- a set of drums ----------------------------------------------------------- */

namespace
{

const char *const standard_four = "drums 32:D2 29:F2 26:A2 23:D3\n";

double note_hz(const char *name)
{
    double hz = 0.0;
    REQUIRE(tp_pitch_parse(name, &hz) == 0);
    return hz;
}

/* One shipped note or score line in the form of tests/unit/shipped-notes.tsv. */
std::string note_fields(const std::string &file, const tp_score_note &n)
{
    char line[512];
    snprintf(line, sizeof line,
             "%s\t%d\t%d\t%d\t%.17g\t%.17g\t%.17g\t%.17g\t%d\t%d\t%d\t%d\t%d\t%d", file.c_str(),
             n.index, n.line, n.col, n.onset_s, n.beats, n.duration_s, n.tempo_bpm, (int)n.hand,
             (int)n.grip, (int)n.variation, (int)n.location, (int)n.dynamic, n.performer);
    return line;
}

std::string score_fields(const std::string &file, const tp_score &s)
{
    char line[512];
    snprintf(line, sizeof line, "%s\tscore\t%d\t%d\t%.17g\t%.17g", file.c_str(), s.note_count,
             s.rest_count, s.start_s, s.end_s);
    return line;
}

} // namespace

TEST_CASE("note names and frequencies give equal-tempered pitches from A4 = 440 Hz")
{
    CHECK(note_hz("A4") == Approx(440.0));
    CHECK(note_hz("C4") == Approx(261.63).epsilon(1e-4));
    CHECK(note_hz("A2") == Approx(110.0));
    CHECK(note_hz("Bb2") == Approx(116.54).epsilon(1e-4));
    CHECK(note_hz("A#2") == Approx(note_hz("Bb2")));
    CHECK(note_hz("C#3") == Approx(138.59).epsilon(1e-4));
    CHECK(note_hz("Cb4") == Approx(note_hz("B3")));
    CHECK(note_hz("D2") == Approx(73.416).epsilon(1e-4));
    CHECK(note_hz("110Hz") == 110.0);
    CHECK(note_hz("146.8Hz") == 146.8);
    double hz;
    for (const char *bad : {"H2", "C", "c4", "C10", "C##4", "Bb", "C-1", "0Hz", "Hz", "110hz",
                            "110 Hz", "-5Hz", "1e2Hz", "F2x"})
        CHECK(tp_pitch_parse(bad, &hz) == -1);
    char name[16];
    CHECK(std::string(tp_pitch_name(note_hz("F#2"), name, sizeof name)) == "F#2");
    CHECK(std::string(tp_pitch_name(note_hz("Bb2"), name, sizeof name)) == "Bb2");
    CHECK(std::string(tp_pitch_name(150.0, name, sizeof name)) == "D3+37c");
}

TEST_CASE("each drum's range is its fifth and the semitone below, by size")
{
    double low_hz, high_hz;
    const struct {
        double size_in;
        const char *low, *high;
    } ranges[] = {{32, "C#2", "A2"}, {29, "E2", "C3"}, {26, "A2", "F3"},
                  {23, "C#3", "A3"}, {20, "E3", "C4"}, {34, "B1", "G2"}};
    for (const auto &r : ranges) {
        INFO(r.size_in << " inches");
        tp_drum_range_hz(r.size_in, &low_hz, &high_hz);
        CHECK(low_hz == Approx(note_hz(r.low)));
        CHECK(high_hz == Approx(note_hz(r.high)));
        CHECK(tp_drum_in_range(r.size_in, note_hz(r.low)));
        CHECK(tp_drum_in_range(r.size_in, note_hz(r.high)));
        CHECK_FALSE(tp_drum_in_range(r.size_in, 0.99 * note_hz(r.low)));
        CHECK_FALSE(tp_drum_in_range(r.size_in, 1.01 * note_hz(r.high)));
    }
    tp_drum_range_hz(27.5, &low_hz, &high_hz); /* half way from A2 (26") to E2 (29") */
    CHECK(low_hz == Approx(110.0 * std::pow(2.0, -2.5 / 12)));
    CHECK(tp_drum_radius_m(26) == 0.33);
    CHECK(tp_drum_radius_m(32) == Approx(0.4064).epsilon(1e-3)); /* 32 inches across */
}

TEST_CASE("the pedal needs half a second and a tenth a semitone, nothing for no change")
{
    CHECK(tp_pedal_time_s(note_hz("F2"), note_hz("Bb2")) == Approx(1.0)); /* a fourth */
    CHECK(tp_pedal_time_s(note_hz("Bb2"), note_hz("F2")) == Approx(1.0));
    CHECK(tp_pedal_time_s(note_hz("F2"), note_hz("F#2")) == Approx(0.6));
    CHECK(tp_pedal_time_s(110.0, 110.0) == 0.0);
}

TEST_CASE("without a drums line every note plays one 26-inch drum at 150 Hz")
{
    Parsed p("R legato rim\nL accent centre\n");
    REQUIRE(p.status == 0);
    CHECK(p.score.set.count == 1);
    CHECK(p.score.set.setup == TP_SETUP_AMERICAN);
    CHECK(p.score.set.drums[0].size_in == 26.0);
    CHECK(p.score.set.drums[0].radius_m == 0.33);
    CHECK(p.score.set.drums[0].pitch_hz == 150.0);
    CHECK(p.score.set_line == 0);
    CHECK(p.score.tuning_count == 0);
    for (int i = 0; i < 2; i++) {
        CHECK(p.note(i).drum == 0);
        CHECK(p.note(i).pitch_hz == 150.0);
    }
    Parsed named("R legato rim 150Hz\nL legato rim @1\nR legato rim @26\n");
    REQUIRE(named.status == 0);
    for (int i = 0; i < 3; i++)
        CHECK(named.note(i).drum == 0);
}

TEST_CASE("the shipped scores parse to the same notes as before the set of drums")
{
    /* tests/unit/shipped-notes.tsv: every field of every note of the shipped
     * scores as the parser read them before it knew a set of drums (a score
     * line: file, "score", notes, rests, start, end; a note line: file,
     * index, line, col, onset, beats, duration, tempo, hand, grip, variation,
     * location, dynamic, performer) */
    FILE *f = fopen("tests/unit/shipped-notes.tsv", "r");
    REQUIRE(f != nullptr);
    std::vector<std::string> expected, files;
    char buf[1024];
    while (fgets(buf, sizeof buf, f)) {
        std::string line(buf);
        line.erase(line.find_last_not_of("\n") + 1);
        expected.push_back(line);
        std::string file = line.substr(0, line.find('\t'));
        if (files.empty() || files.back() != file)
            files.push_back(file);
    }
    fclose(f);
    REQUIRE(files.size() >= 11);
    const char *const names[] = {"anna", "boris", "carl"}; /* the shipped database's */
    const tp_performer_names shipped = {names, 3};
    std::vector<std::string> parsed;
    for (const std::string &file : files) {
        tp_score score;
        tp_error err;
        int status = tp_score_load(file.c_str(), &shipped, &score, &err);
        INFO(file << ": " << err.msg);
        REQUIRE(status == 0);
        parsed.push_back(score_fields(file, score));
        for (int i = 0; i < score.note_count; i++) {
            parsed.push_back(note_fields(file, score.notes[i]));
            CHECK(score.notes[i].drum == 0);
            CHECK(score.notes[i].pitch_hz == TP_DEFAULT_DRUM_PITCH_HZ);
        }
        CHECK(score.set.count == 1);
        tp_score_free(&score);
    }
    REQUIRE(parsed.size() == expected.size());
    for (size_t i = 0; i < parsed.size(); i++)
        CHECK(parsed[i] == expected[i]);
}

TEST_CASE("a drums line lists the set by place, with each drum's size, radius and tuning")
{
    Parsed p(std::string(standard_four) + "setup german\nR legato rim\n");
    REQUIRE(p.status == 0);
    const tp_drum_set &set = p.score.set;
    REQUIRE(set.count == 4);
    CHECK(set.setup == TP_SETUP_GERMAN);
    CHECK(p.score.set_line == 1);
    const double sizes[] = {32, 29, 26, 23};
    const char *const pitches[] = {"D2", "F2", "A2", "D3"};
    for (int i = 0; i < 4; i++) {
        CHECK(set.drums[i].size_in == sizes[i]);
        CHECK(set.drums[i].radius_m == Approx(0.33 * sizes[i] / 26));
        CHECK(set.drums[i].pitch_hz == Approx(note_hz(pitches[i])));
    }
    CHECK(p.note(0).drum == 0);
    CHECK(p.note(0).pitch_hz == Approx(note_hz("D2")));
    Parsed five("drums 32:D2 29:F2 26:A2 23:D3 20:G3\nsetup american\n");
    REQUIRE(five.status == 0);
    CHECK(five.score.set.count == 5);
    CHECK(five.score.set.setup == TP_SETUP_AMERICAN);
    Parsed one("drums 26:110Hz\nR legato rim A2\n");
    REQUIRE(one.status == 0);
    CHECK(one.score.set.count == 1);
    CHECK(one.note(0).pitch_hz == 110.0);
}

TEST_CASE("a note's pitch picks the drum tuned to it, and @DRUM names a drum by place or size")
{
    Parsed p(std::string(standard_four) + "R legato rim F2\nL legato rim D3\nR legato rim @1\n"
                                          "L legato rim @26\nR legato rim ff 2 110Hz\n"
                                          "L legato rim 0.5 @29\n");
    REQUIRE(p.status == 0);
    const int drums[] = {1, 3, 0, 2, 2, 1};
    const char *const pitches[] = {"F2", "D3", "D2", "A2", "A2", "F2"};
    for (int i = 0; i < 6; i++) {
        INFO("note " << i);
        CHECK(p.note(i).drum == drums[i]);
        CHECK(p.note(i).pitch_hz == Approx(note_hz(pitches[i])));
    }
    CHECK(p.note(4).dynamic == TP_FF);
    CHECK(p.note(4).beats == 2.0);
    CHECK(p.note(5).beats == 0.5);
}

TEST_CASE("a sharp in a note name is not a comment; a # anywhere else is")
{
    Parsed p("drums 32:C#2 29:F#2 26:A2 # three drums\n"
             "R legato rim C#2#the low one\nL legato rim F#2 # x\nR legato rim#F#2\n");
    REQUIRE(p.status == 0);
    REQUIRE(p.score.note_count == 3);
    CHECK(p.score.set.drums[0].pitch_hz == Approx(note_hz("C#2")));
    CHECK(p.score.set.drums[1].pitch_hz == Approx(note_hz("F#2")));
    CHECK(p.note(0).drum == 0);
    CHECK(p.note(1).drum == 1);
    CHECK(p.note(2).drum == 0); /* the right hand's previous drum: the rest is a comment */
    check_error("drums 29:F2 26:A2\nR legato rim F#\n", 2, 14, "unknown pitch 'F'");
}

TEST_CASE("a note with neither plays the drum of the hand's previous note, the first at first")
{
    Parsed p(std::string(standard_four) +
             "R legato rim\nL legato rim\nR legato rim D3\nL legato rim A2\nR legato rim\n"
             "L accent centre ff\nrest\nR legato rim\n");
    REQUIRE(p.status == 0);
    const int drums[] = {0, 0, 3, 2, 3, 2, 3};
    for (int i = 0; i < 7; i++) {
        INFO("note " << i);
        CHECK(p.note(i).drum == drums[i]);
    }
}

TEST_CASE("of two drums tuned alike a pitch keeps the hand on its own drum")
{
    Parsed p("drums 29:A2 26:A2\nR legato rim A2\nL legato rim @2\nL legato rim A2\n"
             "R legato rim A2\n");
    REQUIRE(p.status == 0);
    CHECK(p.note(0).drum == 0);
    CHECK(p.note(2).drum == 1);
    CHECK(p.note(3).drum == 0);
}

TEST_CASE("a tune retunes its drum from the next event on, after the pedal's time")
{
    Parsed p(std::string(standard_four) + "tempo 60\nR legato rim F2\ntune 2 Bb2\n"
                                          "L legato rim D2\nrest\nR legato rim Bb2\n"
                                          "L legato rim @29\n");
    REQUIRE(p.status == 0);
    REQUIRE(p.score.tuning_count == 1);
    const tp_score_tuning &t = p.score.tunings[0];
    CHECK(t.line == 4);
    CHECK(t.drum == 1);
    CHECK(t.from_hz == Approx(note_hz("F2")));
    CHECK(t.pitch_hz == Approx(note_hz("Bb2")));
    CHECK(t.start_s == 2.0);
    CHECK(t.ready_s == Approx(3.0));
    CHECK(p.note(0).pitch_hz == Approx(note_hz("F2")));
    CHECK(p.note(2).drum == 1);
    CHECK(p.note(2).pitch_hz == Approx(note_hz("Bb2")));
    CHECK(p.note(3).pitch_hz == Approx(note_hz("Bb2")));
    CHECK(p.score.set.drums[1].pitch_hz == Approx(note_hz("F2"))); /* the first tuning */

    Parsed by_size(std::string(standard_four) + "tune 29 G2\nrest 2\nR legato rim G2\n");
    REQUIRE(by_size.status == 0);
    CHECK(by_size.note(0).drum == 1);
}

TEST_CASE("a retune waits for the drum's previous one, and two tunes before an event are one")
{
    Parsed p(std::string(standard_four) + "tempo 60\ntune 2 G2\nrest 0.5\ntune 2 A2\nrest 3\n"
                                          "R legato rim A2\n");
    REQUIRE(p.status == 0);
    REQUIRE(p.score.tuning_count == 2);
    CHECK(p.score.tunings[0].ready_s == Approx(1.0 + 0.7));
    CHECK(p.score.tunings[1].start_s == Approx(1.7)); /* not at 1.5 s */
    CHECK(p.score.tunings[1].ready_s == Approx(1.7 + 0.7));

    Parsed merged(std::string(standard_four) + "tune 2 G2\ntune 2 Bb2\nrest 2\n");
    REQUIRE(merged.status == 0);
    REQUIRE(merged.score.tuning_count == 1);
    CHECK(merged.score.tunings[0].from_hz == Approx(note_hz("F2")));
    CHECK(merged.score.tunings[0].pitch_hz == Approx(note_hz("Bb2")));
    CHECK(merged.score.tunings[0].line == 3);
    CHECK(merged.score.tunings[0].ready_s == Approx(1.0 + 1.0));
    Parsed at_end(std::string(standard_four) + "R legato rim\ntune 1 E2\n");
    REQUIRE(at_end.status == 0);
    CHECK(at_end.score.tunings[0].start_s == at_end.score.end_s);
}

TEST_CASE("a drum that must sound before its pedal can have moved is refused, saying when")
{
    std::string four(standard_four);
    std::string early = four + "tempo 120\nR legato rim F2\ntune 2 Bb2\nL legato rim D2\n"
                               "R legato rim\n";
    check_error(early, 6, 1, "drum 2 is retuned to Bb2 by the tune on line 4");
    check_error(early, 6, 1,
                "the pedal moves from 1.500 s for 1.00 s, so the drum can sound from 2.500 s "
                "on, not at 2.000 s");
    check_error(four + "tempo 120\ntune 2 Bb2\nL legato rim D2\nR legato rim Bb2\n", 5, 14,
                "can sound from 2.000 s on, not at 1.500 s");
    check_error(four + "tune 2 G2\nR legato rim @2\n", 3, 14, "from 1.000 s for 0.70 s");
}

TEST_CASE("drums lines with bad drums are refused at the size or pitch at fault")
{
    check_error("drums\n", 1, 6, "missing drums (SIZE:PITCH");
    check_error("drums 32\n", 1, 7, "bad drum '32': expected SIZE:PITCH");
    check_error("drums 32:D2 :F2\n", 1, 13, "missing drum size");
    check_error("drums 32:\n", 1, 10, "missing the pitch of the 32-inch drum");
    check_error("drums 3x:D2\n", 1, 7, "bad number '3x'");
    check_error("drums 32:D2 40:D2\n", 1, 13, "drum size 40 inches is outside 20..34");
    check_error("drums 19.5:G3\n", 1, 7, "outside 20..34");
    check_error("drums 32:D2 29:Q2\n", 1, 16, "unknown pitch 'Q2': expected a note name");
    check_error(
        "drums 26:D2\n", 1, 10,
        "pitch D2 (73.4 Hz) is outside the 26-inch drum's range A2..F3 (110.0..174.6 Hz)");
    check_error("drums 32:D2 29:F2 26:A2 23:D3 20:G3 20:A3\n", 1, 37,
                "more than 5 drums: a set has 1 to 5");
    check_error("drums 26:E3 # the same\n R legato rim\ndrums 26:F3\n", 3, 1,
                "drums after the first event (line 2)");
    check_error("drums 26:E3\ndrums 26:F3\n", 2, 1, "drums given twice (first on line 1)");
    check_error("tune 1 E3\ndrums 26:F3\n", 2, 1, "drums after a tune (line 1)");
    check_error("setup\n", 1, 6, "missing setup (american or german)");
    check_error("setup british\n", 1, 7,
                "unknown setup 'british': expected american or german");
    check_error("setup german american\n", 1, 14, "extra field");
    check_error("rest\nsetup german\n", 2, 1, "setup after the first event (line 1)");
}

TEST_CASE("a note's pitch or drum not in the set is refused at its word")
{
    std::string four(standard_four);
    check_error("R legato rim F2\n", 1, 14,
                "pitch F2 (87.3 Hz) is outside every drum's range (drums of 26 inches)");
    check_error(four + "R legato rim C5\n", 2, 14,
                "outside every drum's range (drums of 32, "
                "29, 26, 23 inches)");
    check_error(four + "R legato rim G2\n", 2, 14,
                "no drum is tuned to G2 (98.0 Hz) here: the drums are tuned to D2, F2, A2, D3");
    check_error(four + "R legato rim Fx2\n", 2, 14, "unknown pitch 'Fx2'");
    check_error(four + "R legato rim 1 99xHz\n", 2, 16, "unknown pitch '99xHz'");
    check_error(
        four + "R legato rim @5\n", 2, 14,
        "no drum '@5' in the set: expected its place (1..4) or its size (32, 29, 26, 23)");
    check_error(four + "R legato rim @30\n", 2, 14, "no drum '@30'");
    check_error(four + "R legato rim @\n", 2, 14, "unknown drum '@'");
    check_error(four + "R legato rim @two\n", 2, 14, "unknown drum '@two'");
    check_error("drums 26:D3 26:E3\nR legato rim @26\n", 2, 14,
                "2 drums are 26 inches: name the drum by its place (1..2)");
    check_error(four + "R legato rim D2 @1\n", 2, 17, "extra field '@1'");
    check_error(four + "R legato rim D2 ff\n", 2, 17, "extra field 'ff'");
    check_error(four + "R legato rim D2 2\n", 2, 17, "extra field '2'");
    check_error(four + "R legato rim loud D2\n", 2, 14,
                "unknown dynamic 'loud': expected pp, p, mp, mf, f, ff, a number of beats, a "
                "pitch or @DRUM");
    check_error(four + "tune\n", 2, 5, "missing the drum to tune");
    check_error(four + "tune 2\n", 2, 7, "missing the pitch to tune it to");
    check_error(four + "tune 2 G2 now\n", 2, 11, "extra field 'now': expected tune DRUM PITCH");
    check_error(four + "tune 6 G2\n", 2, 6, "no drum '6' in the set");
    check_error(four + "tune 2 C4\n", 2, 8,
                "pitch C4 (261.6 Hz) is outside the 29-inch drum's range E2..C3");
}
