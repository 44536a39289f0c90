/* render.h — the offline renderer's parts, private to `timpanistd render`
 * (render.c and its render_*.c files): a thin shell that plays a score
 * through the engine as fast as the machine allows and writes files (the
 * paper's Figure 1 end to end, without real time).
 *
 *  render.c          the command: inputs, the kinematic plan or the physics
 *  render_options.c  the command line
 *  render_output.c   every output written under a temporary name and all of
 *                    them renamed together once complete, or none
 *  render_csv.c      the events and trajectory CSV files
 *  render_physics.c  the two hands simulated apart on two threads, merged
 *  render_audio.c    the contacts through the sound feedback
 * The motion file is the engine's BVH writer (engine/bvh_motion.h).
 */
#ifndef TP_RENDER_H
#define TP_RENDER_H

#include <stdio.h>

#include "bvh_motion.h"
#include "gesture_db.h"
#include "planner.h"
#include "playable.h"
#include "score.h"
#include "shells.h"
#include "simulation.h"

/* The trajectory CSV's rate, Hz (100 Hz or more); with the physics, every
 * n-th step for the n nearest to it (200 Hz at 1 kHz). */
#define TP_RENDER_TRAJECTORY_RATE_HZ 200
/* The motion file's frame rate by default, Hz (motion capture rates are
 * 120 Hz or more; a fast stroke turns a joint no more than 20 deg between
 * frames at this rate): with the physics, every n-th step, n = step rate /
 * this when that is whole, else the nearest whole n (--motion-rate asks for
 * an exact rate, which the step rate must then be a whole multiple of). */
#define TP_RENDER_MOTION_RATE_HZ 500
/* The --motion-rate range, Hz. */
#define TP_RENDER_MOTION_RATE_MIN_HZ 10.0
/* Kept after the last planned motion, s, so the hands are seen at rest. */
#define TP_RENDER_TAIL_S 0.25
/* The largest --humanize, ms (a loose drummer's spread is about 10 ms). */
#define TP_RENDER_HUMANIZE_MAX_MS 20.0
#define TP_RENDER_MAX_GAINS 64

struct tp_render_gain {
    char joint[32];
    double ks, kd;
};

struct tp_render_options {
    const char *score, *events, *trajectory, *audio, *motion;
    const char *sound;
    const char *audio_format; /* pcm24, pcm16 or float */
    double gain_db;           /* the audio's gain */
    unsigned seed;
    double humanize_ms;
    int kinematic;
    double rate_hz;
    double motion_rate_hz; /* the motion's frame rate (resolved after parsing) */
    const char *data_dir;
    struct tp_render_gain gains[TP_RENDER_MAX_GAINS];
    int gain_count;
};

/* ---- render_options.c */

/* Returns 0 to go on, or the exit code (0 after --help); *done says which. */
int tp_render_parse_options(int argc, char **argv, const struct tp_cli *cli,
                            struct tp_render_options *opt, int *done);

/* ---- render.c */

/* "FILE:LINE:COL: error: MSG" on stderr. */
void tp_render_print_error(const struct tp_error *err);

/* The performer and grip the score opens with. */
void tp_render_score_player(const struct tp_score *score, int *performer, enum tp_grip *grip);

/* ---- render_output.c */

/* Every output asked for, checked before any work: the audio's format by
 * its extension, each directory there and writable, each path no directory,
 * not the score and not another output's. Returns 0, or EXIT_USAGE after a
 * message that names the user's path and what is expected. */
int tp_render_check_outputs(const struct tp_render_options *opt);

/* Removes every temporary file on SIGINT or SIGTERM, then ends by it. */
void tp_render_catch_stop_signals(void);

/* Opens path's temporary sibling for writing (recorded for the commit);
 * NULL with a message naming path. */
FILE *tp_render_open_output(const char *path);

/* Closes a file of tp_render_open_output. Returns 0, or 1 with a message
 * naming path. */
int tp_render_close_output(FILE *file, const char *path);

/* Records the temporary name that a writer of its own makes for path (the
 * audio's, with the extension kept last), into partial. */
void tp_render_track_output(const char *path, char *partial, size_t size);

/* With status 0, renames every temporary file onto its path (stop signals
 * blocked meanwhile); otherwise, or when a rename fails, removes those not
 * renamed. Returns the status, 1 after a failed rename. */
int tp_render_commit_outputs(int status);

/* Writes a take as BVH with the database's hierarchy to opt->motion (under
 * its temporary name). Returns 0 or 1. */
int tp_render_write_motion(const struct tp_render_options *opt, const struct tp_gesture_db *db,
                           int performer, enum tp_grip grip, const struct tp_motion_take *take);

/* ---- render_csv.c */

/* The contacts of a run, in the order their peak force became known; the
 * open contact of each hand gets its duration and impulse when it ends. */
struct tp_contact_log {
    struct tp_impact *rows;
    int count, capacity;
    int open[TP_HAND_COUNT];
};

/* Adds an event to the log. Returns 0, or -1 when memory is short. */
int tp_contact_log_add(struct tp_contact_log *log, const struct tp_event *event);

/* Both logs in one, in time order. Returns 0, or -1 when memory is short. */
int tp_contact_log_merge(const struct tp_contact_log logs[TP_HAND_COUNT],
                         struct tp_contact_log *out);

int tp_render_write_events(const struct tp_contact_log *log, const char *path);

/* The trajectory CSV: its header, then one row per sample, time and both
 * tips (the centres of the mallets' felt balls), m. */
void tp_render_trajectory_header(FILE *file);
void tp_render_trajectory_row(FILE *file, double t_s, const double left_m[3],
                              const double right_m[3]);

/* ---- render_physics.c */

int tp_render_physics(const struct tp_render_options *opt, const struct tp_gesture_db *db,
                      const struct tp_score *score);

/* ---- render_report.c */

/* Warns on stderr of each score note that did not play as scored: a stroke
 * that never struck, roll strokes that met the head again within 30 ms of
 * their impact, roll strokes that struck on average more than
 * TP_RENDER_ROLL_SHORT softer than target_n (per score entry: the force
 * each was matched to, tp_simulation_stroke_target_n; 0 for none; NULL:
 * not checked). Returns the number of notes warned of, or -1 without memory. */
#define TP_RENDER_ROLL_SHORT 0.03
int tp_render_report_playing(const struct tp_contact_log *contacts,
                             const struct tp_score *score, const double *target_n);

/* ---- render_audio.c */

/* Every contact rendered by the chosen sound feedback into opt->audio, each
 * on its drum's voice when the score names a set of drums. */
int tp_render_write_audio(const struct tp_render_options *opt, const struct tp_contact_log *log,
                          const struct tp_score *score);

#endif
