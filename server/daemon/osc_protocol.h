/* osc_protocol.h — the daemon's OSC address space (server/doc/osc.md),
 * as a table of {address, argument types, parser} rows.
 *
 * In: one OSC message as liblo hands it over (address, type tags, arguments).
 * Out: a plain command for the step loop, or an error saying what was
 * expected (the daemon answers it with /error and changes nothing).
 * Wherever a number is expected an int or a float is accepted (Pd's
 * [oscformat] sends floats); an integer given as a float must be whole.
 * This is the mapping stage of the paper's Figure 1, seen from the network.
 */
#ifndef TP_OSC_PROTOCOL_H
#define TP_OSC_PROTOCOL_H

#include <lo/lo.h>

#include "error.h"
#include "typology.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TP_OSC_HOST_MAX 64          /* bytes of a /subscribe host, with the NUL */
#define TP_OSC_PORT_TEXT_MAX 8      /* "65535" and the NUL */
#define TP_OSC_JOINT_MAX 32         /* bytes of a /gains joint name, with the NUL */
#define TP_OSC_PATH_MAX 256         /* bytes of a /score/load path, with the NUL */
#define TP_OSC_SCORE_TEXT_MAX 32768 /* bytes of a /score/text score */
#define TP_OSC_MESSAGE_MAX 40000    /* bytes of one OSC message */
#define TP_OSC_GAIN_MAX 1.0e6       /* N·m/rad (ks) and N·m·s/rad (kd) */

enum tp_osc_command_kind {
    TP_OSC_PING,
    TP_OSC_SUBSCRIBE,
    TP_OSC_UNSUBSCRIBE,
    TP_OSC_GRIP,
    TP_OSC_VARIATION,
    TP_OSC_LOCATION,
    TP_OSC_DYNAMIC,
    TP_OSC_TEMPO,
    TP_OSC_HIT,
    TP_OSC_HIT_CLEAR,
    TP_OSC_SCORE_LOAD,
    TP_OSC_SCORE_TEXT,
    TP_OSC_SCORE_PLAY,
    TP_OSC_SCORE_STOP,
    TP_OSC_SCORE_LOOP,
    TP_OSC_GAINS,
    TP_OSC_GAINS_AUTO,
    TP_OSC_TIPS,
    TP_OSC_STATUS,
    TP_OSC_POSE,
    TP_OSC_DRUMS,
    TP_OSC_TUNE,
    TP_OSC_LIVE_READY,
    TP_OSC_ROLL
};

#define TP_OSC_DRUMS_SPEC_MAX 256 /* bytes of a /drums spec, with the NUL */

/* The drum a /hit or /tune names, resolved against the live set by the step
 * loop: none given, a pitch (the drum tuned to it), or a drum by its 1-based
 * place in the set or its size in inches (@N, or /tune's number). */
enum tp_osc_drum_by { TP_OSC_DRUM_NONE, TP_OSC_DRUM_PITCH, TP_OSC_DRUM_NUMBER };

struct tp_osc_drum_choice {
    enum tp_osc_drum_by by;
    double value; /* Hz for a pitch, else the place or the size */
};

/* A /hit: the hand, and the variation, location and dynamic when given
 * (-1: the live default set by /variation, /location, /dynamic). */
struct tp_osc_hit {
    enum tp_hand hand;
    int variation, location, dynamic;
    struct tp_osc_drum_choice drum; /* its last argument, a pitch or @DRUM */
};

/* A /tune: the drum (TP_OSC_DRUM_NUMBER) and the pitch it goes to. */
struct tp_osc_tune {
    struct tp_osc_drum_choice drum;
    double pitch_hz;
};

struct tp_osc_command {
    enum tp_osc_command_kind kind;
    char host[TP_OSC_HOST_MAX]; /* /subscribe, /unsubscribe: "" for the sender's */
    int port;                   /* /subscribe, /unsubscribe */
    int on;                     /* /score/loop, /tips, /live/ready, /roll: 0 or 1 */
    enum tp_grip grip;
    enum tp_variation variation;
    enum tp_location location;
    enum tp_dynamic dynamic;
    double tempo_bpm;
    struct tp_osc_hit hit;        /* /hit; /roll's location, dynamic and drum (hand unused) */
    char joint[TP_OSC_JOINT_MAX]; /* /gains: a name of tp_arm_dof_name */
    double ks, kd;                /* /gains: N·m/rad, N·m·s/rad */
    struct tp_osc_tune tune;
    int setup;        /* /drums: its setup word (enum tp_setup), -1 when none was given */
    const char *text; /* /score/load path, /score/text score, /drums spec: points into the
                         message */
};

/* Parses one message. Returns 0 with *command filled, or -1 with err->msg
 * saying what was wrong and what was expected (file "", line and col 0). */
int tp_osc_parse(const char *address, const char *types, lo_arg **argv, int argc,
                 struct tp_osc_command *command, struct tp_error *err);

/* The address of a command kind ("/hit"). */
const char *tp_osc_address(enum tp_osc_command_kind kind);

/* The address space as text, one row per line ("/hit s [s] [s] [s]  ..."),
 * for --help: what the daemon takes, and what it sends. */
void tp_osc_describe(char *buf, size_t size);
void tp_osc_describe_out(char *buf, size_t size);

#ifdef __cplusplus
}
#endif

#endif
