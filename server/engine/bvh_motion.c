/* bvh_motion.c — see bvh_motion.h. */
#include "bvh_motion.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bvh.h"

/* The writer's decimals: offsets, positions, rotations (degrees). */
static const struct tp_bvh_precision motion_precision = {5, 4, 3};

/* The frame-row index of every DOF of both arms: each DOF is its joint's
 * rotation channel about its axis (skeleton.h's joints, as named in the
 * database's hierarchy, data/tools/gen-gestures.c); -1 with err when the
 * hierarchy lacks one. */
static int map_channels(const struct tp_bvh *bvh, const char *file,
                        int column[TP_HAND_COUNT][TP_ARM_DOF], struct tp_error *err)
{
    static const char *const side[TP_HAND_COUNT] = {"Left", "Right"};
    for (int h = 0; h < TP_HAND_COUNT; h++)
        for (int j = 0; j < TP_ARM_JOINT_COUNT; j++) {
            const struct tp_arm_joint_info *info = tp_arm_joint_info((enum tp_arm_joint)j);
            char name[64];
            snprintf(name, sizeof name, "%s%s", side[h], info->name);
            int joint = tp_bvh_find_joint(bvh, name);
            for (int i = info->first_dof; i < info->first_dof + info->dof_count; i++) {
                enum tp_bvh_channel wanted = (enum tp_bvh_channel)(
                    TP_BVH_XROTATION + tp_arm_dof_axis((enum tp_arm_dof)i));
                int channel =
                    joint < 0 ? -1 : tp_bvh_joint_channel(&bvh->joints[joint], wanted);
                if (channel < 0)
                    return tp_error_set(err, file, 0, 0,
                                        "expected joint %s with a %s channel for the motion",
                                        name, tp_bvh_channel_name(wanted));
                column[h][i] = bvh->joints[joint].first_channel + channel;
            }
        }
    return 0;
}

/* The unit of this performer and grip whose hierarchy the motion takes, read
 * with its frames (the first gives the root's pose). */
static int read_hierarchy(const char *gestures_dir, const struct tp_gesture_db *db,
                          int performer, enum tp_grip grip, struct tp_bvh *bvh,
                          struct tp_error *err)
{
    const struct tp_gesture_unit *unit = NULL;
    for (int i = 0; i < db->unit_count && !unit; i++)
        if (db->units[i].performer == performer && db->units[i].grip == grip)
            unit = &db->units[i];
    if (!unit)
        return tp_error_set(err, gestures_dir, 0, 0,
                            "no unit of performer %d with the %s grip to take the BVH "
                            "hierarchy from",
                            performer, tp_grip_name(grip));
    char path[4400];
    snprintf(path, sizeof path, "%s/%s", gestures_dir, unit->file);
    if (tp_bvh_read(path, bvh, err) != 0)
        return -1;
    if (bvh->frame_count >= 1)
        return 0;
    tp_bvh_free(bvh);
    return tp_error_set(err, path, 0, 0, "no frame to take the root's pose from");
}

/* The root's channel, or -1 when it has none. */
static int root_column(const struct tp_bvh *bvh, enum tp_bvh_channel wanted)
{
    int channel = bvh->joint_count > 0 ? tp_bvh_joint_channel(&bvh->joints[0], wanted) : -1;
    return channel < 0 ? -1 : bvh->joints[0].first_channel + channel;
}

/* The root turned by yaw_rad about the take's axis, from its first frame's
 * pose: its position about the axis, its Z rotation (the first of its
 * rotation channels, so a turn about the world's vertical). */
static void turn_root(const struct tp_bvh *bvh, const struct tp_motion_take *take,
                      double yaw_rad, double *row)
{
    int x = root_column(bvh, TP_BVH_XPOSITION), y = root_column(bvh, TP_BVH_YPOSITION);
    int z_turn = root_column(bvh, TP_BVH_ZROTATION);
    if (x < 0 || y < 0 || z_turn < 0)
        return;
    /* the root stands at its offset plus its position channels */
    const double *offset = bvh->joints[0].offset;
    double root_m[2] = {offset[0] + bvh->frames[x], offset[1] + bvh->frames[y]};
    tp_turn_about_axis(take->turn_axis_m, yaw_rad, root_m);
    row[x] = root_m[0] - offset[0];
    row[y] = root_m[1] - offset[1];
    row[z_turn] = bvh->frames[z_turn] + yaw_rad * (180.0 / M_PI);
}

/* Writes every frame: the root's channels as in the unit's first frame (the
 * torso's turn added), the arms' as recorded, in degrees. */
static int write_frames(FILE *file, const struct tp_bvh *bvh,
                        const int column[TP_HAND_COUNT][TP_ARM_DOF],
                        const struct tp_motion_take *take)
{
    double *row = malloc(((size_t)bvh->channel_count + 1) * sizeof *row);
    if (!row)
        return -1;
    memcpy(row, bvh->frames, (size_t)bvh->channel_count * sizeof *row);
    int status = 0;
    for (int f = 0; f < take->frame_count && status == 0; f++) {
        if (take->torso_yaw_rad)
            turn_root(bvh, take, take->torso_yaw_rad[f], row);
        for (int h = 0; h < TP_HAND_COUNT; h++)
            for (int i = 0; i < TP_ARM_DOF; i++)
                row[column[h][i]] = take->angles_rad[f][h][i] * (180.0 / M_PI);
        status = tp_bvh_write_frame(file, bvh, &motion_precision, row);
    }
    free(row);
    return status;
}

int tp_bvh_motion_write(const char *path, const char *gestures_dir,
                        const struct tp_gesture_db *db, int performer, enum tp_grip grip,
                        const struct tp_motion_take *take, struct tp_error *err)
{
    if (take->frame_count > TP_BVH_MAX_FRAMES)
        return tp_error_set(err, path, 0, 0,
                            "%d motion frames: more than a BVH file holds (%d)",
                            take->frame_count, TP_BVH_MAX_FRAMES);
    struct tp_bvh bvh;
    if (read_hierarchy(gestures_dir, db, performer, grip, &bvh, err) != 0)
        return -1;
    int column[TP_HAND_COUNT][TP_ARM_DOF];
    int status = map_channels(&bvh, path, column, err);
    FILE *file = status == 0 ? fopen(path, "w") : NULL;
    if (status == 0 && !file)
        status = tp_error_set(err, path, 0, 0, "cannot write");
    if (file) {
        tp_bvh_write_header(file, &bvh, &motion_precision, take->frame_count,
                            take->frame_time_s);
        int failed = write_frames(file, &bvh, column, take) != 0;
        failed |= ferror(file) != 0;
        failed |= fclose(file) != 0;
        if (failed)
            status =
                tp_error_set(err, path, 0, 0, "cannot write (disk full, or out of memory)");
    }
    tp_bvh_free(&bvh);
    return status;
}
