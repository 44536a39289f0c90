/* osc_protocol.c — see osc_protocol.h. Each row of the table names an
 * address, the argument kinds it requires and those it may take after them,
 * and the parser that turns the checked arguments into a command:
 *   s  a string (OSC s or S)
 *   n  a number (OSC i, h, f or d)
 *   i  a whole number (an int, or a float with no fraction)
 * An address may have several rows (one per accepted form); the first whose
 * kinds match is used.
 */
#include "osc_protocol.h"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netinet/in.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "drum_set.h"
#include "skeleton.h"

typedef int (*tp_osc_parser)(lo_arg **argv, const char *types, int argc,
                             struct tp_osc_command *command, struct tp_error *err);

struct tp_osc_row {
    enum tp_osc_command_kind kind;
    const char *address;
    const char *required; /* argument kinds, in order */
    const char *optional; /* kinds that may follow */
    tp_osc_parser parse;
    const char *arguments; /* for the description */
    const char *effect;
};

static int is_number_tag(char tag)
{
    return tag == 'i' || tag == 'h' || tag == 'f' || tag == 'd';
}

/* liblo's arguments are only 4-byte aligned inside the message: read them
 * by copy, never through the union. */
static double number_value(char tag, const lo_arg *arg)
{
    int32_t i32;
    int64_t i64;
    float f32;
    double f64;
    switch (tag) {
    case 'i': memcpy(&i32, arg, sizeof i32); return i32;
    case 'h': memcpy(&i64, arg, sizeof i64); return (double)i64;
    case 'f': memcpy(&f32, arg, sizeof f32); return f32;
    default: memcpy(&f64, arg, sizeof f64); return f64;
    }
}

static const char *string_arg(lo_arg **argv, int index)
{
    return (const char *)argv[index];
}

static int kind_matches(char kind, char tag, const lo_arg *arg)
{
    if (kind == 's')
        return tag == 's' || tag == 'S';
    if (!is_number_tag(tag))
        return 0;
    double value = number_value(tag, arg);
    if (!isfinite(value))
        return 0;
    return kind == 'n' || (kind == 'i' && value == floor(value));
}

/* Does the message's argument list fit the row? */
static int row_matches(const struct tp_osc_row *row, const char *types, lo_arg **argv, int argc)
{
    int required = (int)strlen(row->required);
    int optional = (int)strlen(row->optional);
    if (argc < required || argc > required + optional)
        return 0;
    for (int i = 0; i < argc; i++) {
        char kind = i < required ? row->required[i] : row->optional[i - required];
        if (!kind_matches(kind, types[i], argv[i]))
            return 0;
    }
    return 1;
}

static double number_arg(lo_arg **argv, const char *types, int index)
{
    return number_value(types[index], argv[index]);
}

static int no_arguments(lo_arg **argv, const char *types, int argc,
                        struct tp_osc_command *command, struct tp_error *err)
{
    (void)argv, (void)types, (void)argc, (void)command, (void)err;
    return 0;
}

/* Checked before the conversion: a float beyond int's range has no int value. */
static int set_port(double port, struct tp_osc_command *command, struct tp_error *err)
{
    if (port < 1 || port > 65535)
        return tp_error_set(err, "", 0, 0, "port %.0f out of range: expected 1..65535", port);
    command->port = (int)port;
    return 0;
}

/* Is address one host's: not 0.0.0.0/8 ("this network"), not the limited
 * broadcast, not multicast (224/4) nor reserved (240/4), and not the
 * broadcast address of any of this machine's interfaces? Events sent to
 * any of those would reach many hosts at once. */
static int is_unicast(struct in_addr address)
{
    uint32_t host_order = ntohl(address.s_addr);
    if ((host_order >> 24) == 0 || host_order >= 0xe0000000u)
        return 0;
    struct ifaddrs *interfaces = NULL, *i;
    int unicast = 1;
    if (getifaddrs(&interfaces) != 0)
        return 1;
    for (i = interfaces; i && unicast; i = i->ifa_next)
        if (i->ifa_broadaddr && i->ifa_broadaddr->sa_family == AF_INET &&
            (i->ifa_flags & IFF_BROADCAST) &&
            ((struct sockaddr_in *)i->ifa_broadaddr)->sin_addr.s_addr == address.s_addr)
            unicast = 0;
    freeifaddrs(interfaces);
    return unicast;
}

/* A subscriber's host is a numeric IPv4 address, or "localhost" (taken as
 * 127.0.0.1): a name would need a DNS lookup, which can block the sender
 * thread for seconds. Writes the numeric address into out. */
static int check_host(const char *host, char out[TP_OSC_HOST_MAX], struct tp_error *err)
{
    struct in_addr address;
    if (strcmp(host, "localhost") == 0)
        host = "127.0.0.1";
    if (strlen(host) >= TP_OSC_HOST_MAX || inet_pton(AF_INET, host, &address) != 1)
        return tp_error_set(err, "", 0, 0,
                            "host '%.40s': expected a numeric IPv4 address or localhost", host);
    if (!is_unicast(address))
        return tp_error_set(err, "", 0, 0,
                            "host %.40s: expected a unicast address (not 0.0.0.0/8, a "
                            "broadcast, multicast or reserved one)",
                            host);
    snprintf(out, TP_OSC_HOST_MAX, "%s", host);
    return 0;
}

static int parse_port_only(lo_arg **argv, const char *types, int argc,
                           struct tp_osc_command *command, struct tp_error *err)
{
    (void)argc;
    command->host[0] = '\0';
    return set_port(number_arg(argv, types, 0), command, err);
}

static int parse_host_port(lo_arg **argv, const char *types, int argc,
                           struct tp_osc_command *command, struct tp_error *err)
{
    (void)argc;
    if (check_host(string_arg(argv, 0), command->host, err) != 0)
        return -1;
    return set_port(number_arg(argv, types, 1), command, err);
}

static int parse_grip(lo_arg **argv, const char *types, int argc,
                      struct tp_osc_command *command, struct tp_error *err)
{
    (void)types, (void)argc;
    if (tp_grip_parse(string_arg(argv, 0), &command->grip) != 0)
        return tp_error_set(err, "", 0, 0, "unknown grip '%.40s': expected german or french",
                            string_arg(argv, 0));
    return 0;
}

static int parse_variation_word(const char *word, int *out, struct tp_error *err)
{
    enum tp_variation variation;
    if (tp_variation_parse(word, &variation) == 0 && variation == TP_ROLL)
        return tp_error_set(err, "", 0, 0,
                            "a roll is not one hit: /roll 1 starts one and /roll 0 ends it "
                            "(a single hit is legato, tenuto, accent, vertical_accent or "
                            "staccato)");
    if (tp_variation_parse(word, &variation) != 0)
        return tp_error_set(err, "", 0, 0,
                            "unknown variation '%.40s': expected legato, tenuto, accent, "
                            "vertical_accent or staccato",
                            word);
    *out = (int)variation;
    return 0;
}

static int parse_location_word(const char *word, int *out, struct tp_error *err)
{
    enum tp_location location;
    if (tp_location_parse(word, &location) != 0)
        return tp_error_set(
            err, "", 0, 0, "unknown location '%.40s': expected centre, one_third or rim", word);
    *out = (int)location;
    return 0;
}

static int parse_dynamic_word(const char *word, int *out, struct tp_error *err)
{
    enum tp_dynamic dynamic;
    if (tp_dynamic_parse(word, &dynamic) != 0)
        return tp_error_set(err, "", 0, 0,
                            "unknown dynamic '%.40s': expected pp, p, mp, mf, f or ff", word);
    *out = (int)dynamic;
    return 0;
}

static int parse_variation(lo_arg **argv, const char *types, int argc,
                           struct tp_osc_command *command, struct tp_error *err)
{
    (void)types, (void)argc;
    int value = 0;
    if (parse_variation_word(string_arg(argv, 0), &value, err) != 0)
        return -1;
    command->variation = (enum tp_variation)value;
    return 0;
}

static int parse_location(lo_arg **argv, const char *types, int argc,
                          struct tp_osc_command *command, struct tp_error *err)
{
    (void)types, (void)argc;
    int value = 0;
    if (parse_location_word(string_arg(argv, 0), &value, err) != 0)
        return -1;
    command->location = (enum tp_location)value;
    return 0;
}

static int parse_dynamic(lo_arg **argv, const char *types, int argc,
                         struct tp_osc_command *command, struct tp_error *err)
{
    (void)types, (void)argc;
    int value = 0;
    if (parse_dynamic_word(string_arg(argv, 0), &value, err) != 0)
        return -1;
    command->dynamic = (enum tp_dynamic)value;
    return 0;
}

static int parse_tempo(lo_arg **argv, const char *types, int argc,
                       struct tp_osc_command *command, struct tp_error *err)
{
    (void)argc;
    command->tempo_bpm = number_arg(argv, types, 0);
    if (command->tempo_bpm < TP_TEMPO_MIN_BPM || command->tempo_bpm > TP_TEMPO_MAX_BPM)
        return tp_error_set(err, "", 0, 0, "tempo %g bpm out of range: expected %g..%g",
                            command->tempo_bpm, TP_TEMPO_MIN_BPM, TP_TEMPO_MAX_BPM);
    return 0;
}

/* A /hit's last argument when it names a drum: a pitch (F2, 110Hz) or
 * @DRUM (its place or size, as in a score). Returns 1 when it does (with
 * *choice set, or -1 with err when it is malformed), 0 when it is none. */
static int parse_drum_word(const char *word, struct tp_osc_drum_choice *choice,
                           struct tp_error *err)
{
    if (word[0] == '@') {
        char *end = NULL;
        double number = strtod(word + 1, &end);
        if (end == word + 1 || *end || number != floor(number) || number < 1)
            return tp_error_set(err, "", 0, 0,
                                "drum '%.40s': expected @ and a place in the set (1..) or a "
                                "size in inches",
                                word);
        *choice = (struct tp_osc_drum_choice){TP_OSC_DRUM_NUMBER, number};
        return 1;
    }
    if (!tp_pitch_looks_like(word))
        return 0;
    if (tp_pitch_parse(word, &choice->value) != 0)
        return tp_error_set(err, "", 0, 0,
                            "pitch '%.40s': expected a note name with octave (F2, C#3, Bb2) "
                            "or Hz (110Hz)",
                            word);
    choice->by = TP_OSC_DRUM_PITCH;
    return 1;
}

/* The words of a /hit after its hand, or of a /roll after its switch, from
 * argv[first] on: [variation (a /hit's only)] [location] [dynamic] [pitch|@DRUM]. */
static int parse_stroke_words(lo_arg **argv, int argc, int first, int with_variation,
                              struct tp_osc_hit *hit, struct tp_error *err)
{
    hit->variation = hit->location = hit->dynamic = -1;
    hit->drum.by = TP_OSC_DRUM_NONE;
    if (argc > first) {
        int names = parse_drum_word(string_arg(argv, argc - 1), &hit->drum, err);
        if (names < 0)
            return -1;
        argc -= names;
    }
    if (argc > first + 2 + with_variation)
        return tp_error_set(err, "", 0, 0,
                            "'%.40s': expected a pitch or @DRUM after the dynamic",
                            string_arg(argv, argc - 1));
    int at = first;
    if (with_variation && argc > at &&
        parse_variation_word(string_arg(argv, at++), &hit->variation, err) != 0)
        return -1;
    if (argc > at && parse_location_word(string_arg(argv, at++), &hit->location, err) != 0)
        return -1;
    if (argc > at && parse_dynamic_word(string_arg(argv, at), &hit->dynamic, err) != 0)
        return -1;
    return 0;
}

static int parse_hit(lo_arg **argv, const char *types, int argc, struct tp_osc_command *command,
                     struct tp_error *err)
{
    (void)types;
    struct tp_osc_hit *hit = &command->hit;
    if (tp_hand_parse(string_arg(argv, 0), &hit->hand) != 0)
        return tp_error_set(err, "", 0, 0, "unknown hand '%.40s': expected L, R, left or right",
                            string_arg(argv, 0));
    return parse_stroke_words(argv, argc, 1, 1, hit, err);
}

/* /drums: the spec is parsed as a score's `drums` line by the OSC thread
 * (osc_dispatch.c); here its length, and the setup word. */
static int parse_drums(lo_arg **argv, const char *types, int argc,
                       struct tp_osc_command *command, struct tp_error *err)
{
    (void)types;
    const char *spec = string_arg(argv, 0);
    size_t length = strlen(spec);
    if (length == 0 || length >= TP_OSC_DRUMS_SPEC_MAX || strpbrk(spec, "\n#"))
        return tp_error_set(err, "", 0, 0,
                            "expected SIZE:PITCH ... on one line of 1..%d bytes, as a "
                            "score's drums line (32:D2 29:F2 26:A2 23:D3)",
                            TP_OSC_DRUMS_SPEC_MAX - 1);
    command->text = spec;
    command->setup = -1;
    if (argc > 1) {
        const char *word = string_arg(argv, 1);
        if (strcmp(word, "american") == 0)
            command->setup = TP_SETUP_AMERICAN;
        else if (strcmp(word, "german") == 0)
            command->setup = TP_SETUP_GERMAN;
        else
            return tp_error_set(err, "", 0, 0,
                                "unknown setup '%.40s': expected american or german", word);
    }
    return 0;
}

/* /tune i drum, s pitch | f hz: the drum by its place or size (checked
 * against the set by the step loop), the pitch parsed here. */
static int parse_tune(lo_arg **argv, const char *types, int argc,
                      struct tp_osc_command *command, struct tp_error *err)
{
    (void)argc;
    double drum = number_arg(argv, types, 0);
    if (drum < 1 || drum > TP_DRUM_SIZE_MAX_IN)
        return tp_error_set(err, "", 0, 0,
                            "drum %g: expected a place in the set (1..%d) or a size in "
                            "inches (%g..%g)",
                            drum, TP_DRUM_SET_MAX, TP_DRUM_SIZE_MIN_IN, TP_DRUM_SIZE_MAX_IN);
    command->tune.drum = (struct tp_osc_drum_choice){TP_OSC_DRUM_NUMBER, drum};
    if (types[1] == 's' || types[1] == 'S') {
        const char *word = string_arg(argv, 1);
        if (tp_pitch_parse(word, &command->tune.pitch_hz) != 0)
            return tp_error_set(err, "", 0, 0,
                                "pitch '%.40s': expected a note name with octave (F2, C#3, "
                                "Bb2) or Hz (110Hz)",
                                word);
    } else {
        command->tune.pitch_hz = number_arg(argv, types, 1);
        if (!(command->tune.pitch_hz > 0))
            return tp_error_set(err, "", 0, 0, "pitch %g Hz: expected more than 0",
                                command->tune.pitch_hz);
    }
    return 0;
}

static int parse_score_path(lo_arg **argv, const char *types, int argc,
                            struct tp_osc_command *command, struct tp_error *err)
{
    (void)types, (void)argc;
    size_t length = strlen(string_arg(argv, 0));
    if (length == 0 || length >= TP_OSC_PATH_MAX)
        return tp_error_set(err, "", 0, 0, "score path must be 1..%d bytes",
                            TP_OSC_PATH_MAX - 1);
    command->text = string_arg(argv, 0);
    return 0;
}

static int parse_score_text(lo_arg **argv, const char *types, int argc,
                            struct tp_osc_command *command, struct tp_error *err)
{
    (void)types, (void)argc;
    size_t length = strlen(string_arg(argv, 0));
    if (length > TP_OSC_SCORE_TEXT_MAX)
        return tp_error_set(err, "", 0, 0, "score text of %zu bytes exceeds %d bytes", length,
                            TP_OSC_SCORE_TEXT_MAX);
    command->text = string_arg(argv, 0);
    return 0;
}

static int parse_on_off(lo_arg **argv, const char *types, int argc,
                        struct tp_osc_command *command, struct tp_error *err)
{
    (void)argc;
    double value = number_arg(argv, types, 0);
    if (value != 0 && value != 1)
        return tp_error_set(err, "", 0, 0, "%g out of range: expected 0 or 1", value);
    command->on = (int)value;
    return 0;
}

/* /roll 1|0 [location] [dynamic] [pitch|@DRUM]. */
static int parse_roll(lo_arg **argv, const char *types, int argc,
                      struct tp_osc_command *command, struct tp_error *err)
{
    if (parse_on_off(argv, types, argc, command, err) != 0 ||
        parse_stroke_words(argv, argc, 1, 0, &command->hit, err) != 0)
        return -1;
    command->hit.hand = TP_RIGHT;
    command->hit.variation = TP_ROLL;
    return 0;
}

static int check_gain(const char *name, double value, struct tp_error *err)
{
    if (value < 0 || value > TP_OSC_GAIN_MAX)
        return tp_error_set(err, "", 0, 0, "%s %g out of range: expected 0..%g", name, value,
                            TP_OSC_GAIN_MAX);
    return 0;
}

static int parse_gains(lo_arg **argv, const char *types, int argc,
                       struct tp_osc_command *command, struct tp_error *err)
{
    (void)argc;
    const char *joint = string_arg(argv, 0);
    char names[160] = "";
    size_t used = 0;
    int known = 0;
    for (int dof = 0; dof < TP_ARM_DOF; dof++) {
        const char *name = tp_arm_dof_name((enum tp_arm_dof)dof);
        known |= strcmp(joint, name) == 0;
        if (used < sizeof names)
            used += (size_t)snprintf(names + used, sizeof names - used, "%s%s", dof ? " " : "",
                                     name);
    }
    if (!known)
        return tp_error_set(err, "", 0, 0, "unknown joint '%.24s': expected one of %s", joint,
                            names);
    snprintf(command->joint, sizeof command->joint, "%s", joint);
    command->ks = number_arg(argv, types, 1);
    command->kd = number_arg(argv, types, 2);
    if (check_gain("ks", command->ks, err) != 0 || check_gain("kd", command->kd, err) != 0)
        return -1;
    return 0;
}

static const struct tp_osc_row tp_osc_rows[] = {
    {TP_OSC_PING, "/ping", "", "", no_arguments, "", "replies /pong"},
    {TP_OSC_SUBSCRIBE, "/subscribe", "i", "", parse_port_only, "i port",
     "events go to the sender's host at port"},
    {TP_OSC_SUBSCRIBE, "/subscribe", "si", "", parse_host_port, "s host i port",
     "events go to host:port"},
    {TP_OSC_UNSUBSCRIBE, "/unsubscribe", "i", "", parse_port_only, "i port",
     "stops a subscription"},
    {TP_OSC_UNSUBSCRIBE, "/unsubscribe", "si", "", parse_host_port, "s host i port",
     "stops a subscription"},
    {TP_OSC_GRIP, "/grip", "s", "", parse_grip, "s german|french", "grip from the next stroke"},
    {TP_OSC_VARIATION, "/variation", "s", "", parse_variation, "s variation",
     "default for live hits"},
    {TP_OSC_LOCATION, "/location", "s", "", parse_location, "s location",
     "default for live hits"},
    {TP_OSC_DYNAMIC, "/dynamic", "s", "", parse_dynamic, "s pp..ff", "default for live hits"},
    {TP_OSC_TEMPO, "/tempo", "n", "", parse_tempo, "f bpm",
     "tempo of live strokes and looping rounds"},
    {TP_OSC_HIT, "/hit", "s", "ssss", parse_hit,
     "s hand [s variation] [s location] [s dynamic] [s pitch|@DRUM]",
     "strikes now, or at a bundle's timetag, on the drum tuned to pitch, or @DRUM (place or "
     "size), or the hand's last; replies /hit/planned"},
    {TP_OSC_ROLL, "/roll", "i", "sss", parse_roll,
     "i 1|0 [s location] [s dynamic] [s pitch|@DRUM]",
     "1 starts (or changes) a single-stroke roll; 0 ends it after the stroke in flight"},
    {TP_OSC_HIT_CLEAR, "/hit/clear", "", "", no_arguments, "",
     "cancels the hits still to come; replies /hit/cleared"},
    {TP_OSC_SCORE_LOAD, "/score/load", "s", "", parse_score_path, "s path",
     "loads a score file below the scores directory"},
    {TP_OSC_SCORE_TEXT, "/score/text", "s", "", parse_score_text, "s text",
     "loads a score from its text"},
    {TP_OSC_SCORE_PLAY, "/score/play", "", "", no_arguments, "", "plays the loaded score"},
    {TP_OSC_SCORE_STOP, "/score/stop", "", "", no_arguments, "", "stops the score"},
    {TP_OSC_SCORE_LOOP, "/score/loop", "i", "", parse_on_off, "i 0|1", "loops the score"},
    {TP_OSC_GAINS, "/gains", "snn", "", parse_gains, "s joint f ks f kd",
     "overrides a joint's servo gains (both arms)"},
    {TP_OSC_GAINS_AUTO, "/gains/auto", "", "", no_arguments, "",
     "restores the automatic gains"},
    {TP_OSC_TIPS, "/tips", "i", "", parse_on_off, "i 0|1", "streams /tip at 100 Hz"},
    {TP_OSC_LIVE_READY, "/live/ready", "i", "", parse_on_off, "i 0|1",
     "holds the sticks raised between live hits"},
    {TP_OSC_STATUS, "/status", "", "", no_arguments, "", "replies /status with the state"},
    {TP_OSC_POSE, "/pose", "", "", no_arguments, "", "replies /pose, one message per arm"},
    {TP_OSC_DRUMS, "/drums", "s", "s", parse_drums, "s spec [s american|german]",
     "sets the drums (as a score's drums line) while idle; /drum to subscribers"},
    {TP_OSC_TUNE, "/tune", "is", "", parse_tune, "i drum s pitch",
     "retunes a drum (place or size) with the pedal's time; /drum when done"},
    {TP_OSC_TUNE, "/tune", "in", "", parse_tune, "i drum f hz", "the same, in Hz"},
};

#define TP_OSC_ROW_COUNT ((int)(sizeof tp_osc_rows / sizeof tp_osc_rows[0]))

/* "expected i port or s host i port" for every row of the address. */
static int type_error(const char *address, const char *types, struct tp_error *err)
{
    char forms[160] = "";
    size_t used = 0;
    for (int r = 0; r < TP_OSC_ROW_COUNT; r++) {
        const struct tp_osc_row *row = &tp_osc_rows[r];
        if (strcmp(row->address, address) != 0 || used >= sizeof forms)
            continue;
        used += (size_t)snprintf(forms + used, sizeof forms - used, "%s%s", used ? " or " : "",
                                 row->arguments[0] ? row->arguments : "no arguments");
    }
    return tp_error_set(err, "", 0, 0, "%s: wrong arguments '%.20s': expected %s", address,
                        types, forms);
}

int tp_osc_parse(const char *address, const char *types, lo_arg **argv, int argc,
                 struct tp_osc_command *command, struct tp_error *err)
{
    tp_error_clear(err);
    memset(command, 0, sizeof *command);
    int known = 0;
    for (int r = 0; r < TP_OSC_ROW_COUNT; r++) {
        const struct tp_osc_row *row = &tp_osc_rows[r];
        if (strcmp(row->address, address) != 0)
            continue;
        known = 1;
        if (!row_matches(row, types, argv, argc))
            continue;
        command->kind = row->kind;
        if (row->parse(argv, types, argc, command, err) == 0)
            return 0;
        char reason[sizeof err->msg];
        snprintf(reason, sizeof reason, "%s", err->msg);
        return tp_error_set(err, "", 0, 0, "%s: %s", address, reason);
    }
    if (!known)
        return tp_error_set(err, "", 0, 0, "unknown address %.100s", address);
    return type_error(address, types, err);
}

const char *tp_osc_address(enum tp_osc_command_kind kind)
{
    for (int r = 0; r < TP_OSC_ROW_COUNT; r++)
        if (tp_osc_rows[r].kind == kind)
            return tp_osc_rows[r].address;
    return "?";
}

/* What the daemon sends (osc_sender.c encodes them in this form). */
static const struct {
    const char *address, *arguments, *meaning;
} tp_osc_out_rows[] = {
    {"/impact", "s hand f x f y f r f theta f velocity f force i note i drum f pitch_hz",
     "to subscribers, a stroke's first contact with the head"},
    {"/rebound", "s hand f x f y f r f theta f velocity f force i note i drum f pitch_hz",
     "to subscribers, a later contact of the same stroke"},
    {"/contact/end", "s hand f contact_ms f impulse", "to subscribers, when it ends"},
    {"/drum", "i index f size_in f pitch_hz f x f y",
     "to subscribers, one per drum on subscribing and on a change; one on a retuning"},
    {"/tip", "s hand f x f y f z", "to subscribers at 100 Hz while /tips 1"},
    {"/pose", "s hand f*15", "reply: shoulder, elbow, wrist, fulcrum, tip (x y z)"},
    {"/hit/planned", "s hand f in_ms f late_ms", "reply to /hit"},
    {"/roll/planned", "s hand f in_ms f rate_hz",
     "reply to /roll 1: the first stroke's hand, when it lands, the strokes per second"},
    {"/roll/ended", "i strokes f last_in_ms",
     "reply to /roll 0: the roll's strokes (with those still to land), when the last lands"},
    {"/hit/cleared", "i hits", "reply to /hit/clear: how many were cancelled"},
    {"/score/loaded", "i notes f seconds", "reply to /score/load, /score/text"},
    {"/status", "key value ...", "reply to /status"},
    {"/pong", "", "reply to /ping"},
    {"/error", "s message", "reply to a refused message"},
};

#define TP_OSC_OUT_ROW_COUNT ((int)(sizeof tp_osc_out_rows / sizeof tp_osc_out_rows[0]))

void tp_osc_describe(char *buf, size_t size)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int r = 0; r < TP_OSC_ROW_COUNT && used < size; r++) {
        const struct tp_osc_row *row = &tp_osc_rows[r];
        used += (size_t)snprintf(buf + used, size - used, "  %-13s %s\n  %13s %s\n",
                                 row->address, row->arguments, "", row->effect);
    }
}

void tp_osc_describe_out(char *buf, size_t size)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int r = 0; r < TP_OSC_OUT_ROW_COUNT && used < size; r++)
        used += (size_t)snprintf(buf + used, size - used, "  %-13s %s\n  %13s %s\n",
                                 tp_osc_out_rows[r].address, tp_osc_out_rows[r].arguments, "",
                                 tp_osc_out_rows[r].meaning);
}
