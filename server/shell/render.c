/* render.c — `timpanistd render`: the offline renderer's command (render.h
 * lists its parts). In: a score file, the gesture database of the data
 * directory, options. Out: the events CSV, the stick-tip trajectory CSV,
 * the motion as BVH, the audio; written all together or not at all
 * (render_output.c), byte-identical for the same inputs. With --kinematic
 * the plan alone is rendered (section 3.2: the planner's targets through
 * forward kinematics, no physics).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "midi_import.h"
#include "render.h"

void tp_render_print_error(const struct tp_error *err)
{
    char text[512];
    fprintf(stderr, "%s\n", tp_error_format(err, text, sizeof text));
}

void tp_render_score_player(const struct tp_score *score, int *performer, enum tp_grip *grip)
{
    *performer = score->note_count > 0 ? score->notes[0].performer : 0;
    *grip = score->note_count > 0 ? score->notes[0].grip : TP_GERMAN;
}

/* Loads the database and the score. Returns 0 or the exit code. */
static int load_inputs(const struct tp_render_options *opt, struct tp_gesture_db *db,
                       struct tp_score *score)
{
    char dir[4200];
    snprintf(dir, sizeof dir, "%s/gestures", opt->data_dir);
    struct tp_error err;
    if (tp_gesture_db_load(dir, db, &err) != 0) {
        tp_render_print_error(&err);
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
    int status = tp_input_load(opt->score, &performers, score, &err);
    free(names);
    if (status != 0) {
        tp_render_print_error(&err);
        tp_gesture_db_free(db);
        return 2;
    }
    /* --humanize keeps each hand's notes apart, so the `auto` hands are
     * chosen (and the score checked) on the onsets as written first. */
    int humanized =
        opt->humanize_ms > 0.0 && tp_score_validate(score, db, opt->score, &err) == 0;
    if (humanized)
        tp_score_humanize(score, opt->humanize_ms * 1e-3, opt->seed);
    if (tp_score_validate(score, db, opt->score, &err) != 0) {
        tp_render_print_error(&err);
        if (humanized)
            fprintf(stderr,
                    "timpanistd render: (with --humanize %g ms, which moves the "
                    "onsets)\n",
                    opt->humanize_ms);
        tp_score_free(score);
        tp_gesture_db_free(db);
        return 2;
    }
    return 0;
}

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
    FILE *file = tp_render_open_output(path);
    if (!file)
        return 1;
    tp_render_trajectory_header(file);
    const struct tp_skeleton *sk = tp_planner_skeleton(planner);
    long rows = (long)ceil(end_s * TP_RENDER_TRAJECTORY_RATE_HZ) + 1;
    for (long i = 0; i < rows; i++) {
        double t_s = (double)i / TP_RENDER_TRAJECTORY_RATE_HZ;
        double q[TP_HAND_COUNT][TP_ARM_DOF];
        plan_angles(planner, t_s, q);
        struct tp_arm_pose left, right;
        tp_arm_fk(sk, TP_LEFT, q[TP_LEFT], &left);
        tp_arm_fk(sk, TP_RIGHT, q[TP_RIGHT], &right);
        struct tp_torso_target torso;
        tp_planner_torso(planner, t_s, &torso);
        tp_turn_about_axis(sk->spine_m, torso.yaw_rad, left.tip_m);
        tp_turn_about_axis(sk->spine_m, torso.yaw_rad, right.tip_m);
        tp_render_trajectory_row(file, t_s, left.tip_m, right.tip_m);
    }
    return tp_render_close_output(file, path);
}

/* The plan's angles at the motion rate from 0 to end_s. */
static int write_plan_motion(const struct tp_render_options *opt,
                             const struct tp_gesture_db *db, int performer,
                             const struct tp_planner *planner, double end_s)
{
    struct tp_motion_take take;
    take.frame_count = (int)ceil(end_s * opt->motion_rate_hz) + 1;
    take.frame_time_s = 1.0 / opt->motion_rate_hz;
    take.angles_rad = malloc(take.frame_count * sizeof *take.angles_rad);
    double *yaw_rad = malloc(take.frame_count * sizeof *yaw_rad);
    if (!take.angles_rad || !yaw_rad) {
        free(take.angles_rad);
        free(yaw_rad);
        fprintf(stderr, "timpanistd render: out of memory for --motion\n");
        return 1;
    }
    const struct tp_skeleton *sk = tp_planner_skeleton(planner);
    for (int f = 0; f < take.frame_count; f++) {
        double t_s = (double)f / opt->motion_rate_hz;
        plan_angles(planner, t_s, take.angles_rad[f]);
        struct tp_torso_target torso;
        tp_planner_torso(planner, t_s, &torso);
        yaw_rad[f] = torso.yaw_rad;
    }
    take.torso_yaw_rad = yaw_rad;
    take.turn_axis_m[0] = sk->spine_m[0];
    take.turn_axis_m[1] = sk->spine_m[1];
    int status = tp_render_write_motion(opt, db, performer, sk->grip, &take);
    free(take.angles_rad);
    free(yaw_rad);
    return status;
}

static int render_kinematic(const struct tp_render_options *opt, const struct tp_gesture_db *db,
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
    tp_render_score_player(score, &performer, &grip);
    struct tp_simulation_config defaults; /* the drum the physics would play */
    tp_simulation_config_default(&defaults, db);
    struct tp_planner *planner = tp_planner_new(db, performer, grip, defaults.head_radius_m);
    if (!planner) {
        fprintf(stderr, "timpanistd render: cannot plan for performer %d\n", performer);
        return 1;
    }
    tp_planner_use_set(planner, &score->set);
    struct tp_error err;
    int status = 0;
    if (tp_planner_add_score(planner, score, NULL, &err) != 0) {
        snprintf(err.file, sizeof err.file, "%s", opt->score);
        tp_render_print_error(&err);
        status = 2;
    }
    double end_s = fmax(score->end_s, tp_planner_end_s(planner)) + TP_RENDER_TAIL_S;
    if (status == 0 && opt->trajectory)
        status = write_plan_trajectory(planner, end_s, opt->trajectory);
    if (status == 0 && opt->motion)
        status = write_plan_motion(opt, db, performer, planner, end_s);
    tp_planner_free(planner);
    return status;
}

int tp_render_command(int argc, char **argv, struct tp_cli *cli)
{
    struct tp_render_options opt;
    int done;
    int status = tp_render_parse_options(argc, argv, cli, &opt, &done);
    if (done)
        return status;
    if ((status = tp_render_check_outputs(&opt)) != 0)
        return status;
    struct tp_gesture_db db;
    struct tp_score score;
    status = load_inputs(&opt, &db, &score);
    if (status != 0)
        return status;
    tp_render_catch_stop_signals();
    if (opt.kinematic)
        status = render_kinematic(&opt, &db, &score);
    else
        status = tp_render_physics(&opt, &db, &score);
    status = tp_render_commit_outputs(status);
    tp_score_free(&score);
    tp_gesture_db_free(&db);
    return status;
}
