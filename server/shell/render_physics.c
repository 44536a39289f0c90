/* render_physics.c — the score played with the physics. Each hand is
 * simulated apart, in a simulation of its own hand on a thread of its own,
 * and the results merged: contacts by onset, tips and angles step by step.
 * The runs share nothing, so the files do not depend on the threads' timing.
 * On a still torso (every score on one drum, or on the drum in front) the two
 * arms are separate ODE islands, and the files are those one simulation of
 * both hands would give but for the substeps, which each hand then takes
 * near the head on its own. When the torso turns, each hand's simulation
 * turns it by the one plan made from both hands' strokes; the other arm's
 * pull on the torso is left out, for its servo to reject (the daemon
 * simulates both arms on the one torso).
 */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "render.h"

/* One hand's run and what it records: its tip and its angles every so many
 * steps, its contacts. */
struct hand_run {
    struct tp_simulation *sim;
    enum tp_hand hand;
    double end_s;
    long trajectory_stride, motion_stride; /* steps between samples; 0: none */
    double (*tips)[4];                     /* time s, tip x, y, z m per sample */
    long tip_count, tip_capacity;
    double (*angles_rad)[TP_ARM_DOF]; /* per motion frame */
    double *torso_yaw_rad;            /* per motion frame */
    long frame_count, frame_capacity;
    struct tp_contact_log contacts;
    int failed;
    char message[300]; /* why it failed */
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
        long capacity = run->frame_capacity;
        if (grow((void **)&run->angles_rad, &run->frame_capacity, run->frame_count,
                 sizeof *run->angles_rad) ||
            grow((void **)&run->torso_yaw_rad, &capacity, run->frame_count,
                 sizeof *run->torso_yaw_rad))
            return -1;
        run->torso_yaw_rad[run->frame_count] = tp_simulation_torso_yaw_rad(run->sim);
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
            out_of_memory |= tp_contact_log_add(&run->contacts, &event) != 0;
        }
        out_of_memory |= record_samples(run, step) != 0;
    }
    if (out_of_memory)
        fail_run(run, "out of memory for the recorded motion");
    return NULL;
}

/* Both hands at once: the left on a thread of its own, the right on this
 * one (or after the left when no thread can be started). */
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
static struct tp_simulation *start_simulation(const struct tp_render_options *opt,
                                              const struct tp_gesture_db *db,
                                              const struct tp_score *score, enum tp_hand hand,
                                              int *status)
{
    struct tp_simulation_config config;
    tp_simulation_config_default(&config, db);
    config.hand_mask = 1u << hand;
    config.rate_hz = opt->rate_hz;
    tp_render_score_player(score, &config.performer, &config.grip);
    struct tp_error err;
    struct tp_simulation *sim = tp_simulation_new(&config, &err);
    *status = 1;
    if (!sim) {
        tp_render_print_error(&err);
        return NULL;
    }
    for (int i = 0; i < opt->gain_count; i++) {
        const struct tp_render_gain *g = &opt->gains[i];
        if (tp_simulation_set_gains(sim, g->joint, g->ks, g->kd, &err) != 0) {
            tp_render_print_error(&err);
            *status = 2;
            tp_simulation_free(sim);
            return NULL;
        }
    }
    if (tp_simulation_play_score(sim, score, 0.0, &err) != 0) {
        snprintf(err.file, sizeof err.file, "%s", opt->score);
        tp_render_print_error(&err);
        *status = 2;
        tp_simulation_free(sim);
        return NULL;
    }
    *status = 0;
    return sim;
}

/* The trajectory: both hands' tips, sample by sample. */
static int write_trajectory(const struct hand_run runs[TP_HAND_COUNT], const char *path)
{
    FILE *file = tp_render_open_output(path);
    if (!file)
        return 1;
    tp_render_trajectory_header(file);
    const struct hand_run *left = &runs[TP_LEFT], *right = &runs[TP_RIGHT];
    long rows = left->tip_count < right->tip_count ? left->tip_count : right->tip_count;
    for (long i = 0; i < rows; i++)
        tp_render_trajectory_row(file, right->tips[i][0], left->tips[i] + 1,
                                 right->tips[i] + 1);
    return tp_render_close_output(file, path);
}

/* The motion: both hands' angles, frame by frame. */
static int write_motion(const struct tp_render_options *opt, const struct tp_gesture_db *db,
                        const struct tp_score *score, const struct hand_run runs[TP_HAND_COUNT])
{
    const struct hand_run *left = &runs[TP_LEFT], *right = &runs[TP_RIGHT];
    struct tp_motion_take take;
    take.frame_count =
        (int)(left->frame_count < right->frame_count ? left->frame_count : right->frame_count);
    take.frame_time_s = right->motion_stride * tp_simulation_step_s(right->sim);
    take.angles_rad = malloc((take.frame_count + 1) * sizeof *take.angles_rad);
    if (!take.angles_rad) {
        fprintf(stderr, "timpanistd render: out of memory for --motion\n");
        return 1;
    }
    double *yaw_rad = malloc((take.frame_count + 1) * sizeof *yaw_rad);
    if (!yaw_rad) {
        free(take.angles_rad);
        fprintf(stderr, "timpanistd render: out of memory for --motion\n");
        return 1;
    }
    /* each hand's run turns a torso of its own by the one plan: the BVH's one
     * torso takes the mean */
    for (int f = 0; f < take.frame_count; f++) {
        for (int h = 0; h < TP_HAND_COUNT; h++)
            memcpy(take.angles_rad[f][h], runs[h].angles_rad[f], sizeof take.angles_rad[f][h]);
        yaw_rad[f] = 0.5 * (left->torso_yaw_rad[f] + right->torso_yaw_rad[f]);
    }
    take.torso_yaw_rad = yaw_rad;
    tp_simulation_turn_axis(right->sim, take.turn_axis_m);
    int performer;
    enum tp_grip grip;
    tp_render_score_player(score, &performer, &grip);
    int status = tp_render_write_motion(opt, db, performer, grip, &take);
    free(take.angles_rad);
    free(yaw_rad);
    return status;
}

/* Writes the files asked for from the finished runs. */
static int write_outputs(const struct tp_render_options *opt, const struct tp_gesture_db *db,
                         const struct tp_score *score,
                         const struct hand_run runs[TP_HAND_COUNT])
{
    struct tp_contact_log logs[TP_HAND_COUNT] = {runs[TP_LEFT].contacts,
                                                 runs[TP_RIGHT].contacts};
    struct tp_contact_log contacts;
    if (tp_contact_log_merge(logs, &contacts) != 0) {
        fprintf(stderr, "timpanistd render: out of memory for the contacts\n");
        return 1;
    }
    double *target_n = calloc(score->note_count > 0 ? score->note_count : 1, sizeof *target_n);
    for (int e = 0; target_n && e < score->note_count; e++)
        for (int h = 0; h < TP_HAND_COUNT; h++)
            target_n[e] = fmax(target_n[e], tp_simulation_stroke_target_n(runs[h].sim, e));
    int status = !target_n || tp_render_report_playing(&contacts, score, target_n) < 0;
    free(target_n);
    if (opt->trajectory)
        status |= write_trajectory(runs, opt->trajectory);
    if (opt->events)
        status |= tp_render_write_events(&contacts, opt->events);
    if (opt->motion)
        status |= write_motion(opt, db, score, runs);
    if (opt->audio)
        status |= tp_render_write_audio(opt, &contacts, score);
    free(contacts.rows);
    return status ? 1 : 0;
}

/* Sets a run up to record what the options ask for until end_s. */
static void prepare_run(struct hand_run *run, const struct tp_render_options *opt, double end_s)
{
    run->end_s = end_s;
    run->trajectory_stride =
        opt->trajectory ? sample_stride(run->sim, TP_RENDER_TRAJECTORY_RATE_HZ) : 0;
    run->motion_stride = opt->motion ? sample_stride(run->sim, opt->motion_rate_hz) : 0;
    run->contacts.open[TP_LEFT] = run->contacts.open[TP_RIGHT] = -1;
}

static void free_run(struct hand_run *run)
{
    free(run->tips);
    free(run->angles_rad);
    free(run->torso_yaw_rad);
    free(run->contacts.rows);
    tp_simulation_free(run->sim);
}

int tp_render_physics(const struct tp_render_options *opt, const struct tp_gesture_db *db,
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
            prepare_run(&runs[h], opt, end_s + TP_RENDER_TAIL_S);
        simulate_both_hands(runs);
        for (int h = 0; h < TP_HAND_COUNT; h++)
            if (runs[h].failed) {
                fprintf(stderr, "timpanistd render: %s\n", runs[h].message);
                status = 1;
            }
    }
    if (status == 0)
        status = write_outputs(opt, db, score, runs);
    for (int h = 0; h < TP_HAND_COUNT; h++)
        free_run(&runs[h]);
    return status;
}
