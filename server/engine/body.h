/* body.h — the player's two arms and mallets as ODE rigid bodies (the paper's
 * section 3.1: the virtual character's biomechanical model, "rigid bodies
 * linked by joints", initialised from the performer's anthropometry).
 *
 * In: a skeleton (skeleton.h: de Leva masses, lengths, radii of gyration
 * scaled to the performer) and the joint angles to start from. Out: the
 * joint state of each arm in the conventions of skeleton.h (angles, rates,
 * axes' effective inertia, gravity load) and the mallet tips; in: the
 * generalized joint torques of the controller, applied through the ODE
 * joints.
 *
 * A torso (de Leva's trunk) on a vertical hinge to the world at the player's
 * axis, between the shoulders: it turns the arms towards a drum. The arms'
 * state and torques are in the torso's frame (the world's when it faces
 * front, yaw 0). Per arm: upper arm, forearm, hand, stick.
 *   shoulder   ball joint on the torso, driven through an AMotor (user mode,
 *              the torso's axes); read as skeleton.h's Y, Z, X Euler angles
 *   elbow      universal: flexion about the upper arm's Y, forearm roll about
 *              the forearm's long X axis
 *   wrist      universal: flexion about the forearm's Y, deviation about the
 *              hand's Z
 *   grip       universal between hand and stick: Y on the hand, Z on the
 *              stick (the compliance is the controller's)
 * The ODE handles stay inside body.c and drum.c; the world and the sticks are
 * handed to drum.c through the two accessors at the end.
 */
#ifndef TP_BODY_H
#define TP_BODY_H

#include <ode/ode.h>

#include "skeleton.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The state of one arm, in skeleton.h's conventions (left arm mirrored).
 * The shoulder's angles are its Y, Z, X Euler angles, but its velocities,
 * inertias, forces and torques are on the torso's z, y and x axes (in the
 * slots TP_SHOULDER_Z, _Y, _X): the upper arm's angular velocity, with no
 * singularity where the Euler axes line up (the arm straight out to the
 * side). */
struct tp_arm_state {
    double angle_rad[TP_ARM_DOF];
    double velocity_rps[TP_ARM_DOF];
    double inertia_kgm2[TP_ARM_DOF];            /* of the distal chain about each axis */
    double mass_matrix[TP_ARM_DOF][TP_ARM_DOF]; /* joint-space inertia, kg m^2 */
    double gravity_nm[TP_ARM_DOF];              /* generalized force of gravity on each axis */
    double velocity_nm[TP_ARM_DOF]; /* Coriolis, centrifugal, gyroscopic: c(q, q') in
                                        M q'' + c = tau + G */
    double axis[TP_ARM_DOF][3];     /* each axis in world, in the right arm's space
                                        (the left arm's mirrored): for tp_body_apply */
};

/* The torso's turn on its hinge: its yaw (rad, about the world's +z, 0
 * facing the drums' front), rate, and the inertia it carries about that
 * axis (its own and that of the enabled arms, kg m^2). */
struct tp_torso_state {
    double yaw_rad, rate_rps, inertia_kgm2;
};

struct tp_body;

/* Creates the world (gravity on) and both arms in the pose q[hand] (rad),
 * at rest. Returns NULL when out of memory. */
struct tp_body *tp_body_new(const struct tp_skeleton *sk, const double (*q)[TP_ARM_DOF]);

/* A world with one free mallet (no arm), held by nothing: the stick's body
 * with its tip at tip_m, the shaft along the skeleton's stick direction
 * (horizontal for the German grip), at rest. For tests of contact and fall. */
struct tp_body *tp_body_new_free_mallet(const struct tp_skeleton *sk, const double tip_m[3]);

void tp_body_free(struct tp_body *body);

/* Makes ODE usable on the calling thread (its thread-local data) when that
 * is not the thread that created the body; bodies of separate worlds can
 * then be stepped on separate threads at once. Returns 0, or -1 when out of
 * memory. */
int tp_body_prepare_thread(void);

/* Moves both arms to the pose q[hand] at rest (velocities zero). */
void tp_body_reset(struct tp_body *body, const double (*q)[TP_ARM_DOF]);

/* Takes one arm out of the world's stepping (its bodies disabled: dWorldStep
 * then skips its island, and it stays in the pose it had, at rest) or puts
 * it back. The arms are separate islands, so the other arm's motion does not
 * depend on it. */
void tp_body_set_arm_enabled(struct tp_body *body, enum tp_hand hand, int enabled);

/* Reads the joint state of one arm. */
void tp_body_read(const struct tp_body *body, enum tp_hand hand, struct tp_arm_state *out);

/* The joint angles of one arm alone (as in tp_body_read, without the rest
 * of the state), rad. */
void tp_body_read_angles(const struct tp_body *body, enum tp_hand hand,
                         double angle_rad[TP_ARM_DOF]);

/* Adds generalized torques (N m, one per degree of freedom, in the sign of
 * the arm's own angles) for the next step; state is the arm's state read by
 * tp_body_read since the last step. */
void tp_body_apply(struct tp_body *body, enum tp_hand hand, const struct tp_arm_state *state,
                   const double torque_nm[TP_ARM_DOF]);

/* Reads the torso's turn. */
void tp_body_read_torso(const struct tp_body *body, struct tp_torso_state *out);

/* Frees the torso's turn, or locks it facing front (as it is made: a body
 * whose drums all stand in front has nothing to turn to, and the arms then
 * swing from a still torso, as from the world). */
void tp_body_set_torso_free(struct tp_body *body, int free);

/* The torso's planned angular acceleration (rad/s^2, about +z) for the
 * arms' next read: their velocity forces include the turning frame's. */
void tp_body_set_torso_acceleration(struct tp_body *body, double acceleration_rps2);

/* The frame a hand's shoulder is read and driven in, turned from the
 * torso's by yaw_rad about the vertical through the shoulder (right arm's
 * convention for either hand), turning at rate_rps and accelerating at
 * acceleration_rps2: the arm's swing of a stroke (planner.h, swing_rad).
 * tp_body_read and tp_body_apply then give and take the hand's angles and
 * torques in that frame, so that a stroke swung about the shoulder meets the
 * same inertias, and the same servo gains, as the stroke itself (gravity is
 * the same about any vertical axis). 0 (as made): the torso's frame. */
void tp_body_set_swing(struct tp_body *body, enum tp_hand hand, double yaw_rad, double rate_rps,
                       double acceleration_rps2);

/* Adds a torque (N m, about +z) on the torso's hinge for the next step. */
void tp_body_apply_torso(struct tp_body *body, double torque_nm);

/* Advances the world by step_s with dWorldStep (torques are then cleared). */
void tp_body_step(struct tp_body *body, double step_s);

/* The mallet tip (centre of the felt ball) and its velocity, world frame. */
void tp_body_tip(const struct tp_body *body, enum tp_hand hand, double tip_m[3],
                 double velocity_mps[3]);

/* The world poses of the segments (skeleton.h's tp_arm_pose). */
void tp_body_pose(const struct tp_body *body, enum tp_hand hand, struct tp_arm_pose *pose);

/* The fastest linear (m/s) and angular (rad/s) speed of any body, or
 * INFINITY when a state is not finite. */
void tp_body_max_speed(const struct tp_body *body, double *linear_mps, double *angular_rps);

/* The ODE world and a hand's stick body, for the drum's contacts. With a free
 * mallet both hands name the same body. */
dWorldID tp_body_world(const struct tp_body *body);
dBodyID tp_body_stick(const struct tp_body *body, enum tp_hand hand);

#ifdef __cplusplus
}
#endif

#endif
