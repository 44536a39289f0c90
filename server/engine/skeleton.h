/* skeleton.h — the player's kinematic model: segment lengths and masses from
 * anthropometry, the joints of each arm, forward and inverse kinematics.
 *
 * One model shared by the gesture-database generator (data/tools), the BVH
 * files, the planner and the physics body, so that a joint angle means the
 * same thing everywhere (the paper's Figure 3: biomechanical properties B
 * initialised from the performer's data).
 *
 * World frame (metres): origin at the centre of the drum head, z up (height
 * above the head's plane), +x towards the player, +y to the player's right.
 * The player stands at +x facing -x.
 *
 * Rest pose (all joint angles 0): every segment of the arm points forward
 * (-x), palm down, stick continuing the hand, bent inwards by the grip's
 * angle. Each segment's local frame is parallel to the world frame at rest.
 *
 * Joints of one arm, in chain order, each a rotation about an axis of the
 * parent-rotated local frame (the same axes as the BVH channels), composed in
 * the order listed (R = R1 R2 R3):
 *   shoulder  Y, Z, X   (ball joint: elevation in the sagittal plane, -90 deg
 *                        with the arm hanging; swing across the body (+) or
 *                        out to the side (-); humeral rotation, inwards +)
 *   elbow     Y         (flexion; positive raises the forearm)
 *   forearm   X         (pronation (+) / supination (-) about the forearm's
 *                        long axis: -90 deg is thumbs up, 0 palm down)
 *   wrist     Y, Z      (extension (+) / flexion (-), radial (+) / ulnar (-)
 *                        deviation)
 *   grip      Y, Z      (the stick in the hand: the fulcrum turns about Y for
 *                        the German grip, about Z for the French grip)
 * The shoulder's Y-Z-X angles are singular only with the upper arm pointing
 * straight out to the side (Z = +-90 deg), which no stroke comes near: the
 * arm hanging, raised forward or swung back is regular, so that angles stay
 * continuous wherever an arm plays (and a BVH viewer shows no flip).
 * The left arm is the mirror image of the right in the plane y = 0: its
 * angles about X and Z have the opposite sign (tp_arm_mirror).
 */
#ifndef TP_SKELETON_H
#define TP_SKELETON_H

#include "typology.h"

#ifdef __cplusplus
extern "C" {
#endif

enum tp_arm_dof {
    TP_SHOULDER_Y = 0,
    TP_SHOULDER_Z,
    TP_SHOULDER_X,
    TP_ELBOW_FLEX,
    TP_FOREARM_ROLL,
    TP_WRIST_FLEX,
    TP_WRIST_DEV,
    TP_GRIP_Y,
    TP_GRIP_Z,
    TP_ARM_DOF
};

/* The four moving segments of an arm, proximal to distal. */
enum tp_segment { TP_UPPER_ARM = 0, TP_FOREARM, TP_HAND, TP_STICK, TP_SEGMENT_COUNT };

/* Names of the joint axes ("shoulder_y", ..., "grip_z") and of the segments
 * ("upper_arm", "forearm", "hand", "stick"). */
const char *tp_arm_dof_name(enum tp_arm_dof dof);
const char *tp_segment_name(enum tp_segment segment);

/* The local axis a degree of freedom turns about: 0 x, 1 y, 2 z. */
int tp_arm_dof_axis(enum tp_arm_dof dof);

/* The segment a degree of freedom turns (with everything distal to it). */
enum tp_segment tp_arm_dof_segment(enum tp_arm_dof dof);

/* The joints of an arm, proximal to distal, as a BVH hierarchy names them
 * (after "Right" or "Left"): each carries the degrees of freedom first_dof
 * .. first_dof + dof_count - 1, as rotation channels in that order. The
 * forearm's roll is a joint of its own, mid-forearm (kinematically the same
 * as at the elbow). */
enum tp_arm_joint {
    TP_JOINT_SHOULDER = 0,
    TP_JOINT_ELBOW,
    TP_JOINT_FOREARM,
    TP_JOINT_WRIST,
    TP_JOINT_STICK,
    TP_ARM_JOINT_COUNT
};

struct tp_arm_joint_info {
    const char *name; /* "Shoulder", "Elbow", "Forearm", "Wrist", "Stick" */
    int first_dof, dof_count;
};

const struct tp_arm_joint_info *tp_arm_joint_info(enum tp_arm_joint joint);

/* Radius of the felt ball of the mallet, m (felt head 2.5-4.5 cm, estimate). */
#define TP_MALLET_RADIUS_M 0.017
/* Mass of one mallet, kg (40-60 g estimate). */
#define TP_MALLET_MASS_KG 0.05
/* Length of the mallet shaft, m (30-35 cm, estimate). */
#define TP_STICK_LENGTH_M 0.34

struct tp_segment_geometry {
    double length_m; /* proximal joint to distal joint (stick: fulcrum to tip) */
    double mass_kg;
    double com_m;         /* centre of mass from the proximal joint along the axis */
    double gyration_m[3]; /* radii of gyration about local x (long), y, z */
};

struct tp_skeleton {
    double height_m, mass_kg;
    enum tp_grip grip;
    double torso_m[3];           /* the torso's root (sternum) in world */
    double shoulder_m[2][3];     /* shoulder joint centres in world, by tp_hand */
    double spine_m[2];           /* the torso's vertical turning axis, x and y in world */
    double trunk_mass_kg;        /* de Leva's trunk (cervicale to mid-hip) */
    double trunk_inertia_z_kgm2; /* about its long (vertical) axis */
    struct tp_segment_geometry segment[TP_SEGMENT_COUNT];
    double stick_dir[3];        /* the stick's direction in the hand frame (right arm) */
    double stick_back_m;        /* shaft behind the fulcrum (butt end), m */
    double dof_min[TP_ARM_DOF]; /* joint limits, rad */
    double dof_max[TP_ARM_DOF];
};

/* Builds the skeleton of a performer of the given height (m) and mass (kg)
 * from de Leva (1996) segment tables scaled by height (lengths) and mass
 * (masses), for the given grip (which sets the stick's angle in the hand). */
void tp_skeleton_build(struct tp_skeleton *sk, double height_m, double mass_kg,
                       enum tp_grip grip);

/* World pose of one arm. */
struct tp_arm_pose {
    double shoulder_m[3], elbow_m[3], wrist_m[3], fulcrum_m[3], tip_m[3];
    /* world rotation (row-major 3x3, local-to-world) of each segment */
    double rotation[TP_SEGMENT_COUNT][9];
};

/* Forward kinematics: joint angles (rad) of one arm to its world pose. The
 * tip is the centre of the mallet's felt ball. */
void tp_arm_fk(const struct tp_skeleton *sk, enum tp_hand hand, const double q[TP_ARM_DOF],
               struct tp_arm_pose *pose);

/* Mirrors right-arm angles into left-arm angles (and back): negates the
 * rotations about X and Z. in and out may be the same array. */
void tp_arm_mirror(const double in[TP_ARM_DOF], double out[TP_ARM_DOF]);

/* Turns the point p_m (x, y in the world, m) by yaw_rad about the vertical
 * axis through axis_m (x, y): where a point of the torso's frame stands when
 * the torso has turned by yaw_rad about the spine. */
void tp_turn_about_axis(const double axis_m[2], double yaw_rad, double p_m[2]);

/* The angles of an arm (right arm's convention) turned as a whole by yaw_rad
 * about the vertical axis through its shoulder (+ turns the hand from the
 * front towards the left, as tp_turn_about_axis): the shoulder's three
 * angles re-composed, the other joints as they are; every point of the arm
 * keeps its height. in and out may be the same array. */
void tp_arm_swing(const double in[TP_ARM_DOF], double yaw_rad, double out[TP_ARM_DOF]);

/* Angles q and their rates dq (rad/s) of a moving arm swung in place by
 * yaw_rad, itself turning at yaw_rps: the swung angles and their rates. */
void tp_arm_swing_rates(double q[TP_ARM_DOF], double dq[TP_ARM_DOF], double yaw_rad,
                        double yaw_rps);

/* Inverse kinematics on the mallet tip: moves q (in/out, rad) so that the tip
 * reaches target_m, by weighted damped least squares. mobility[i] >= 0 says
 * how freely joint i moves (0: held); rest[i] is the posture the solution is
 * drawn to (the player's style), with strength rest_pull >= 0. Joint limits
 * are respected. Returns the remaining tip error, m. */
double tp_arm_ik_tip(const struct tp_skeleton *sk, enum tp_hand hand, const double target_m[3],
                     const double mobility[TP_ARM_DOF], const double rest[TP_ARM_DOF],
                     double rest_pull, double q[TP_ARM_DOF], int iterations);

/* 3x3 row-major rotation helpers used by the kinematic model and the body
 * (inline: the body uses them in the physics step). */
void tp_rot_axis(int axis, double angle_rad, double out[9]); /* axis 0 x, 1 y, 2 z */

/* The angles (rad) of r = R_axis[0](a0) R_axis[1](a1) R_axis[2](a2) for three
 * different axes (0 x, 1 y, 2 z): the middle one in [-pi/2, pi/2], the
 * others in (-pi, pi]. */
void tp_rot_euler(const double r[9], const int axis[3], double angle_rad[3]);

/* out = a b; out may alias a or b. */
static inline void tp_rot_mul(const double a[9], const double b[9], double out[9])
{
    double r[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[i * 3 + j] = a[i * 3] * b[j] + a[i * 3 + 1] * b[3 + j] + a[i * 3 + 2] * b[6 + j];
    for (int k = 0; k < 9; k++)
        out[k] = r[k];
}

/* out = r v; out may alias v. */
static inline void tp_rot_apply(const double r[9], const double v[3], double out[3])
{
    double x = r[0] * v[0] + r[1] * v[1] + r[2] * v[2];
    double y = r[3] * v[0] + r[4] * v[1] + r[5] * v[2];
    double z = r[6] * v[0] + r[7] * v[1] + r[8] * v[2];
    out[0] = x;
    out[1] = y;
    out[2] = z;
}

#ifdef __cplusplus
}
#endif

#endif
