/* osc_seeds.c — writes the seed corpus of the OSC fuzzing target: one file
 * per datagram, serialised by liblo, from the messages the daemon's
 * integration tests send (tests/integration/daemon.sh): every address with
 * good and bad arguments, /score/load's path escapes, the bounds, and
 * bundles (timetagged ahead, in the past, immediately, nested, and more
 * commands in one than the queue to the step loop holds).
 *
 * In: the directory to write into (`make fuzz-seeds` gives
 * tests/fuzz/corpus/osc). Out: NAME.osc files; exit status 0, or 1 when a
 * file cannot be written.
 */
#include <lo/lo.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* One message: a name for its file, the address, the type tags (i f s)
 * and the arguments, one word each; in a string "\s" is a space and "\n" a
 * newline, and "@N:C" is the character C N times. */
struct seed_message {
    const char *name, *address, *types;
    const char *args[4];
};

static const struct seed_message seed_messages[] = {
    {"ping", "/ping", "", {0}},
    {"status", "/status", "", {0}},
    {"pose", "/pose", "", {0}},
    {"subscribe-port", "/subscribe", "i", {"9001"}},
    {"subscribe-float-port", "/subscribe", "f", {"9001"}},
    {"subscribe-host", "/subscribe", "si", {"127.0.0.1", "9001"}},
    {"subscribe-localhost", "/subscribe", "si", {"localhost", "9001"}},
    {"subscribe-name", "/subscribe", "si", {"left", "9001"}},
    {"subscribe-out-of-range", "/subscribe", "i", {"70000"}},
    {"subscribe-fraction", "/subscribe", "f", {"9001.5"}},
    {"unsubscribe-port", "/unsubscribe", "i", {"9001"}},
    {"unsubscribe-host", "/unsubscribe", "si", {"127.0.0.1", "9999"}},
    {"grip-german", "/grip", "s", {"german"}},
    {"grip-french", "/grip", "s", {"french"}},
    {"grip-unknown", "/grip", "s", {"russian"}},
    {"variation", "/variation", "s", {"accent"}},
    {"variation-int", "/variation", "i", {"2"}},
    {"location", "/location", "s", {"rim"}},
    {"location-unknown", "/location", "s", {"edge"}},
    {"dynamic", "/dynamic", "s", {"ff"}},
    {"dynamic-unknown", "/dynamic", "s", {"fff"}},
    {"tempo-float", "/tempo", "f", {"180"}},
    {"tempo-int", "/tempo", "i", {"100"}},
    {"tempo-word", "/tempo", "s", {"fast"}},
    {"tempo-out-of-range", "/tempo", "f", {"1000"}},
    {"hit-right", "/hit", "s", {"R"}},
    {"hit-left-staccato", "/hit", "ss", {"L", "staccato"}},
    {"hit-all-words", "/hit", "ssss", {"right", "vertical_accent", "centre", "pp"}},
    {"hit-unknown-hand", "/hit", "s", {"X"}},
    {"hit-unknown-variation", "/hit", "ss", {"R", "karate"}},
    {"hit-unknown-location", "/hit", "sss", {"R", "legato", "nowhere"}},
    {"hit-unknown-dynamic", "/hit", "ssss", {"R", "legato", "rim", "loud"}},
    {"hit-pitch", "/hit", "ss", {"R", "A2"}},
    {"hit-hz", "/hit", "sss", {"L", "accent", "110Hz"}},
    {"hit-at-drum", "/hit", "ss", {"R", "@2"}},
    {"hit-at-size", "/hit", "ssss", {"R", "legato", "rim", "@26"}},
    {"hit-bad-pitch", "/hit", "ss", {"R", "Cx2"}},
    {"hit-bad-drum", "/hit", "ss", {"R", "@0"}},
    {"drums-four", "/drums", "s", {"32:D2\s29:F2\s26:A2\s23:D3"}},
    {"drums-three-german", "/drums", "ss", {"29:F2\s26:A2\s23:D3", "german"}},
    {"drums-error", "/drums", "s", {"40:A2"}},
    {"drums-two-lines", "/drums", "s", {"26:A2\nR\slegato\sone_third"}},
    {"tune-pitch", "/tune", "is", {"2", "B2"}},
    {"tune-hz", "/tune", "if", {"1", "120"}},
    {"tune-float-drum", "/tune", "fs", {"2", "Bb2"}},
    {"tune-out-of-range", "/tune", "is", {"1", "C5"}},
    {"hit-no-hand", "/hit", "", {0}},
    {"score-load", "/score/load", "s", {"two.score"}},
    {"score-load-inner", "/score/load", "s", {"sub/inner.score"}},
    {"score-load-parent", "/score/load", "s", {"../secret.score"}},
    {"score-load-parent-inside", "/score/load", "s", {"sub/../../secret.score"}},
    {"score-load-absolute", "/score/load", "s", {"/etc/passwd"}},
    {"score-load-link-out", "/score/load", "s", {"escape.score"}},
    {"score-load-link-up", "/score/load", "s", {"up/secret.score"}},
    {"score-load-link-here", "/score/load", "s", {"here/two.score"}},
    {"score-load-link-loop", "/score/load", "s", {"loop.score"}},
    {"score-load-directory", "/score/load", "s", {"sub"}},
    {"score-load-missing", "/score/load", "s", {"missing.score"}},
    {"score-load-dots", "/score/load", "s", {"..two.score"}},
    {"score-text",
     "/score/text",
     "s",
     {"tempo\\s120\\nstart\\s0.5\\nR\\slegato\\sone_third\\n"}},
    {"score-text-empty", "/score/text", "s", {"#\\sno\\snotes\\ntempo\\s100\\n"}},
    {"score-text-error", "/score/text", "s", {"tempo\\s120\\nR\\slegato\\snowhere\\n"}},
    {"score-text-ramp",
     "/score/text",
     "s",
     {"grip\\sfrench\\nramp\\s150\\s4\\nL\\saccent\\srim\\sff\\s0.5\\nrest\\s2\\n"}},
    {"score-text-too-long", "/score/text", "s", {"@33000:#"}},
    {"message-too-long", "/score/text", "s", {"@41000:#"}},
    {"score-play", "/score/play", "", {0}},
    {"score-stop", "/score/stop", "", {0}},
    {"score-loop-on", "/score/loop", "i", {"1"}},
    {"score-loop-float", "/score/loop", "f", {"1"}},
    {"score-loop-two", "/score/loop", "i", {"2"}},
    {"gains", "/gains", "sff", {"wrist_flex", "3.5", "0.2"}},
    {"gains-unknown-joint", "/gains", "sff", {"knee", "1", "1"}},
    {"gains-negative", "/gains", "sff", {"elbow_flex", "-1", "1"}},
    {"gains-short", "/gains", "s", {"elbow_flex"}},
    {"gains-auto", "/gains/auto", "", {0}},
    {"tips-on", "/tips", "i", {"1"}},
    {"tips-half", "/tips", "f", {"0.5"}},
    {"unknown-address", "/explode", "", {0}},
    {"ping-argument", "/ping", "i", {"1"}},
    {"pattern-address", "/h?t", "s", {"R"}},
};

#define SEED_MESSAGE_COUNT ((int)(sizeof seed_messages / sizeof seed_messages[0]))

/* A string argument with its escapes expanded (free it). */
static char *expand(const char *word)
{
    int count;
    char repeated;
    if (sscanf(word, "@%d:%c", &count, &repeated) == 2 && count > 0) {
        char *text = malloc((size_t)count + 1);
        memset(text, repeated, (size_t)count);
        text[count] = '\0';
        return text;
    }
    char *text = malloc(strlen(word) + 1), *out = text;
    for (const char *in = word; *in; in++) {
        if (in[0] == '\\' && (in[1] == 's' || in[1] == 'n')) {
            *out++ = in[1] == 's' ? ' ' : '\n';
            in++;
        } else {
            *out++ = *in;
        }
    }
    *out = '\0';
    return text;
}

static lo_message make_message(const struct seed_message *seed)
{
    lo_message message = lo_message_new();
    for (int i = 0; seed->types[i]; i++) {
        const char *word = seed->args[i];
        if (seed->types[i] == 'i') {
            lo_message_add_int32(message, atoi(word));
        } else if (seed->types[i] == 'f') {
            lo_message_add_float(message, strtof(word, NULL));
        } else {
            char *text = expand(word);
            lo_message_add_string(message, text);
            free(text);
        }
    }
    return message;
}

static int write_seed(const char *dir, const char *name, const void *data, size_t size)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s.osc", dir, name);
    FILE *file = fopen(path, "wb");
    int ok = file && fwrite(data, 1, size, file) == size;
    if (file)
        ok = fclose(file) == 0 && ok;
    if (!ok)
        fprintf(stderr, "osc-seeds: cannot write %s\n", path);
    return ok ? 0 : -1;
}

static int write_bundle(const char *dir, const char *name, lo_bundle bundle)
{
    size_t size = 0;
    void *data = lo_bundle_serialise(bundle, NULL, &size);
    int status = write_seed(dir, name, data, size);
    free(data);
    lo_bundle_free_recursive(bundle);
    return status;
}

/* Fixed timetags, so that the seeds come out the same on every run:
 * two ahead (2036), one in the past (2010), and OSC's "immediately". */
static const lo_timetag tag_ahead = {0xFFFFFF00u, 0x80000000u};
static const lo_timetag tag_later = {0xFFFFFF01u, 0};
static const lo_timetag tag_past = {0xD0000000u, 0};

static const struct seed_message *find(const char *name)
{
    for (int i = 0; i < SEED_MESSAGE_COUNT; i++)
        if (strcmp(seed_messages[i].name, name) == 0)
            return &seed_messages[i];
    return NULL;
}

/* A bundle of the named messages at a timetag. */
static lo_bundle bundle_of(lo_timetag tag, const char *const *names)
{
    lo_bundle bundle = lo_bundle_new(tag);
    for (int i = 0; names[i]; i++) {
        const struct seed_message *seed = find(names[i]);
        lo_bundle_add_message(bundle, seed->address, make_message(seed));
    }
    return bundle;
}

static int write_bundles(const char *dir)
{
    static const char *const hit[] = {"hit-all-words", NULL};
    static const char *const hit_right[] = {"hit-right", NULL};
    static const char *const ping[] = {"ping", NULL};
    static const char *const session[] = {
        "subscribe-port",    "tempo-float", "score-text", "score-play",
        "hit-left-staccato", "status",      NULL};
    int failed = 0;
    failed |= write_bundle(dir, "bundle-hit-ahead", bundle_of(tag_ahead, hit));
    failed |= write_bundle(dir, "bundle-hit-past", bundle_of(tag_past, hit_right));
    failed |= write_bundle(dir, "bundle-ping-immediately", bundle_of(LO_TT_IMMEDIATE, ping));
    failed |= write_bundle(dir, "bundle-session", bundle_of(tag_ahead, session));
    lo_bundle outer = bundle_of(tag_ahead, ping);
    lo_bundle_add_bundle(outer, bundle_of(tag_later, hit));
    failed |= write_bundle(dir, "bundle-nested", outer);
    lo_bundle busy = lo_bundle_new(LO_TT_IMMEDIATE);
    for (int i = 0; i < 300; i++)
        lo_bundle_add_message(busy, "/score/stop", lo_message_new());
    failed |= write_bundle(dir, "bundle-fills-the-queue", busy);
    return failed;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: osc-seeds DIRECTORY\n");
        return 2;
    }
    int failed = 0;
    for (int i = 0; i < SEED_MESSAGE_COUNT; i++) {
        lo_message message = make_message(&seed_messages[i]);
        size_t size = 0;
        void *data = lo_message_serialise(message, seed_messages[i].address, NULL, &size);
        failed |= write_seed(argv[1], seed_messages[i].name, data, size);
        free(data);
        lo_message_free(message);
    }
    failed |= write_bundles(argv[1]);
    return failed ? 1 : 0;
}
