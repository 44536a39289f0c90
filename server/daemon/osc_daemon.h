/* osc_daemon.h — the records the daemon's threads pass each other
 * (server/doc/architecture.md, "The daemon"): commands from the OSC thread to the step loop,
 * and what the loop has to say, from the loop to the sender thread. Plain
 * fixed-size data, so that they travel through the lock-free queues of
 * queue.h by copy.
 */
#ifndef TP_OSC_DAEMON_H
#define TP_OSC_DAEMON_H

#include <semaphore.h>
#include <stdatomic.h>

#include "osc_clock.h"
#include "osc_protocol.h"
#include "osc_subscribers.h"
#include "queue.h"
#include "simulation.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TP_OSC_SCORE_NOTES_MAX 4096

/* Where a reply goes: a command's sender, or every subscriber when host is "". */
struct tp_osc_reply_to {
    char host[TP_OSC_HOST_MAX];
    char port[TP_OSC_PORT_TEXT_MAX];
};

/* OSC thread -> step loop. */
struct tp_osc_loop_command {
    struct tp_osc_command osc; /* osc.text is NULL: the text stays on the OSC thread */
    struct tp_score *score;    /* /score/load, /score/text: parsed, owned from now on by the
                                    loop; /score/play: a fresh copy of the loaded score, when
                                    the simulated body is of another grip or performer */
    struct tp_prepared_score *prepared; /* its strokes, planned on the OSC thread */
    struct tp_prepared_body *body;      /* /grip: the new body, built on the OSC thread */
    struct tp_drum_set drums;           /* /drums: the set, parsed on the OSC thread */
    int score_brings_body;  /* prepared holds a body of its own grip and performer */
    double received_mono_s; /* CLOCK_MONOTONIC when the message arrived */
    double wanted_mono_s;   /* a bundle's timetag on CLOCK_MONOTONIC, NAN for none */
    struct tp_osc_reply_to reply;
};

/* The live set of drums, owned by the step loop (osc_drums.c): the set the
 * simulation's heads are, each drum's tuning and when its pedal has moved. */
struct tp_osc_drums {
    struct tp_drum_set set;
    double pitch_hz[TP_DRUM_SET_MAX]; /* its tuning (the pedal's goal while it moves) */
    double ready_s[TP_DRUM_SET_MAX];  /* simulated time when the pedal has moved */
    int announce[TP_DRUM_SET_MAX];    /* its /drum is due at ready_s */
    int hand_drum[TP_HAND_COUNT];     /* each hand's last drum, 0-based */
    struct tp_drum_set loaded;        /* a loaded score's set, made live when idle */
    int loaded_waits;
};

/* The daemon's state as /status reports it. */
struct tp_osc_status {
    int playing; /* a score is playing */
    int looping, tips_on;
    int ready; /* the ready stance (/live/ready) */
    double time_s, rate_hz;
    long steps, steps_late, steps_skipped;
    long steps_skipped_busy; /* of those, skipped after the loop itself ran long */
    long steps_late_busy;    /* steps late (or skipped) through the loop's own work */
    long steps_due;          /* steps the clock has called for since the start */
    double worst_late_ms, p99_late_ms;
    long commands_refused, outgoing_dropped, impacts, watchdog_resets;
    int loaded_notes;
    enum tp_grip grip; /* the simulated body's */
    int grip_next;     /* the grip a /grip asked for, swapped in when free; -1 none */
    int hits_pending;  /* live hits waiting or under way */
    int hits_held;     /* /hit commands held until the grip changes */
    enum tp_variation variation;
    enum tp_location location;
    enum tp_dynamic dynamic;
    double tempo_bpm;
    double preparation_ms[TP_VARIATION_COUNT]; /* planned /hit -> impact time */
    double latency_ms[TP_VARIATION_COUNT];     /* the last measured one, < 0 none */
    long timetag_hits;                         /* timetagged hits that were on time */
    double timetag_error_ms, timetag_worst_ms; /* impact onset - timetag, wall clock */
    struct tp_osc_drums drums;
    int rolling;                  /* a live roll is playing */
    enum tp_dynamic roll_dynamic; /* the dynamic it goes to */
    double roll_level;            /* its last stroke's, pp = 0 .. ff = 5 */
    double roll_rate_hz;          /* its strokes per second */
};

enum tp_osc_outgoing_kind {
    TP_OSC_OUT_IMPACT,       /* /impact to subscribers */
    TP_OSC_OUT_CONTACT_END,  /* /contact/end to subscribers */
    TP_OSC_OUT_TIPS,         /* /tip, one per hand, to subscribers */
    TP_OSC_OUT_POSE,         /* /pose, one per arm, to the sender */
    TP_OSC_OUT_STATUS,       /* /status to the sender */
    TP_OSC_OUT_HIT_PLANNED,  /* /hit/planned to the sender */
    TP_OSC_OUT_SCORE_LOADED, /* /score/loaded to the sender */
    TP_OSC_OUT_ERROR,        /* /error to the sender */
    TP_OSC_OUT_FAULT,        /* /error to every subscriber and to `to` (if not one), logged */
    TP_OSC_OUT_HIT_CLEARED,  /* /hit/cleared to the sender */
    TP_OSC_OUT_ROLL_PLANNED, /* /roll/planned to the sender */
    TP_OSC_OUT_ROLL_ENDED,   /* /roll/ended to the sender */
    TP_OSC_OUT_LOG,          /* a line for stderr */
    TP_OSC_OUT_DRUM,         /* /drum to `to`, or to every subscriber when to.host is "" */
    TP_OSC_OUT_RETIRE_SCORE  /* a score or body the loop no longer needs, to free */
};

/* Step loop -> sender thread. */
struct tp_osc_outgoing {
    enum tp_osc_outgoing_kind kind;
    struct tp_osc_reply_to to;
    union {
        struct tp_impact impact;
        double tips_m[TP_HAND_COUNT][3];
        struct tp_arm_pose pose[TP_HAND_COUNT];
        struct tp_osc_status status;
        struct {
            enum tp_hand hand;
            double in_ms;   /* from the command to the planned impact */
            double late_ms; /* planned impact - timetag, 0 when on time or untimed */
        } planned;
        struct {
            int notes;
            double duration_s;
        } loaded;
        int cleared; /* hits cancelled by /hit/clear */
        struct {
            enum tp_hand hand; /* the first stroke's */
            double in_ms;      /* from the command to the first (last) stroke's impact */
            double rate_hz;
            int strokes; /* the roll's, with those still to land */
        } roll;
        struct {
            int index; /* 1-based */
            double size_in, pitch_hz, x_m, y_m;
        } drum;
        char text[sizeof(struct tp_error)];
        struct {
            struct tp_score *score;
            struct tp_prepared_score *prepared;
            struct tp_prepared_body *body;
        } retired;
    } u;
};

/* A live hit whose impact has not come yet: who asked for it, when, and for
 * when, to measure its latency and its timing and to tell its sender what
 * became of it. */
struct tp_osc_pending_hit {
    int id; /* tp_hit.id: serial * TP_LIVE_STROKES_MAX + its slot here; -1 free */
    enum tp_hand hand;
    enum tp_variation variation;
    int drum;             /* 0-based, in the live set */
    double received_s;    /* simulated time of the command's arrival */
    double wanted_mono_s; /* the timetag on CLOCK_MONOTONIC, NAN for none */
    double planned_s;     /* its planned impact, simulated time */
    int on_time;          /* the planned impact is the wanted one */
    struct tp_osc_reply_to reply;
};

/* /hit commands held while a /grip's body waits for the hits before it. */
#define TP_OSC_HELD_HITS_MAX 64

/* A live roll (osc_roll.c): its strokes are live hits of the variation
 * roll, queued a little ahead of their motion and numbered from 0. */
#define TP_OSC_ROLL_QUEUED_MAX 16

struct tp_osc_roll {
    int on;
    struct tp_osc_reply_to reply; /* the sender of its /roll 1 */
    enum tp_location location;
    int drum;                           /* 0-based, in the live set */
    double pitch_hz, rate_hz;           /* the drum's tuning; strokes per second */
    enum tp_dynamic dynamic;            /* the dynamic it goes to */
    double level;                       /* the last stroke's dynamic, pp = 0 .. ff = 5 */
    double level_s;                     /* that stroke's impact, simulated time */
    enum tp_hand hand;                  /* the next stroke's */
    int stroke;                         /* the next stroke's number */
    double next_s;                      /* the next stroke's impact; < 0 before the first */
    int queued[TP_OSC_ROLL_QUEUED_MAX]; /* the ids of its strokes still to land, in order */
    double queued_s[TP_OSC_ROLL_QUEUED_MAX];
    int queued_count;
};

/* What the step loop owns. */
struct tp_osc_live {
    enum tp_grip grip;
    enum tp_variation variation;
    enum tp_location location;
    enum tp_dynamic dynamic;
    double tempo_bpm;
    struct tp_score *loaded;  /* the score /score/play plays */
    struct tp_score *playing; /* the score being played, NULL when none */
    struct tp_prepared_score *loaded_prepared, *playing_prepared; /* their strokes */
    struct tp_prepared_body *pending_body; /* a /grip's body, swapped in when idle */
    int loaded_has_body;                   /* loaded_prepared still holds a body of its own */
    int performer;                         /* the performer of /grip bodies (the daemon's) */
    int body_performer;                    /* the simulated body's performer */
    double score_offset_s;                 /* simulated time of the playing score's time 0 */
    double next_onset_s; /* when the last round queued ends: the next one's first onset */
    int tempo_sent;      /* a /tempo came: looping rounds follow tempo_bpm */
    int looping, tips_on;
    int ready; /* /live/ready: the ready stance asked for */
    long impacts;
    struct tp_osc_pending_hit pending[TP_LIVE_STROKES_MAX]; /* by slot (id's remainder) */
    int pending_count;
    long hit_serial;
    struct tp_osc_loop_command held[TP_OSC_HELD_HITS_MAX]; /* a ring from held_first */
    int held_first, held_count;
    double latency_ms[TP_VARIATION_COUNT];
    long timetag_hits;
    double timetag_error_ms, timetag_worst_ms;
    long steps_skipped_busy; /* steps skipped after a step that used the CPU for long */
    long steps_late_busy;    /* steps late through the loop's own work */
    struct tp_osc_reply_to motion_sender; /* of the last /hit, /score/play, stop, /gains */
    int watchdog_logged;                  /* a watchdog reset was logged ... */
    double watchdog_logged_s;             /* at this simulated time */
    long watchdog_unlogged;               /* resets since, counted but not logged */
    struct tp_osc_drums drums;
    struct tp_osc_roll roll;
};

struct tp_osc_daemon {
    struct tp_simulation *sim;
    struct tp_queue *commands; /* OSC thread -> loop, of struct tp_osc_loop_command */
    struct tp_queue *outgoing; /* loop -> sender, of struct tp_osc_outgoing */
    sem_t outgoing_ready;      /* posted after each push to outgoing */
    struct tp_subscribers subscribers;
    struct tp_loop_clock clock;
    atomic_long commands_refused; /* the command queue was full */
    atomic_long outgoing_dropped; /* the outgoing queue was full */
    atomic_int *stop;             /* set by SIGINT / SIGTERM */
    atomic_int busy_command;      /* the command kind being applied, -1 none */
    atomic_int loop_done;         /* the step loop has returned */
    atomic_int body_grip;         /* the simulated body's grip, kept by the loop */
    atomic_int body_performer;    /* and its performer */
    int64_t started_ns;           /* CLOCK_MONOTONIC when the loop started */
    struct tp_osc_live live;
};

/* Sets the live defaults (german grip, legato, one_third, mf, 90 bpm) and
 * the performer of the body the simulation starts with. */
void tp_osc_live_init(struct tp_osc_live *live, int performer);

/* The step loop: steps the simulation at the clock's rate until *stop,
 * applying commands between steps and pushing events to outgoing. */
void tp_osc_loop_run(struct tp_osc_daemon *daemon);

/* The loop's handling of one command, and of one step's events and
 * progress (what tp_osc_loop_run does between steps; the fuzz target of
 * tests/fuzz/ drives them itself). */
void tp_osc_loop_apply(struct tp_osc_daemon *daemon, const struct tp_osc_loop_command *command);
void tp_osc_loop_after_step(struct tp_osc_daemon *daemon);

/* Cancels every live hit (and every /hit held for a grip), telling each
 * sender why; returns how many. */
int tp_osc_loop_clear_hits(struct tp_osc_daemon *daemon, const char *why);

/* Frees what the loop retires (any of them may be NULL). */
void tp_osc_free_retired(struct tp_score *score, struct tp_prepared_score *prepared,
                         struct tp_prepared_body *body);

/* Pushes a record for the sender thread; counts it dropped when full. */
void tp_osc_push_outgoing(struct tp_osc_daemon *daemon, const struct tp_osc_outgoing *record);

/* An /error "ADDRESS: message" to `to` (logged when to.host is ""). */
void tp_osc_push_error(struct tp_osc_daemon *daemon, const struct tp_osc_reply_to *to,
                       const char *address, const struct tp_error *err);
void tp_osc_push_message(struct tp_osc_daemon *daemon, const struct tp_osc_reply_to *to,
                         const char *address, const char *message);

/* A pending hit's record for a new live stroke (its id set), or NULL when
 * TP_LIVE_STROKES_MAX are pending; and its end. */
struct tp_osc_pending_hit *tp_osc_pending_new(struct tp_osc_live *live);
void tp_osc_pending_end(struct tp_osc_live *live, struct tp_osc_pending_hit *pending);

/* The simulated time now, s. */
double tp_osc_now_s(const struct tp_osc_daemon *daemon);

/* ---- the live roll (osc_roll.c), on the step loop ------------------------ */

/* /roll 1 starts a roll or changes the one playing; /roll 0 ends it after
 * the stroke in flight. Replies /roll/planned, /roll/ended or /error. */
void tp_osc_roll_command(struct tp_osc_daemon *daemon,
                         const struct tp_osc_loop_command *command);

/* /dynamic while rolling: the roll swells or fades to it. */
void tp_osc_roll_dynamic(struct tp_osc_daemon *daemon, enum tp_dynamic dynamic);

/* After each step: queues the roll's strokes due; forgets those landed. */
void tp_osc_roll_after_step(struct tp_osc_daemon *daemon);

/* A live roll's stroke landed or will not be played. */
void tp_osc_roll_stroke_done(struct tp_osc_live *live, int id);

/* The roll stops without a reply (its strokes were cancelled). */
void tp_osc_roll_forget(struct tp_osc_live *live);

/* ---- the live drums (osc_drums.c), on the step loop ---------------------- */

/* The default set (the paper's one drum) at its tuning. */
void tp_osc_drums_init(struct tp_osc_drums *drums);

/* One /drum per drum of the set to `to` (every subscriber when to->host is
 * ""). */
void tp_osc_drums_announce(struct tp_osc_daemon *daemon, const struct tp_osc_reply_to *to);

/* /drums: makes command->drums the live set, refused with /error while a
 * score plays or live strokes are waiting. */
void tp_osc_drums_set(struct tp_osc_daemon *daemon, const struct tp_osc_loop_command *command);

/* /tune: the pedal retunes a drum; its /drum is sent when it has moved. */
void tp_osc_drums_tune(struct tp_osc_daemon *daemon, const struct tp_osc_loop_command *command);

/* The drum and tuning a /hit plays on (its pitch, @DRUM, or the hand's last
 * drum), with wanted_s the earliest its impact may be (simulated time).
 * Returns 0, or -1 with err: no drum tuned to the pitch, no such drum, one
 * the performer cannot reach, or one whose pedal is still moving. */
int tp_osc_drums_for_hit(struct tp_osc_daemon *daemon, const struct tp_osc_hit *hit,
                         double wanted_s, int *drum, double *pitch_hz, struct tp_error *err);

/* A score was loaded: its `drums` line, when it has one, makes its set the
 * live one, at once when idle, else when idle again. */
void tp_osc_drums_score_loaded(struct tp_osc_daemon *daemon, const struct tp_score *score);

/* A score starts playing: its set is the simulation's from now on. */
void tp_osc_drums_score_plays(struct tp_osc_daemon *daemon, const struct tp_score *score);

/* After each step: the /drum of each pedal that has moved, and a loaded
 * score's set once idle. */
void tp_osc_drums_after_step(struct tp_osc_daemon *daemon);

#ifdef __cplusplus
}
#endif

#endif
