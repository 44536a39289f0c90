/* render.c — the offline renderer, `timpanistd render` (DESIGN.md): a thin
 * shell that plays a score through the engine as fast as the machine allows
 * and writes files (the paper's Figure 1 end to end, without real time).
 *
 * In: a score file, the gesture database of the data directory, options.
 * Out: the events CSV (one row per stick-head contact), the stick-tip
 * trajectory CSV, the motion as BVH, the audio; each written under a
 * temporary name, and all of them renamed together once every one is
 * complete (a stop signal before then removes the temporary files and
 * leaves existing outputs as they were), byte-identical for the same
 * inputs. With --kinematic the plan alone is rendered (section 3.2: the
 * planner's targets through forward kinematics, no physics). With the
 * physics, the two arms (separate ODE islands) are simulated apart, each in
 * a simulation of its own hand on a thread of its own, and merged: contacts
 * by onset, tips and angles step by step; the files do not depend on the
 * threads' timing.
 */
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bvh.h"
#include "gesture_db.h"
#include "planner.h"
#include "score.h"
#include "shells.h"
#include "simulation.h"
#include "skeleton.h"
#include "tps_render.h"

/* The trajectory CSV's rate, Hz (DESIGN.md: 100 Hz or more); with the
 * physics, every n-th step for the n nearest to it (200 Hz at 1 kHz). */
#define TRAJECTORY_RATE_HZ 200
/* The motion file's frame rate, Hz (motion capture rates are 120 Hz or
 * more); with the physics, every n-th step likewise (125 Hz at 1 kHz). */
#define MOTION_RATE_HZ 120
/* Kept after the last planned motion, s, so the hands are seen at rest. */
#define TAIL_S 0.25
#define MAX_GAINS 64

struct gain_override {
    char joint[32];
    double ks, kd;
};

struct render_options {
    const char *score, *events, *trajectory, *audio, *motion;
    const char *sound;
    unsigned seed;
    int kinematic;
    double rate_hz;
    const char *data_dir;
    struct gain_override gains[MAX_GAINS];
    int gain_count;
};

static const char usage[] =
    "usage: timpanistd render SCORE [--events F.csv] [--trajectory F.csv]\n"
    "                        [--audio F.wav] [--sound sample|signal|modal]\n"
    "                        [--motion F.bvh] [--seed N] [--kinematic] [--rate HZ]\n"
    "                        [--data DIR] [--gains JOINT:KS:KD]...\n"
    "  --events F.csv      one row per stick-head contact\n"
    "  --trajectory F.csv  the stick tips at 200 Hz\n"
    "  --audio F.wav       the impacts rendered by the sound feedback (48 kHz)\n"
    "  --sound KIND        sample, signal or modal (default modal)\n"
    "  --motion F.bvh      the motion as BVH\n"
    "  --seed N            seed for anything random (default 0)\n"
    "  --kinematic         the plan alone (forward kinematics, no physics)\n"
    "  --rate HZ           physics rate (default 1000)\n"
    "  --data DIR          the data directory (gesture database; read by timpanistd)\n"
    "  --gains J:KS:KD     servo gains of joint J (N m/rad, N m s/rad), repeatable\n";

/* ---- options ------------------------------------------------------------ */

static int parse_number(const char *text, double *out)
{
    char *end;
    errno = 0;
    double value = strtod(text, &end);
    if (errno != 0 || end == text || *end != '\0' || !isfinite(value))
        return -1;
    *out = value;
    return 0;
}

static int known_joint(const char *name)
{
    for (int i = 0; i < TP_ARM_DOF; i++)
        if (strcmp(tp_arm_dof_name((enum tp_arm_dof)i), name) == 0)
            return 1;
    return 0;
}

/* "JOINT:KS:KD" with a joint of skeleton.h and non-negative gains. */
static int parse_gains(const char *text, struct gain_override *out)
{
    const char *colon = strchr(text, ':');
    if (!colon || (size_t)(colon - text) >= sizeof out->joint)
        return -1;
    memcpy(out->joint, text, colon - text);
    out->joint[colon - text] = '\0';
    char ks_text[64], kd_text[64];
    const char *second = strchr(colon + 1, ':');
    if (!second || (size_t)(second - colon - 1) >= sizeof ks_text ||
        strlen(second + 1) >= sizeof kd_text)
        return -1;
    memcpy(ks_text, colon + 1, second - colon - 1);
    ks_text[second - colon - 1] = '\0';
    strcpy(kd_text, second + 1);
    if (!known_joint(out->joint) || parse_number(ks_text, &out->ks) != 0 ||
        parse_number(kd_text, &out->kd) != 0 || out->ks < 0 || out->kd < 0)
        return -1;
    return 0;
}

static int bad_usage(const char *what, const char *word)
{
    fprintf(stderr, "timpanistd render: %s%s%s\n%s", what, word ? ": " : "", word ? word : "",
            usage);
    return 2;
}

/* An option with a value: returns the value or NULL (missing). */
static const char *option_value(int argc, char **argv, int *i)
{
    if (*i + 1 >= argc)
        return NULL;
    return argv[++*i];
}

static int parse_valued_option(const char *name, const char *value,
                               struct render_options *opt)
{
    double number;
    if (strcmp(name, "--events") == 0)
        opt->events = value;
    else if (strcmp(name, "--trajectory") == 0)
        opt->trajectory = value;
    else if (strcmp(name, "--audio") == 0)
        opt->audio = value;
    else if (strcmp(name, "--motion") == 0)
        opt->motion = value;
    else if (strcmp(name, "--sound") == 0) {
        if (strcmp(value, "sample") && strcmp(value, "signal") && strcmp(value, "modal"))
            return bad_usage("expected --sound sample, signal or modal, not", value);
        opt->sound = value;
    } else if (strcmp(name, "--seed") == 0) {
        if (parse_number(value, &number) != 0 || number < 0 || number > 4294967295.0 ||
            number != floor(number))
            return bad_usage("expected a whole number from 0 to 4294967295 for --seed, not",
                             value);
        opt->seed = (unsigned)number;
    } else if (strcmp(name, "--rate") == 0) {
        if (parse_number(value, &number) != 0 || number < 250 || number > 20000)
            return bad_usage("expected a physics rate from 250 to 20000 Hz for --rate, not",
                             value);
        opt->rate_hz = number;
    } else if (strcmp(name, "--gains") == 0) {
        if (opt->gain_count == MAX_GAINS)
            return bad_usage("too many --gains", NULL);
        if (parse_gains(value, &opt->gains[opt->gain_count]) != 0)
            return bad_usage("expected --gains JOINT:KS:KD with a joint such as elbow_flex "
                             "and gains >= 0, not", value);
        opt->gain_count++;
    } else {
        return bad_usage("unknown option", name);
    }
    return 0;
}

/* Returns 0 to go on, or the exit code (0 after --help). *done says which. */
static int parse_options(int argc, char **argv, const struct tp_cli *cli,
                         struct render_options *opt, int *done)
{
    memset(opt, 0, sizeof *opt);
    opt->sound = "modal";
    opt->rate_hz = 1000.0;
    opt->data_dir = cli->data_dir;
    *done = 1;
    for (int i = 1; i < argc; i++) {
        const char *arg = argv[i];
        if (strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0) {
            fputs(usage, stdout);
            return 0;
        }
        if (strcmp(arg, "--kinematic") == 0) {
            opt->kinematic = 1;
        } else if (strncmp(arg, "--", 2) == 0) {
            const char *value = option_value(argc, argv, &i);
            if (!value)
                return bad_usage("missing value after", arg);
            int status = parse_valued_option(arg, value, opt);
            if (status != 0)
                return status;
        } else if (!opt->score) {
            opt->score = arg;
        } else {
            return bad_usage("more than one score", arg);
        }
    }
    if (!opt->score)
        return bad_usage("missing the score to render", NULL);
    *done = 0;
    return 0;
}

/* ---- inputs ------------------------------------------------------------- */

static void print_error(const struct tp_error *err)
{
    char text[512];
    fprintf(stderr, "%s\n", tp_error_format(err, text, sizeof text));
}

/* Loads the database and the score. Returns 0 or the exit code. */
static int load_inputs(const struct render_options *opt, struct tp_gesture_db *db,
                       struct tp_score *score)
{
    char dir[4200];
    snprintf(dir, sizeof dir, "%s/gestures", opt->data_dir);
    struct tp_error err;
    if (tp_gesture_db_load(dir, db, &err) != 0) {
        print_error(&err);
        return 1;
    }
    const char **names = calloc(db->performer_count + 1, sizeof *names);
    if (!names) {
        tp_gesture_db_free(db);
        fprintf(stderr, "timpanistd render: out of memory\n");
        return 1;
    }
    tp_gesture_db_performer_names(db, names);
    struct tp_performer_names performers = {names, db->performer_count};
    int status = tp_score_load(opt->score, &performers, score, &err);
    free(names);
    if (status != 0) {
        print_error(&err);
        tp_gesture_db_free(db);
        return 2;
    }
    return 0;
}

/* The performer and grip the score opens with. */
static void score_player(const struct tp_score *score, int *performer, enum tp_grip *grip)
{
    *performer = score->note_count > 0 ? score->notes[0].performer : 0;
    *grip = score->note_count > 0 ? score->notes[0].grip : TP_GERMAN;
}

/* ---- output files -------------------------------------------------------
 * Each output is written under a temporary name, recorded here before the
 * file is made. A SIGINT or SIGTERM handler (which can reach nothing but
 * static data) unlinks them all and ends the process by the signal as it
 * would have ended; once all are written they are renamed onto their paths
 * together with those signals blocked, so that a stop leaves every output
 * renamed or none. */

#define TP_RENDER_OUTPUTS_MAX 4 /* events, trajectory, motion, audio */

static struct {
    char partial[4200];
    char path[4200];
} tp_render_outputs[TP_RENDER_OUTPUTS_MAX];
static volatile sig_atomic_t tp_render_output_count;

static void on_render_stop(int signal_number)
{
    for (int i = 0; i < tp_render_output_count; i++)
        unlink(tp_render_outputs[i].partial);
    signal(signal_number, SIG_DFL);
    raise(signal_number);
}

static void stop_signals(sigset_t *set)
{
    sigemptyset(set);
    sigaddset(set, SIGINT);
    sigaddset(set, SIGTERM);
}

static void catch_stop_signals(void)
{
    struct sigaction action = {.sa_handler = on_render_stop};
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, NULL);
    sigaction(SIGTERM, &action, NULL);
}

/* Records partial, the temporary name of path, before it is made. */
static void track_output(const char *partial, const char *path)
{
    int index = tp_render_output_count;
    if (index >= TP_RENDER_OUTPUTS_MAX)
        return;
    snprintf(tp_render_outputs[index].partial, sizeof tp_render_outputs[index].partial, "%s",
             partial);
    snprintf(tp_render_outputs[index].path, sizeof tp_render_outputs[index].path, "%s", path);
    tp_render_output_count = index + 1;
}

/* With status 0, renames every temporary file onto its path (stop signals
 * blocked meanwhile); otherwise, or when a rename fails, removes those not
 * renamed. Returns the status, 1 after a failed rename. */
static int commit_outputs(int status)
{
    sigset_t blocked, previous;
    stop_signals(&blocked);
    pthread_sigmask(SIG_BLOCK, &blocked, &previous);
    for (int i = 0; i < tp_render_output_count; i++) {
        if (status == 0 && rename(tp_render_outputs[i].partial, tp_render_outputs[i].path) == 0)
            continue;
        if (status == 0)
            fprintf(stderr, "timpanistd render: cannot write %s: %s\n",
                    tp_render_outputs[i].path, strerror(errno));
        status = status ? status : 1;
        remove(tp_render_outputs[i].partial);
    }
    tp_render_output_count = 0;
    pthread_sigmask(SIG_SETMASK, &previous, NULL);
    return status;
}

/* Opens path's temporary sibling for writing. */
static FILE *open_partial(const char *path, char *partial, size_t size)
{
    snprintf(partial, size, "%s.partial", path);
    track_output(partial, path);
    FILE *file = fopen(partial, "w");
    if (!file)
        fprintf(stderr, "timpanistd render: cannot write %s: %s\n", partial, strerror(errno));
    return file;
}

/* Closes the temporary file (commit_outputs renames it onto path). Returns
 * 0 or 1. */
static int finish_partial(FILE *file, const char *path)
{
    int failed = ferror(file);
    failed |= fclose(file) != 0;
    if (!failed)
        return 0;
    fprintf(stderr, "timpanistd render: cannot write %s: %s\n", path, strerror(errno));
    return 1;
}

/* x as printf's "%.*f" writes it, at out; returns the characters written
 * (at most 32). The value is scaled and rounded here unless it is huge or
 * within a hair of a tie between two roundings: the scaling's error (half an
 * ulp, under 1e-7 below 1e9) can then not change the rounding, and the text is
 * printf's; otherwise printf writes it. */
static int format_fixed(char *out, double x, int decimals)
{
    static const double power[] = {1, 10, 100, 1e3, 1e4, 1e5, 1e6};
    double magnitude = fabs(x) * power[decimals];
    double whole = floor(magnitude), fraction = magnitude - whole;
    if (!(magnitude < 1e9) || fabs(fraction - 0.5) < 1e-6)
        return snprintf(out, 32, "%.*f", decimals, x);
    long digits = (long)whole + (fraction > 0.5);
    char reversed[24];
    int n = 0;
    for (int i = 0; i < decimals; i++, digits /= 10)
        reversed[n++] = (char)('0' + digits % 10);
    if (decimals > 0)
        reversed[n++] = '.';
    do {
        reversed[n++] = (char)('0' + digits % 10);
        digits /= 10;
    } while (digits > 0);
    int length = 0;
    if (signbit(x))
        out[length++] = '-';
    while (n > 0)
        out[length++] = reversed[--n];
    return length;
}

/* One trajectory row: time and both tips ("%.4f,%.6f,...,%.6f\n"). */
static void write_tips_row(FILE *file, double t_s, const double left_m[3],
                           const double right_m[3])
{
    char row[8 * 34];
    int length = format_fixed(row, t_s, 4);
    for (int k = 0; k < 6; k++) {
        row[length++] = ',';
        length += format_fixed(row + length, k < 3 ? left_m[k] : right_m[k - 3], 6);
    }
    row[length++] = '\n';
    fwrite(row, 1, length, file);
}

static const char trajectory_header[] = "time,left_x,left_y,left_z,right_x,right_y,right_z\n";

/* The planned angles of both hands at t_s. */
static void plan_angles(const struct tp_planner *planner, double t_s,
                        double angles_rad[TP_HAND_COUNT][TP_ARM_DOF])
{
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        struct tp_arm_target target;
        tp_planner_sample(planner, (enum tp_hand)h, t_s, &target);
        memcpy(angles_rad[h], target.angle_rad, sizeof target.angle_rad);
    }
}

static int write_plan_trajectory(const struct tp_planner *planner, double end_s,
                                 const char *path)
{
    char partial[4200];
    FILE *file = open_partial(path, partial, sizeof partial);
    if (!file)
        return 1;
    fputs(trajectory_header, file);
    const struct tp_skeleton *sk = tp_planner_skeleton(planner);
    long rows = (long)ceil(end_s * TRAJECTORY_RATE_HZ) + 1;
    for (long i = 0; i < rows; i++) {
        double t_s = (double)i / TRAJECTORY_RATE_HZ;
        double q[TP_HAND_COUNT][TP_ARM_DOF];
        plan_angles(planner, t_s, q);
        struct tp_arm_pose left, right;
        tp_arm_fk(sk, TP_LEFT, q[TP_LEFT], &left);
        tp_arm_fk(sk, TP_RIGHT, q[TP_RIGHT], &right);
        write_tips_row(file, t_s, left.tip_m, right.tip_m);
    }
    return finish_partial(file, path);
}

/* ---- motion (BVH) ------------------------------------------------------- */

/* Where each joint DOF of an arm sits in the database's BVH hierarchy
 * (data/tools/gen-gestures.c): joint name after "Right"/"Left", channel. */
static const struct {
    const char *joint;
    enum tp_bvh_channel channel;
} dof_channel[TP_ARM_DOF] = {
    [TP_SHOULDER_Z] = {"Shoulder", TP_BVH_ZROTATION},
    [TP_SHOULDER_Y] = {"Shoulder", TP_BVH_YROTATION},
    [TP_SHOULDER_X] = {"Shoulder", TP_BVH_XROTATION},
    [TP_ELBOW_FLEX] = {"Elbow", TP_BVH_YROTATION},
    [TP_FOREARM_ROLL] = {"Forearm", TP_BVH_XROTATION},
    [TP_WRIST_FLEX] = {"Wrist", TP_BVH_YROTATION},
    [TP_WRIST_DEV] = {"Wrist", TP_BVH_ZROTATION},
    [TP_GRIP_Y] = {"Stick", TP_BVH_YROTATION},
    [TP_GRIP_Z] = {"Stick", TP_BVH_ZROTATION},
};

/* The frame-row index of every DOF of both arms; -1 with a message when the
 * hierarchy lacks one. */
static int map_channels(const struct tp_bvh *bvh, const char *file,
                        int column[TP_HAND_COUNT][TP_ARM_DOF])
{
    static const char *const side[TP_HAND_COUNT] = {"Left", "Right"};
    for (int h = 0; h < TP_HAND_COUNT; h++)
        for (int i = 0; i < TP_ARM_DOF; i++) {
            char name[64];
            snprintf(name, sizeof name, "%s%s", side[h], dof_channel[i].joint);
            int joint = tp_bvh_find_joint(bvh, name);
            int channel = joint < 0 ? -1
                                    : tp_bvh_joint_channel(&bvh->joints[joint],
                                                           dof_channel[i].channel);
            if (channel < 0) {
                fprintf(stderr, "timpanistd render: %s: expected joint %s with a %s "
                                "channel for --motion\n", file, name,
                        tp_bvh_channel_name(dof_channel[i].channel));
                return -1;
            }
            column[h][i] = bvh->joints[joint].first_channel + channel;
        }
    return 0;
}

/* The hierarchy of the database's unit for this performer and grip, with
 * its first frame (the root's pose). Returns 0 or -1 with a message. */
static int database_hierarchy(const char *data_dir, const struct tp_gesture_db *db,
                              int performer, enum tp_grip grip, struct tp_bvh *bvh,
                              double **root_row)
{
    const struct tp_gesture_unit *unit = NULL;
    for (int i = 0; i < db->unit_count && !unit; i++)
        if (db->units[i].performer == performer && db->units[i].grip == grip)
            unit = &db->units[i];
    if (!unit) {
        fprintf(stderr, "timpanistd render: no unit of performer %d with the %s grip to "
                        "take the BVH hierarchy from\n", performer, tp_grip_name(grip));
        return -1;
    }
    char path[4400];
    snprintf(path, sizeof path, "%s/gestures/%s", data_dir, unit->file);
    struct tp_error err;
    if (tp_bvh_read(path, bvh, &err) != 0) {
        print_error(&err);
        return -1;
    }
    *root_row = malloc((bvh->channel_count + 1) * sizeof **root_row);
    if (!*root_row || bvh->frame_count < 1) {
        fprintf(stderr, "timpanistd render: %s: no frame to take the root's pose from\n",
                path);
        free(*root_row);
        tp_bvh_free(bvh);
        return -1;
    }
    memcpy(*root_row, bvh->frames, bvh->channel_count * sizeof **root_row);
    return 0;
}

/* Recorded joint angles of both arms, one entry per motion frame. */
struct motion_take {
    double (*angles_rad)[TP_HAND_COUNT][TP_ARM_DOF];
    int frame_count;
    double frame_time_s;
};

/* A motion value as tp_bvh_write writes it ("%.*f", "-0" as "0"), at out;
 * returns its length. */
static int format_bvh_value(char *out, double value, int decimals)
{
    int length = format_fixed(out, value, decimals);
    int negative_zero = out[0] == '-';
    for (int i = 1; i < length && negative_zero; i++)
        negative_zero = out[i] == '0' || out[i] == '.';
    if (negative_zero) {
        memmove(out, out + 1, length - 1);
        length--;
    }
    return length;
}

/* How each channel of a frame row is written: an arm's degree of freedom
 * (hand * TP_ARM_DOF + dof, with its decimals), or the root's pose, the
 * same text in every frame. */
struct motion_row_layout {
    int channel_count;
    int *arm_dof;          /* -1: a constant channel */
    int *decimals;
    char (*constant)[32];
    int *constant_length;
};

static int layout_rows(const struct tp_bvh *bvh, const double *root_row,
                       const int column[TP_HAND_COUNT][TP_ARM_DOF],
                       const struct tp_bvh_precision *precision,
                       struct motion_row_layout *out)
{
    int n = bvh->channel_count;
    out->channel_count = n;
    out->arm_dof = malloc((n + 1) * sizeof *out->arm_dof);
    out->decimals = malloc((n + 1) * sizeof *out->decimals);
    out->constant = malloc((n + 1) * sizeof *out->constant);
    out->constant_length = malloc((n + 1) * sizeof *out->constant_length);
    if (!out->arm_dof || !out->decimals || !out->constant || !out->constant_length)
        return -1;
    for (int j = 0; j < bvh->joint_count; j++)
        for (int c = 0; c < bvh->joints[j].channel_count; c++)
            out->decimals[bvh->joints[j].first_channel + c] =
                bvh->joints[j].channel[c] <= TP_BVH_ZPOSITION ? precision->position_decimals
                                                              : precision->rotation_decimals;
    for (int c = 0; c < n; c++)
        out->arm_dof[c] = -1;
    for (int h = 0; h < TP_HAND_COUNT; h++)
        for (int i = 0; i < TP_ARM_DOF; i++)
            out->arm_dof[column[h][i]] = h * TP_ARM_DOF + i;
    for (int c = 0; c < n; c++)
        out->constant_length[c] = format_bvh_value(out->constant[c], root_row[c],
                                                   out->decimals[c]);
    return 0;
}

static void free_layout(struct motion_row_layout *layout)
{
    free(layout->arm_dof);
    free(layout->decimals);
    free(layout->constant);
    free(layout->constant_length);
}

/* The MOTION section: every frame, the root as in the database, the arms as
 * recorded (degrees). */
static void write_motion_rows(FILE *file, const struct motion_row_layout *layout,
                              const struct motion_take *take, char *row)
{
    fprintf(file, "MOTION\nFrames: %d\nFrame Time: %.8f\n", take->frame_count,
            take->frame_time_s);
    for (int f = 0; f < take->frame_count; f++) {
        const double *angles_rad = &take->angles_rad[f][0][0];
        int length = 0;
        for (int c = 0; c < layout->channel_count; c++) {
            if (c > 0)
                row[length++] = ' ';
            int dof = layout->arm_dof[c];
            if (dof >= 0) {
                length += format_bvh_value(row + length, angles_rad[dof] * (180.0 / M_PI),
                                           layout->decimals[c]);
            } else {
                memcpy(row + length, layout->constant[c], layout->constant_length[c]);
                length += layout->constant_length[c];
            }
        }
        row[length++] = '\n';
        fwrite(row, 1, length, file);
    }
}

/* The HIERARCHY section as tp_bvh_write writes it (the file up to its
 * MOTION line), written through partial. Returns a string to free, or NULL
 * with a message. */
static char *hierarchy_text(struct tp_bvh *bvh, double frame_time_s, const char *partial)
{
    static const struct tp_bvh_precision precision = {5, 4, 3};
    struct tp_error err;
    if (tp_bvh_alloc_frames(bvh, 0, frame_time_s) != 0 ||
        tp_bvh_write(partial, bvh, &precision, &err) != 0) {
        fprintf(stderr, "timpanistd render: cannot write %s\n", partial);
        return NULL;
    }
    FILE *file = fopen(partial, "r");
    long size = file && fseek(file, 0, SEEK_END) == 0 ? ftell(file) : -1;
    char *text = size >= 0 ? malloc(size + 1) : NULL;
    size_t length = 0;
    if (text && fseek(file, 0, SEEK_SET) == 0)
        length = fread(text, 1, size, file);
    if (file)
        fclose(file);
    char *motion = NULL;
    if (text) {
        text[length] = '\0';
        motion = strstr(text, "\nMOTION\n");
    }
    if (!motion) {
        fprintf(stderr, "timpanistd render: cannot write %s\n", partial);
        free(text);
        return NULL;
    }
    motion[1] = '\0';
    return text;
}

/* Writes the take as BVH through partial (the hierarchy, then the rows).
 * Returns 0 or 1. */
static int write_bvh_take(struct tp_bvh *bvh, const double *root_row,
                          const int column[TP_HAND_COUNT][TP_ARM_DOF],
                          const struct motion_take *take, const char *partial)
{
    static const struct tp_bvh_precision precision = {5, 4, 3};
    char *hierarchy = hierarchy_text(bvh, take->frame_time_s, partial);
    if (!hierarchy)
        return 1;
    struct motion_row_layout layout;
    memset(&layout, 0, sizeof layout);
    char *row = malloc((size_t)bvh->channel_count * 33 + 2);
    FILE *file = NULL;
    if (row && layout_rows(bvh, root_row, column, &precision, &layout) == 0)
        file = fopen(partial, "w");
    int status = 1;
    if (file) {
        fputs(hierarchy, file);
        write_motion_rows(file, &layout, take, row);
        status = ferror(file) != 0;
        status |= fclose(file) != 0;
    }
    if (status)
        fprintf(stderr, "timpanistd render: cannot write %s\n", partial);
    free(row);
    free_layout(&layout);
    free(hierarchy);
    return status;
}

/* Writes a take as BVH with the database's hierarchy, under a temporary
 * name (commit_outputs renames it onto opt->motion). Returns 0 or 1. */
static int write_motion(const struct render_options *opt, const struct tp_gesture_db *db,
                        int performer, enum tp_grip grip, const struct motion_take *take)
{
    if (take->frame_count > TP_BVH_MAX_FRAMES) {
        fprintf(stderr, "timpanistd render: %d motion frames: more than a BVH file holds "
                        "(%d)\n", take->frame_count, TP_BVH_MAX_FRAMES);
        return 1;
    }
    struct tp_bvh bvh;
    double *root_row;
    if (database_hierarchy(opt->data_dir, db, performer, grip, &bvh, &root_row) != 0)
        return 1;
    int column[TP_HAND_COUNT][TP_ARM_DOF];
    char partial[4200];
    snprintf(partial, sizeof partial, "%s.partial", opt->motion);
    track_output(partial, opt->motion);
    int status = 1;
    if (map_channels(&bvh, opt->motion, column) == 0)
        status = write_bvh_take(&bvh, root_row, column, take, partial);
    free(root_row);
    tp_bvh_free(&bvh);
    return status;
}

/* The plan's angles at the motion rate from 0 to end_s. */
static int write_plan_motion(const struct render_options *opt, const struct tp_gesture_db *db,
                             int performer, const struct tp_planner *planner, double end_s)
{
    struct motion_take take;
    take.frame_count = (int)ceil(end_s * MOTION_RATE_HZ) + 1;
    take.frame_time_s = 1.0 / MOTION_RATE_HZ;
    take.angles_rad = malloc(take.frame_count * sizeof *take.angles_rad);
    if (!take.angles_rad) {
        fprintf(stderr, "timpanistd render: out of memory for --motion\n");
        return 1;
    }
    for (int f = 0; f < take.frame_count; f++)
        plan_angles(planner, (double)f / MOTION_RATE_HZ, take.angles_rad[f]);
    int status = write_motion(opt, db, performer, tp_planner_skeleton(planner)->grip, &take);
    free(take.angles_rad);
    return status;
}

/* ---- the physics --------------------------------------------------------- */

/* The contacts of a run, in the order their peak force became known; the
 * open contact of each hand gets its duration and impulse when it ends. */
struct contact_log {
    struct tp_impact *rows;
    int count, capacity;
    int open[TP_HAND_COUNT];
};

static int log_contact(struct contact_log *log, const struct tp_event *event)
{
    const struct tp_impact *impact = &event->impact;
    int hand = impact->hand == TP_LEFT ? TP_LEFT : TP_RIGHT;
    if (event->kind == TP_EVENT_CONTACT_END && log->open[hand] >= 0) {
        struct tp_impact *row = &log->rows[log->open[hand]];
        row->contact_ms = impact->contact_ms;
        row->impulse_ns = impact->impulse_ns;
        row->force_n = fmax(row->force_n, impact->force_n);
        log->open[hand] = -1;
        return 0;
    }
    if (log->count == log->capacity) {
        int capacity = log->capacity ? 2 * log->capacity : 256;
        struct tp_impact *rows = realloc(log->rows, capacity * sizeof *rows);
        if (!rows)
            return -1;
        log->rows = rows;
        log->capacity = capacity;
    }
    log->rows[log->count] = *impact;
    log->open[hand] = event->kind == TP_EVENT_IMPACT ? log->count : -1;
    log->count++;
    return 0;
}

/* Time order; at the same onset the left hand first, then by note and
 * primary first: a total order, so the file does not depend on the sort. */
static int by_onset(const void *a, const void *b)
{
    const struct tp_impact *x = a, *y = b;
    if (x->time_s != y->time_s)
        return x->time_s < y->time_s ? -1 : 1;
    if (x->hand != y->hand)
        return (int)x->hand - (int)y->hand;
    if (x->note != y->note)
        return x->note - y->note;
    return y->primary - x->primary;
}

static int write_events(const struct contact_log *log, const char *path)
{
    char partial[4200];
    FILE *file = open_partial(path, partial, sizeof partial);
    if (!file)
        return 1;
    fputs("time,hand,note,primary,x,y,r,theta,velocity,force,contact_ms,impulse\n", file);
    for (int i = 0; i < log->count; i++) {
        const struct tp_impact *c = &log->rows[i];
        fprintf(file, "%.4f,%s,%d,%d,%.5f,%.5f,%.4f,%.4f,%.4f,%.3f,%.2f,%.6f\n", c->time_s,
                tp_hand_name(c->hand), c->note, c->primary, c->x_m, c->y_m, c->r,
                c->theta_rad, c->velocity_mps, c->force_n, c->contact_ms, c->impulse_ns);
    }
    return finish_partial(file, path);
}

/* One hand's run: a simulation of that hand alone (each arm is its own ODE
 * island, so the hands are simulated apart, on two threads), and what it
 * records: its tip and its angles every so many steps, its contacts. */
struct hand_run {
    struct tp_simulation *sim;
    enum tp_hand hand;
    double end_s;
    long trajectory_stride, motion_stride; /* steps between samples; 0: none */
    double (*tips)[4];                     /* time s, tip x, y, z m per sample */
    long tip_count, tip_capacity;
    double (*angles_rad)[TP_ARM_DOF];      /* per motion frame */
    long frame_count, frame_capacity;
    struct contact_log contacts;
    int failed;
    char message[300];                     /* why it failed */
};

/* Room for one more element in a growing array. Returns 0 or -1. */
static int grow(void **array, long *capacity, long count, size_t size)
{
    if (count < *capacity)
        return 0;
    long wanted = *capacity ? 2 * *capacity : 1024;
    void *grown = realloc(*array, wanted * size);
    if (!grown)
        return -1;
    *array = grown;
    *capacity = wanted;
    return 0;
}

/* Steps between samples at about rate_hz. */
static long sample_stride(const struct tp_simulation *sim, double rate_hz)
{
    long stride = lround(1.0 / (tp_simulation_step_s(sim) * rate_hz));
    return stride > 1 ? stride : 1;
}

/* Records the hand's tip and angles when their next sample is due after
 * `step` steps. */
static int record_samples(struct hand_run *run, long step)
{
    if (run->trajectory_stride && step % run->trajectory_stride == 0) {
        if (grow((void **)&run->tips, &run->tip_capacity, run->tip_count, sizeof *run->tips))
            return -1;
        double tips_m[TP_HAND_COUNT][3];
        tp_simulation_tips(run->sim, tips_m[TP_LEFT], tips_m[TP_RIGHT]);
        double *row = run->tips[run->tip_count++];
        row[0] = tp_simulation_time_s(run->sim);
        memcpy(row + 1, tips_m[run->hand], sizeof tips_m[run->hand]);
    }
    if (run->motion_stride && step % run->motion_stride == 0) {
        if (grow((void **)&run->angles_rad, &run->frame_capacity, run->frame_count,
                 sizeof *run->angles_rad))
            return -1;
        double angles_rad[TP_HAND_COUNT][TP_ARM_DOF];
        tp_simulation_angles(run->sim, angles_rad);
        memcpy(run->angles_rad[run->frame_count++], angles_rad[run->hand],
               sizeof angles_rad[run->hand]);
    }
    return 0;
}

static void fail_run(struct hand_run *run, const char *message)
{
    run->failed = 1;
    snprintf(run->message, sizeof run->message, "%s", message);
}

/* Steps the hand's simulation until end_s, taking its events after every
 * step; on a watchdog reset or without memory it stops, failed. */
static void *simulate_hand(void *arg)
{
    struct hand_run *run = arg;
    struct tp_error err;
    if (tp_simulation_prepare_thread(&err) != 0) {
        fail_run(run, err.msg);
        return NULL;
    }
    long step = 0;
    int out_of_memory = record_samples(run, step) != 0;
    while (!out_of_memory && tp_simulation_time_s(run->sim) < run->end_s) {
        tp_simulation_step(run->sim);
        step++;
        struct tp_event event;
        while (tp_simulation_next_event(run->sim, &event)) {
            if (event.kind == TP_EVENT_WATCHDOG) {
                run->failed = 1;
                snprintf(run->message, sizeof run->message,
                         "the simulation was reset at %.3f s: %s",
                         tp_simulation_time_s(run->sim), event.message);
                return NULL;
            }
            out_of_memory |= log_contact(&run->contacts, &event) != 0;
        }
        out_of_memory |= record_samples(run, step) != 0;
    }
    if (out_of_memory)
        fail_run(run, "out of memory for the recorded motion");
    return NULL;
}

/* Both hands at once: the left on a thread of its own, the right on this
 * one (or after the left when no thread can be started). The runs share
 * nothing, so the results do not depend on the threads' timing. */
static void simulate_both_hands(struct hand_run runs[TP_HAND_COUNT])
{
    pthread_t left;
    int threaded = pthread_create(&left, NULL, simulate_hand, &runs[TP_LEFT]) == 0;
    if (!threaded)
        simulate_hand(&runs[TP_LEFT]);
    simulate_hand(&runs[TP_RIGHT]);
    if (threaded)
        pthread_join(left, NULL);
}

/* A simulation of the score's player for one hand, with the gains asked
 * for, playing. */
static struct tp_simulation *start_simulation(const struct render_options *opt,
                                              const struct tp_gesture_db *db,
                                              const struct tp_score *score,
                                              enum tp_hand hand, int *status)
{
    struct tp_simulation_config config;
    tp_simulation_config_default(&config, db);
    config.hand_mask = 1u << hand;
    config.rate_hz = opt->rate_hz;
    config.seed = opt->seed;
    score_player(score, &config.performer, &config.grip);
    struct tp_error err;
    struct tp_simulation *sim = tp_simulation_new(&config, &err);
    *status = 1;
    if (!sim) {
        print_error(&err);
        return NULL;
    }
    for (int i = 0; i < opt->gain_count; i++) {
        const struct gain_override *g = &opt->gains[i];
        if (tp_simulation_set_gains(sim, g->joint, g->ks, g->kd, &err) != 0) {
            print_error(&err);
            *status = 2;
            tp_simulation_free(sim);
            return NULL;
        }
    }
    if (tp_simulation_play_score(sim, score, 0.0, &err) != 0) {
        snprintf(err.file, sizeof err.file, "%s", opt->score);
        print_error(&err);
        *status = 2;
        tp_simulation_free(sim);
        return NULL;
    }
    *status = 0;
    return sim;
}

/* ---- audio ------------------------------------------------------------ */

/* path with ".partial" before its extension (the writer picks the format by
 * the extension). */
static void partial_audio_name(const char *path, char *out, size_t size)
{
    const char *dot = strrchr(path, '.');
    const char *slash = strrchr(path, '/');
    if (!dot || (slash && dot < slash))
        dot = path + strlen(path);
    snprintf(out, size, "%.*s.partial%s", (int)(dot - path), path, dot);
}

/* Every contact rendered by the chosen sound feedback into opt->audio. */
static int write_audio(const struct render_options *opt, const struct contact_log *log)
{
    struct tps_render_options options;
    tps_render_options_default(&options);
    tps_sound_from_name(opt->sound, &options.sound);
    snprintf(options.samples_path, sizeof options.samples_path, "%s/samples", opt->data_dir);
    struct tps_render_event *events = calloc(log->count + 1, sizeof *events);
    if (!events) {
        fprintf(stderr, "timpanistd render: out of memory for --audio\n");
        return 1;
    }
    for (int i = 0; i < log->count; i++) {
        const struct tp_impact *c = &log->rows[i];
        events[i] = (struct tps_render_event){c->time_s, c->r, c->theta_rad,
                                              c->velocity_mps, c->force_n, c->contact_ms};
    }
    char partial[4200];
    partial_audio_name(opt->audio, partial, sizeof partial);
    track_output(partial, opt->audio);
    struct tps_error err;
    int status = tps_render_file(partial, events, log->count, &options, &err);
    free(events);
    if (status != 0) {
        char text[512];
        fprintf(stderr, "timpanistd render: %s\n", tps_error_format(&err, text, sizeof text));
        return 1;
    }
    return 0;
}

/* The trajectory: both hands' tips, sample by sample. */
static int write_trajectory(const struct hand_run runs[TP_HAND_COUNT], const char *path)
{
    char partial[4200];
    FILE *file = open_partial(path, partial, sizeof partial);
    if (!file)
        return 1;
    fputs(trajectory_header, file);
    const struct hand_run *left = &runs[TP_LEFT], *right = &runs[TP_RIGHT];
    long rows = left->tip_count < right->tip_count ? left->tip_count : right->tip_count;
    for (long i = 0; i < rows; i++)
        write_tips_row(file, right->tips[i][0], left->tips[i] + 1, right->tips[i] + 1);
    return finish_partial(file, path);
}

/* The motion: both hands' angles, frame by frame. */
static int write_physics_motion(const struct render_options *opt,
                                const struct tp_gesture_db *db, const struct tp_score *score,
                                const struct hand_run runs[TP_HAND_COUNT])
{
    const struct hand_run *left = &runs[TP_LEFT], *right = &runs[TP_RIGHT];
    struct motion_take take;
    take.frame_count = (int)(left->frame_count < right->frame_count ? left->frame_count
                                                                    : right->frame_count);
    take.frame_time_s = right->motion_stride * tp_simulation_step_s(right->sim);
    take.angles_rad = malloc((take.frame_count + 1) * sizeof *take.angles_rad);
    if (!take.angles_rad) {
        fprintf(stderr, "timpanistd render: out of memory for --motion\n");
        return 1;
    }
    for (int f = 0; f < take.frame_count; f++)
        for (int h = 0; h < TP_HAND_COUNT; h++)
            memcpy(take.angles_rad[f][h], runs[h].angles_rad[f], sizeof take.angles_rad[f][h]);
    int performer;
    enum tp_grip grip;
    score_player(score, &performer, &grip);
    int status = write_motion(opt, db, performer, grip, &take);
    free(take.angles_rad);
    return status;
}

/* Both hands' contacts in one log, in time order. Returns 0 or -1. */
static int merge_contacts(const struct hand_run runs[TP_HAND_COUNT], struct contact_log *out)
{
    memset(out, 0, sizeof *out);
    out->count = runs[TP_LEFT].contacts.count + runs[TP_RIGHT].contacts.count;
    out->rows = malloc((out->count + 1) * sizeof *out->rows);
    if (!out->rows)
        return -1;
    int n = 0;
    for (int h = 0; h < TP_HAND_COUNT; h++)
        for (int i = 0; i < runs[h].contacts.count; i++)
            out->rows[n++] = runs[h].contacts.rows[i];
    qsort(out->rows, out->count, sizeof *out->rows, by_onset);
    return 0;
}

/* Writes the files asked for from the finished runs. */
static int write_physics_outputs(const struct render_options *opt,
                                 const struct tp_gesture_db *db, const struct tp_score *score,
                                 const struct hand_run runs[TP_HAND_COUNT])
{
    struct contact_log contacts;
    if (merge_contacts(runs, &contacts) != 0) {
        fprintf(stderr, "timpanistd render: out of memory for the contacts\n");
        return 1;
    }
    int status = 0;
    if (opt->trajectory)
        status |= write_trajectory(runs, opt->trajectory);
    if (opt->events)
        status |= write_events(&contacts, opt->events);
    if (opt->motion)
        status |= write_physics_motion(opt, db, score, runs);
    if (opt->audio)
        status |= write_audio(opt, &contacts);
    free(contacts.rows);
    return status ? 1 : 0;
}

/* Sets a run up to record what the options ask for until end_s. */
static void prepare_run(struct hand_run *run, const struct render_options *opt, double end_s)
{
    run->end_s = end_s;
    run->trajectory_stride = opt->trajectory ? sample_stride(run->sim, TRAJECTORY_RATE_HZ) : 0;
    run->motion_stride = opt->motion ? sample_stride(run->sim, MOTION_RATE_HZ) : 0;
    run->contacts.open[TP_LEFT] = run->contacts.open[TP_RIGHT] = -1;
}

static void free_run(struct hand_run *run)
{
    free(run->tips);
    free(run->angles_rad);
    free(run->contacts.rows);
    tp_simulation_free(run->sim);
}

/* The score played by two simulations, one per hand, at the same time; the
 * files merge them (the same files as one simulation of both hands would
 * give but for the substeps, which each hand then takes near the head on
 * its own). */
static int render_physics(const struct render_options *opt, const struct tp_gesture_db *db,
                          const struct tp_score *score)
{
    struct hand_run runs[TP_HAND_COUNT];
    memset(runs, 0, sizeof runs);
    int status = 0;
    double end_s = score->end_s;
    for (int h = 0; h < TP_HAND_COUNT && status == 0; h++) {
        runs[h].hand = (enum tp_hand)h;
        runs[h].sim = start_simulation(opt, db, score, (enum tp_hand)h, &status);
        if (runs[h].sim)
            end_s = fmax(end_s, tp_simulation_score_end_s(runs[h].sim));
    }
    if (status == 0) {
        for (int h = 0; h < TP_HAND_COUNT; h++)
            prepare_run(&runs[h], opt, end_s + TAIL_S);
        simulate_both_hands(runs);
        for (int h = 0; h < TP_HAND_COUNT; h++)
            if (runs[h].failed) {
                fprintf(stderr, "timpanistd render: %s\n", runs[h].message);
                status = 1;
            }
    }
    if (status == 0)
        status = write_physics_outputs(opt, db, score, runs);
    for (int h = 0; h < TP_HAND_COUNT; h++)
        free_run(&runs[h]);
    return status;
}

/* ---- the kinematic plan -------------------------------------------------- */

static int render_kinematic(const struct render_options *opt, const struct tp_gesture_db *db,
                            const struct tp_score *score)
{
    if (opt->events || opt->audio) {
        fprintf(stderr, "timpanistd render: --kinematic renders the plan alone, which has "
                        "no contacts: --events and --audio need the physics (drop "
                        "--kinematic)\n");
        return 2;
    }
    int performer;
    enum tp_grip grip;
    score_player(score, &performer, &grip);
    struct tp_simulation_config defaults; /* the drum the physics would play */
    tp_simulation_config_default(&defaults, db);
    struct tp_planner *planner = tp_planner_new(db, performer, grip, defaults.head_radius_m);
    if (!planner) {
        fprintf(stderr, "timpanistd render: cannot plan for performer %d\n", performer);
        return 1;
    }
    struct tp_error err;
    int status = 0;
    if (tp_planner_add_score(planner, score, NULL, &err) != 0) {
        snprintf(err.file, sizeof err.file, "%s", opt->score);
        print_error(&err);
        status = 2;
    }
    double end_s = fmax(score->end_s, tp_planner_end_s(planner)) + TAIL_S;
    if (status == 0 && opt->trajectory)
        status = write_plan_trajectory(planner, end_s, opt->trajectory);
    if (status == 0 && opt->motion)
        status = write_plan_motion(opt, db, performer, planner, end_s);
    tp_planner_free(planner);
    return status;
}

int tp_render_command(int argc, char **argv, struct tp_cli *cli)
{
    struct render_options opt;
    int done;
    int status = parse_options(argc, argv, cli, &opt, &done);
    if (done)
        return status;
    struct tp_gesture_db db;
    struct tp_score score;
    status = load_inputs(&opt, &db, &score);
    if (status != 0)
        return status;
    catch_stop_signals();
    if (opt.kinematic) {
        status = render_kinematic(&opt, &db, &score);
    } else {
        status = render_physics(&opt, &db, &score);
    }
    status = commit_outputs(status);
    tp_score_free(&score);
    tp_gesture_db_free(&db);
    return status;
}
