/* The daemon's OSC address space, score-path security, loop clock and
 * subscriber set (osc_protocol.h, osc_paths.h, osc_clock.h,
 * osc_subscribers.h), without the network. */
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <string>
#include <time.h>
#include <unistd.h>

extern "C" {
#include "drum_set.h"
#include "osc_clock.h"
#include "file_read.h"
#include "osc_paths.h"
#include "osc_protocol.h"
#include "osc_subscribers.h"
}

/* Parses a message built by liblo, as the daemon's handler sees it. */
static int parse(const char *address, lo_message message, tp_osc_command *command,
                 tp_error *err)
{
    int status =
        tp_osc_parse(address, lo_message_get_types(message), lo_message_get_argv(message),
                     lo_message_get_argc(message), command, err);
    lo_message_free(message);
    return status;
}

TEST_CASE("a port given as an int or as a whole float subscribes alike")
{
    tp_osc_command command;
    tp_error err;
    lo_message as_int = lo_message_new();
    lo_message_add_int32(as_int, 9001);
    REQUIRE(parse("/subscribe", as_int, &command, &err) == 0);
    CHECK(command.kind == TP_OSC_SUBSCRIBE);
    CHECK(command.port == 9001);
    CHECK(command.host[0] == '\0');
    lo_message as_float = lo_message_new();
    lo_message_add_float(as_float, 9001.0f);
    REQUIRE(parse("/subscribe", as_float, &command, &err) == 0);
    CHECK(command.port == 9001);
}

TEST_CASE("a port with a fraction, out of range or as a string is refused")
{
    tp_osc_command command;
    tp_error err;
    lo_message fraction = lo_message_new();
    lo_message_add_float(fraction, 9001.5f);
    CHECK(parse("/subscribe", fraction, &command, &err) == -1);
    CHECK(std::string(err.msg).find("expected i port or s host i port") != std::string::npos);
    lo_message too_big = lo_message_new();
    lo_message_add_int32(too_big, 70000);
    CHECK(parse("/subscribe", too_big, &command, &err) == -1);
    CHECK(std::string(err.msg).find("out of range") != std::string::npos);
    lo_message beyond_int = lo_message_new();
    lo_message_add_double(beyond_int, 2.94e14);
    CHECK(parse("/subscribe", beyond_int, &command, &err) == -1);
    CHECK(std::string(err.msg).find("out of range") != std::string::npos);
    lo_message text = lo_message_new();
    lo_message_add_string(text, "9001");
    CHECK(parse("/subscribe", text, &command, &err) == -1);
}

TEST_CASE("a subscription may name its host")
{
    tp_osc_command command;
    tp_error err;
    lo_message message = lo_message_new();
    lo_message_add_string(message, "127.0.0.1");
    lo_message_add_float(message, 9100.0f);
    REQUIRE(parse("/unsubscribe", message, &command, &err) == 0);
    CHECK(command.kind == TP_OSC_UNSUBSCRIBE);
    CHECK(std::string(command.host) == "127.0.0.1");
    CHECK(command.port == 9100);
    lo_message bad_host = lo_message_new();
    lo_message_add_string(bad_host, "host;rm -rf");
    lo_message_add_int32(bad_host, 9100);
    CHECK(parse("/subscribe", bad_host, &command, &err) == -1);
}

TEST_CASE("a subscriber's host is a numeric address or localhost, never a name to look up")
{
    tp_osc_command command;
    tp_error err;
    lo_message local = lo_message_new();
    lo_message_add_string(local, "localhost");
    lo_message_add_int32(local, 9001);
    REQUIRE(parse("/subscribe", local, &command, &err) == 0);
    CHECK(std::string(command.host) == "127.0.0.1");
    lo_message name = lo_message_new();
    lo_message_add_string(name, "example.org");
    lo_message_add_int32(name, 9001);
    CHECK(parse("/subscribe", name, &command, &err) == -1);
    CHECK(std::string(err.msg).find("expected a numeric IPv4 address") != std::string::npos);
}

TEST_CASE("an unknown address is refused by name")
{
    tp_osc_command command;
    tp_error err;
    CHECK(parse("/explode", lo_message_new(), &command, &err) == -1);
    CHECK(std::string(err.msg) == "unknown address /explode");
}

TEST_CASE("a hit takes its optional words and leaves the others to the defaults")
{
    tp_osc_command command;
    tp_error err;
    lo_message message = lo_message_new();
    lo_message_add_string(message, "L");
    lo_message_add_string(message, "staccato");
    REQUIRE(parse("/hit", message, &command, &err) == 0);
    CHECK(command.kind == TP_OSC_HIT);
    CHECK(command.hit.hand == TP_LEFT);
    CHECK(command.hit.variation == TP_STACCATO);
    CHECK(command.hit.location == -1);
    CHECK(command.hit.dynamic == -1);
    lo_message full = lo_message_new();
    lo_message_add_string(full, "right");
    lo_message_add_string(full, "accent");
    lo_message_add_string(full, "rim");
    lo_message_add_string(full, "ff");
    REQUIRE(parse("/hit", full, &command, &err) == 0);
    CHECK(command.hit.location == TP_RIM);
    CHECK(command.hit.dynamic == TP_FF);
}

TEST_CASE("a hit with an unknown word or too many arguments is refused")
{
    tp_osc_command command;
    tp_error err;
    lo_message message = lo_message_new();
    lo_message_add_string(message, "R");
    lo_message_add_string(message, "karate");
    CHECK(parse("/hit", message, &command, &err) == -1);
    CHECK(std::string(err.msg).find("unknown variation 'karate'") != std::string::npos);
    lo_message nothing = lo_message_new();
    CHECK(parse("/hit", nothing, &command, &err) == -1);
    lo_message many = lo_message_new();
    for (int i = 0; i < 5; i++)
        lo_message_add_string(many, "R");
    CHECK(parse("/hit", many, &command, &err) == -1);
}

/* A /hit of the given words. */
static int parse_hit_words(std::initializer_list<const char *> words, tp_osc_command *command,
                           tp_error *err)
{
    lo_message message = lo_message_new();
    for (const char *word : words)
        lo_message_add_string(message, word);
    return parse("/hit", message, command, err);
}

TEST_CASE("a hit's last word may name its drum by pitch or as @DRUM")
{
    tp_osc_command command;
    tp_error err;
    REQUIRE(parse_hit_words({"R", "A2"}, &command, &err) == 0);
    CHECK(command.hit.drum.by == TP_OSC_DRUM_PITCH);
    CHECK(command.hit.drum.value == Approx(110.0));
    CHECK(command.hit.variation == -1);
    REQUIRE(parse_hit_words({"L", "accent", "rim", "ff", "146.8Hz"}, &command, &err) == 0);
    CHECK(command.hit.drum.value == Approx(146.8));
    CHECK(command.hit.dynamic == TP_FF);
    REQUIRE(parse_hit_words({"R", "legato", "@29"}, &command, &err) == 0);
    CHECK(command.hit.drum.by == TP_OSC_DRUM_NUMBER);
    CHECK(command.hit.drum.value == 29);
    CHECK(command.hit.variation == TP_LEGATO);
    REQUIRE(parse_hit_words({"R", "legato", "one_third", "f"}, &command, &err) == 0);
    CHECK(command.hit.drum.by == TP_OSC_DRUM_NONE);
    CHECK(command.hit.dynamic == TP_F);
}

TEST_CASE("a hit's malformed pitch or drum is refused, saying what was expected")
{
    tp_osc_command command;
    tp_error err;
    CHECK(parse_hit_words({"R", "Cx2"}, &command, &err) == -1);
    CHECK(std::string(err.msg).find("pitch 'Cx2': expected a note name") != std::string::npos);
    CHECK(parse_hit_words({"R", "@0"}, &command, &err) == -1);
    CHECK(std::string(err.msg).find("drum '@0': expected @ and a place") != std::string::npos);
    CHECK(parse_hit_words({"R", "@2.5"}, &command, &err) == -1);
    CHECK(parse_hit_words({"R", "legato", "rim", "ff", "staccato"}, &command, &err) == -1);
}

TEST_CASE("a tune takes a drum as an int or a whole float, and a pitch or Hz")
{
    tp_osc_command command;
    tp_error err;
    lo_message named = lo_message_new();
    lo_message_add_float(named, 2.0f);
    lo_message_add_string(named, "Bb2");
    REQUIRE(parse("/tune", named, &command, &err) == 0);
    CHECK(command.kind == TP_OSC_TUNE);
    CHECK(command.tune.drum.value == 2);
    CHECK(command.tune.pitch_hz == Approx(116.54).epsilon(1e-4));
    lo_message hz = lo_message_new();
    lo_message_add_int32(hz, 29);
    lo_message_add_float(hz, 98.0f);
    REQUIRE(parse("/tune", hz, &command, &err) == 0);
    CHECK(command.tune.drum.value == 29);
    CHECK(command.tune.pitch_hz == Approx(98.0));
    lo_message fraction = lo_message_new();
    lo_message_add_float(fraction, 2.5f);
    lo_message_add_string(fraction, "A2");
    CHECK(parse("/tune", fraction, &command, &err) == -1);
    lo_message nonsense = lo_message_new();
    lo_message_add_int32(nonsense, 1);
    lo_message_add_string(nonsense, "loud");
    CHECK(parse("/tune", nonsense, &command, &err) == -1);
    CHECK(std::string(err.msg).find("pitch 'loud'") != std::string::npos);
    lo_message beyond = lo_message_new();
    lo_message_add_int32(beyond, 40);
    lo_message_add_string(beyond, "A2");
    CHECK(parse("/tune", beyond, &command, &err) == -1);
}

TEST_CASE("a drums spec is one line, with an optional setup word")
{
    tp_osc_command command;
    tp_error err;
    lo_message plain = lo_message_new();
    lo_message_add_string(plain, "29:F2 26:A2 23:D3");
    REQUIRE(parse("/drums", plain, &command, &err) == 0);
    CHECK(command.kind == TP_OSC_DRUMS);
    CHECK(command.setup == -1);
    lo_message german = lo_message_new();
    lo_message_add_string(german, "29:F2 26:A2");
    lo_message_add_string(german, "german");
    REQUIRE(parse("/drums", german, &command, &err) == 0);
    CHECK(command.setup == TP_SETUP_GERMAN);
    lo_message lines = lo_message_new();
    lo_message_add_string(lines, "26:A2\nR legato centre");
    CHECK(parse("/drums", lines, &command, &err) == -1);
    lo_message sideways = lo_message_new();
    lo_message_add_string(sideways, "26:A2");
    lo_message_add_string(sideways, "sideways");
    CHECK(parse("/drums", sideways, &command, &err) == -1);
    CHECK(std::string(err.msg).find("unknown setup 'sideways'") != std::string::npos);
}

TEST_CASE("a tempo is a number in range, int or float")
{
    tp_osc_command command;
    tp_error err;
    lo_message as_int = lo_message_new();
    lo_message_add_int32(as_int, 120);
    REQUIRE(parse("/tempo", as_int, &command, &err) == 0);
    CHECK(command.tempo_bpm == 120.0);
    lo_message as_float = lo_message_new();
    lo_message_add_float(as_float, 72.5f);
    REQUIRE(parse("/tempo", as_float, &command, &err) == 0);
    CHECK(command.tempo_bpm == 72.5);
    lo_message too_fast = lo_message_new();
    lo_message_add_float(too_fast, 1000.0f);
    CHECK(parse("/tempo", too_fast, &command, &err) == -1);
    lo_message not_a_number = lo_message_new();
    lo_message_add_float(not_a_number, NAN);
    CHECK(parse("/tempo", not_a_number, &command, &err) == -1);
}

TEST_CASE("switches take 0 or 1 and nothing else")
{
    tp_osc_command command;
    tp_error err;
    lo_message on = lo_message_new();
    lo_message_add_float(on, 1.0f);
    REQUIRE(parse("/tips", on, &command, &err) == 0);
    CHECK(command.on == 1);
    lo_message two = lo_message_new();
    lo_message_add_int32(two, 2);
    CHECK(parse("/score/loop", two, &command, &err) == -1);
    CHECK(std::string(err.msg).find("expected 0 or 1") != std::string::npos);
}

TEST_CASE("gains name a joint of the arm model and take non-negative numbers")
{
    tp_osc_command command;
    tp_error err;
    lo_message message = lo_message_new();
    lo_message_add_string(message, "elbow_flex");
    lo_message_add_int32(message, 50);
    lo_message_add_float(message, 2.5f);
    REQUIRE(parse("/gains", message, &command, &err) == 0);
    CHECK(std::string(command.joint) == "elbow_flex");
    CHECK(command.ks == 50.0);
    CHECK(command.kd == 2.5);
    lo_message unknown = lo_message_new();
    lo_message_add_string(unknown, "knee");
    lo_message_add_float(unknown, 1.0f);
    lo_message_add_float(unknown, 1.0f);
    CHECK(parse("/gains", unknown, &command, &err) == -1);
    CHECK(std::string(err.msg).find("unknown joint 'knee'") != std::string::npos);
    lo_message negative = lo_message_new();
    lo_message_add_string(negative, "wrist_flex");
    lo_message_add_float(negative, -1.0f);
    lo_message_add_float(negative, 1.0f);
    CHECK(parse("/gains", negative, &command, &err) == -1);
}

TEST_CASE("the defaults for live hits accept only words of the typology")
{
    tp_osc_command command;
    tp_error err;
    lo_message grip = lo_message_new();
    lo_message_add_string(grip, "french");
    REQUIRE(parse("/grip", grip, &command, &err) == 0);
    CHECK(command.grip == TP_FRENCH);
    lo_message location = lo_message_new();
    lo_message_add_string(location, "center");
    REQUIRE(parse("/location", location, &command, &err) == 0);
    CHECK(command.location == TP_CENTRE);
    lo_message dynamic = lo_message_new();
    lo_message_add_string(dynamic, "fff");
    CHECK(parse("/dynamic", dynamic, &command, &err) == -1);
    lo_message variation = lo_message_new();
    lo_message_add_int32(variation, 3);
    CHECK(parse("/variation", variation, &command, &err) == -1);
}

TEST_CASE("a score text longer than the bound is refused")
{
    tp_osc_command command;
    tp_error err;
    std::string text(TP_OSC_SCORE_TEXT_MAX + 1, '#');
    lo_message message = lo_message_new();
    lo_message_add_string(message, text.c_str());
    CHECK(parse("/score/text", message, &command, &err) == -1);
    CHECK(std::string(err.msg).find("exceeds") != std::string::npos);
}

TEST_CASE("every address of the contract is described for --help")
{
    char text[4096];
    tp_osc_describe(text, sizeof text);
    for (const char *address :
         {"/ping",       "/subscribe",  "/unsubscribe", "/grip",       "/variation",
          "/location",   "/dynamic",    "/tempo",       "/hit",        "/score/load",
          "/score/text", "/score/play", "/score/stop",  "/score/loop", "/gains",
          "/gains/auto", "/tips",       "/status",      "/pose",       "/drums",
          "/tune"})
        CHECK(std::string(text).find(std::string("  ") + address + " ") != std::string::npos);
}

/* A scores directory with one score, a subdirectory, a symlink out, a
 * symlink within, a FIFO, a hard link to a file outside and a file
 * outside, in a fresh temporary directory. */
struct score_tree {
    std::string root, scores;
    score_tree()
    {
        char pattern[] = "/tmp/tp-osc-paths-XXXXXX";
        root = mkdtemp(pattern);
        scores = root + "/scores";
        std::string commands =
            "mkdir -p " + scores + "/sub && echo 'R legato centre' > " + scores +
            "/a.score && echo 'L legato rim' > " + scores + "/sub/b.score && echo secret > " +
            root + "/outside.txt && ln -s ../outside.txt " + scores + "/link.score && ln -s " +
            "sub/b.score " + scores + "/inner.score && ln -s sub " + scores + "/sublink && " +
            "mkfifo " + scores + "/fifo.score && ln " + root + "/outside.txt " + scores +
            "/hard.score";
        REQUIRE(std::system(commands.c_str()) == 0);
    }
    ~score_tree()
    {
        std::system(("rm -rf " + root).c_str());
    }
};

/* Reads request below the tree's scores directory; its text or, after a
 * refusal, "refused: ..." (the error's message). */
static std::string read_score(const score_tree &tree, const char *request)
{
    char *text = nullptr;
    size_t bytes = 0;
    tp_error err;
    if (tp_score_file_read(tree.scores.c_str(), request, &text, &bytes, &err) != 0)
        return err.msg;
    std::string out(text, bytes);
    free(text);
    return out;
}

TEST_CASE("a score below the scores directory is read, in a subdirectory too")
{
    score_tree tree;
    CHECK(read_score(tree, "a.score") == "R legato centre\n");
    CHECK(read_score(tree, "sub/b.score") == "L legato rim\n");
    CHECK(read_score(tree, "./sub//b.score") == "L legato rim\n");
}

TEST_CASE("score paths that escape the scores directory or follow a link are refused")
{
    score_tree tree;
    const std::string outside = tree.root + "/outside.txt";
    for (const char *request :
         {"../outside.txt", "sub/../../outside.txt", "..", "link.score", "inner.score",
          "sublink/b.score", outside.c_str(), "/etc/passwd", "", "sub", "missing.score",
          "fifo.score", "hard.score"}) {
        INFO(request);
        CHECK(read_score(tree, request).find("refused") == 0);
    }
    CHECK(read_score(tree, "link.score") ==
          "refused: a symbolic link (links are not followed)");
    CHECK(read_score(tree, "sublink/b.score").find("refused: a symbolic link") == 0);
    CHECK(read_score(tree, "fifo.score") == "refused: not a regular file");
    CHECK(read_score(tree, "hard.score").find("refused: a file with several names") == 0);
}

TEST_CASE("a path component that merely starts with two dots is allowed")
{
    score_tree tree;
    REQUIRE(std::system(("echo 'R legato rim' > " + tree.scores + "/..dots.score").c_str()) ==
            0);
    CHECK(read_score(tree, "..dots.score") == "R legato rim\n");
}

TEST_CASE("a score file over the limit is refused, one at the limit read")
{
    score_tree tree;
    std::string at_limit(TP_SCORE_FILE_MAX, '#');
    FILE *file = fopen((tree.scores + "/big.score").c_str(), "w");
    REQUIRE(file);
    fwrite(at_limit.data(), 1, at_limit.size(), file);
    fclose(file);
    CHECK(read_score(tree, "big.score").size() == at_limit.size());
    file = fopen((tree.scores + "/big.score").c_str(), "a");
    fputc('#', file);
    fclose(file);
    CHECK(read_score(tree, "big.score").find("refused: larger than") == 0);
}

TEST_CASE("the component walk (no openat2) refuses what openat2 refuses")
{
    score_tree tree;
    tp_error err;
    int dir_fd = tp_dir_open(tree.scores.c_str(), &err);
    REQUIRE(dir_fd >= 0);
    for (auto resolve : {TP_FILE_RESOLVE_BEST, TP_FILE_RESOLVE_WALK}) {
        INFO(resolve);
        int fd =
            tp_file_open_beneath(dir_fd, "sub/b.score", 1024, TP_FILE_ONE_NAME, resolve, &err);
        CHECK(fd >= 0);
        if (fd >= 0)
            close(fd);
        for (const char *request : {"link.score", "inner.score", "sublink/b.score",
                                    "fifo.score", "hard.score", "sub", "../outside.txt"}) {
            INFO(request);
            CHECK(tp_file_open_beneath(dir_fd, request, 1024, TP_FILE_ONE_NAME, resolve,
                                       &err) == -1);
            CHECK(std::string(err.msg).find("refused") == 0);
        }
    }
    close(dir_fd);
}

TEST_CASE("the loop clock never wakes before a step's deadline")
{
    tp_loop_clock clock;
    tp_loop_clock_start(&clock, 1000.0);
    int64_t start_ns = clock.origin_ns;
    for (int i = 0; i < 50; i++) {
        tp_loop_clock_wait(&clock);
        CHECK(tp_monotonic_ns() >= tp_loop_clock_deadline_ns(&clock, clock.step - 1));
    }
    CHECK(clock.step == 50);
    CHECK(tp_monotonic_ns() - start_ns >= 49 * 1000000);
}

TEST_CASE("a step that wakes a whole period late is counted late")
{
    tp_loop_clock clock;
    tp_loop_clock_start(&clock, 1000.0);
    tp_loop_clock_wait(&clock);
    struct timespec stall = {0, 20 * 1000000};
    nanosleep(&stall, nullptr);
    double lateness_s = tp_loop_clock_wait(&clock);
    CHECK(lateness_s >= 0.018);
    CHECK(clock.steps_late >= 1);
    CHECK(clock.worst_late_s >= 0.018);
    CHECK(clock.steps_skipped == 0);
}

TEST_CASE("after a stall longer than the limit the clock skips ahead instead of bursting")
{
    tp_loop_clock clock;
    tp_loop_clock_start(&clock, 1000.0);
    tp_loop_clock_wait(&clock);
    struct timespec stall = {0, 150 * 1000000};
    nanosleep(&stall, nullptr);
    tp_loop_clock_wait(&clock);
    CHECK(clock.steps_skipped >= 140);
    int64_t next_ns = tp_loop_clock_deadline_ns(&clock, clock.step);
    CHECK(next_ns > tp_monotonic_ns() - 5 * 1000000);
}

TEST_CASE("lateness quantiles come from the histogram")
{
    tp_loop_clock clock;
    tp_loop_clock_start(&clock, 1000.0);
    CHECK(tp_loop_clock_quantile_s(&clock, 0.99) == 0.0);
    for (int i = 0; i < 98; i++)
        tp_loop_clock_record(&clock, 5e-6);
    tp_loop_clock_record(&clock, 2.505e-3);
    tp_loop_clock_record(&clock, 0.5);
    CHECK(tp_loop_clock_quantile_s(&clock, 0.5) == Approx(10e-6));
    CHECK(tp_loop_clock_quantile_s(&clock, 0.99) == Approx(2.51e-3));
    CHECK(tp_loop_clock_quantile_s(&clock, 1.0) == Approx(0.5));
    CHECK(clock.steps_late == 2);
}

TEST_CASE("subscribers are bounded, kept once each and removed by host and port")
{
    tp_subscribers subscribers;
    tp_subscribers_init(&subscribers);
    tp_error err;
    for (int i = 0; i < TP_SUBSCRIBERS_MAX; i++)
        REQUIRE(tp_subscribers_add(&subscribers, "127.0.0.1", 9100 + i, &err) == 0);
    CHECK(tp_subscribers_add(&subscribers, "127.0.0.1", 9100, &err) == 0);
    CHECK(tp_subscribers_count(&subscribers) == TP_SUBSCRIBERS_MAX);
    CHECK(tp_subscribers_add(&subscribers, "127.0.0.1", 9999, &err) == -1);
    CHECK(std::string(err.msg).find("subscribers") != std::string::npos);
    CHECK(tp_subscribers_remove(&subscribers, "127.0.0.1", 9103, &err) == 0);
    CHECK(tp_subscribers_remove(&subscribers, "127.0.0.1", 9103, &err) == -1);
    CHECK(tp_subscribers_add(&subscribers, "127.0.0.1", 9999, &err) == 0);
    CHECK(tp_subscribers_count(&subscribers) == TP_SUBSCRIBERS_MAX);
    tp_subscribers_destroy(&subscribers);
}

TEST_CASE("a message reaches every subscriber")
{
    lo_server first = lo_server_new(nullptr, nullptr), second = lo_server_new(nullptr, nullptr);
    REQUIRE(first);
    REQUIRE(second);
    tp_subscribers subscribers;
    tp_subscribers_init(&subscribers);
    tp_error err;
    REQUIRE(tp_subscribers_add(&subscribers, "127.0.0.1", lo_server_get_port(first), &err) ==
            0);
    REQUIRE(tp_subscribers_add(&subscribers, "127.0.0.1", lo_server_get_port(second), &err) ==
            0);
    int received = 0;
    auto count = [](const char *, const char *, lo_arg **, int, lo_message, void *user) -> int {
        ++*static_cast<int *>(user);
        return 0;
    };
    lo_server_add_method(first, "/impact", nullptr, count, &received);
    lo_server_add_method(second, "/impact", nullptr, count, &received);
    lo_message message = lo_message_new();
    lo_message_add_string(message, "right");
    CHECK(tp_subscribers_send(&subscribers, "/impact", message) == 0);
    lo_server_recv_noblock(first, 1000);
    lo_server_recv_noblock(second, 1000);
    CHECK(received == 2);
    CHECK(tp_subscribers_sends_failed(&subscribers) == 0);
    lo_message_free(message);
    tp_subscribers_destroy(&subscribers);
    lo_server_free(first);
    lo_server_free(second);
}

TEST_CASE("a subscriber whose port refuses datagrams is dropped after a few refusals")
{
    lo_server gone = lo_server_new(nullptr, nullptr);
    REQUIRE(gone);
    int port = lo_server_get_port(gone);
    lo_server_free(gone); /* nothing listens there any more: ICMP port unreachable */
    tp_subscribers subscribers;
    tp_subscribers_init(&subscribers);
    tp_error err;
    REQUIRE(tp_subscribers_add(&subscribers, "127.0.0.1", port, &err) == 0);
    lo_message message = lo_message_new();
    int sends = 0;
    while (tp_subscribers_count(&subscribers) > 0 && sends < 20) {
        tp_subscribers_send(&subscribers, "/impact", message);
        sends++;
        usleep(2000);
    }
    CHECK(tp_subscribers_count(&subscribers) == 0);
    CHECK(sends <= 2 * TP_SUBSCRIBER_REFUSALS_MAX + 1);
    struct tp_subscribers_figures figures;
    tp_subscribers_figures(&subscribers, &figures);
    CHECK(figures.dropped_refusing == 1);
    lo_message_free(message);
    tp_subscribers_destroy(&subscribers);
}

TEST_CASE("each command kind names its address")
{
    CHECK(std::string(tp_osc_address(TP_OSC_HIT)) == "/hit");
    CHECK(std::string(tp_osc_address(TP_OSC_SUBSCRIBE)) == "/subscribe");
    CHECK(std::string(tp_osc_address(TP_OSC_POSE)) == "/pose");
    CHECK(std::string(tp_osc_address(TP_OSC_DRUMS)) == "/drums");
    CHECK(std::string(tp_osc_address(TP_OSC_TUNE)) == "/tune");
}
