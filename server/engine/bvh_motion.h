/* bvh_motion.h — a simulated or planned motion of both arms written as BVH,
 * in the hierarchy of the gesture database's units (so that any BVH viewer
 * shows the performer as the database does, and the file can be read back
 * with bvh.h).
 *
 * In: the joint angles of both arms per frame (skeleton.h's degrees of
 * freedom, rad), the database, its directory, the performer and the grip.
 * Out: a BVH file whose root keeps the pose of that performer's unit and
 * whose arm channels carry the angles (degrees), or an error.
 */
#ifndef TP_BVH_MOTION_H
#define TP_BVH_MOTION_H

#include "error.h"
#include "gesture_db.h"
#include "skeleton.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Recorded joint angles of both arms, one entry per motion frame. */
struct tp_motion_take {
    double (*angles_rad)[TP_HAND_COUNT][TP_ARM_DOF];
    int frame_count;
    double frame_time_s;
    /* the torso's yaw per frame (rad, about +z), turning the root about the
     * spine's vertical axis at turn_axis_m (x, y); NULL: facing front */
    const double *torso_yaw_rad;
    double turn_axis_m[2];
};

/* Writes take to path in the hierarchy of the first unit of the database
 * (in gestures_dir) by this performer with this grip. Returns 0, or -1 with
 * err (err->file is path, or the unit's file when that cannot be read). */
int tp_bvh_motion_write(const char *path, const char *gestures_dir,
                        const struct tp_gesture_db *db, int performer, enum tp_grip grip,
                        const struct tp_motion_take *take, struct tp_error *err);

#ifdef __cplusplus
}
#endif

#endif
