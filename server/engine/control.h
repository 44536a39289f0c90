/* control.h — the servos that make the body follow the planner (the paper's
 * section 3.1, equation 3: each joint a damped spring towards its target).
 *
 * In: an arm's simulated state (body.h), the planner's target angles and
 * desired velocities for the next step, the target acceleration, the gains.
 * Out: one generalized torque per joint degree of freedom.
 *
 * The paper's law in its restoring form, with the desired velocity in the
 * damping term, tau = ks (T - S) + kd (T' - S'), is evaluated at the next
 * step's state (stable PD, Tan, Liu & Turk, IEEE CG&A 31(4), 2011) and
 * completed by a feed-forward of gravity and of the target's acceleration
 * times the joint's effective inertia. The gains are not tuned by hand (the
 * paper's admitted limitation): ks = I w^2, kd = 2 I w, critically damped,
 * from each axis's effective inertia I and a natural frequency w per joint
 * class (estimates: server/doc/sources.md, "Control").
 */
#ifndef TP_CONTROL_H
#define TP_CONTROL_H

#include "body.h"
#include "planner.h"
#include "skeleton.h"

#ifdef __cplusplus
extern "C" {
#endif

struct tp_arm_gains {
    double ks[TP_ARM_DOF];           /* N m / rad */
    double kd[TP_ARM_DOF];           /* N m s / rad */
    double inertia_kgm2[TP_ARM_DOF]; /* the inertia the gains were computed from */
    int hand_tuned[TP_ARM_DOF];      /* 1: driven by the paper's explicit law alone */
    /* The joint's range of motion, rad, in the hand's own angles (the left
     * arm's mirrored), and the stiff spring that holds it back past an end
     * (the joint capsule and ligaments): ks and kd 0 for none. */
    double range_min_rad[TP_ARM_DOF], range_max_rad[TP_ARM_DOF];
    double range_ks[TP_ARM_DOF], range_kd[TP_ARM_DOF];
};

/* The natural frequency chosen for a degree of freedom, rad/s: shoulder 25,
 * elbow 32, forearm roll 40, wrist 50 (estimated ranges: shoulder 15-25,
 * elbow 25-40, wrist 40-60); the grip's fulcrum axis (Y for the German grip,
 * Z for the French) soft at 30, its other axis stiff at 60. */
double tp_control_natural_frequency(enum tp_arm_dof dof, enum tp_grip grip);

/* The grip's fulcrum axis while a roll's stroke rebounds and lifts (from
 * the contact to the top of the lift), rad/s: the fingers let the stick
 * rebound off the head instead of holding it onto it, and hold it firmly
 * again, at tp_control_natural_frequency's 30, through the next preparation
 * and downstroke (estimate. Rolls of both grips, the three performers, the
 * standard four drums, pp to ff at 6, 9 and 12 strokes/s, 360 in all: held
 * firmly throughout, 40 of them met the head again within 30 ms, 836
 * strokes in all, the German grip's pp and p rolls at 12 strokes/s after
 * nearly every stroke and up to 80 ms off time; loosened to 20 rad/s for
 * the whole roll, 9 did (35 strokes), the loud ones softer and French rolls
 * at 12 strokes/s 8 ms late; loosened only in the rebound and lift, none
 * did, within 5 ms of time; at 15 rad/s the German ff rolls fell apart). */
#define TP_CONTROL_ROLL_FULCRUM_RPS 20.0

/* The fulcrum axis of gains (tp_control_auto_gains') loosened to
 * TP_CONTROL_ROLL_FULCRUM_RPS, for a roll's stroke in its rebound and
 * lift; an axis whose gains were set by hand is left as it is. */
void tp_control_roll_grip(struct tp_arm_gains *gains, enum tp_grip grip);

/* Critically damped gains from the effective inertia of each axis in the
 * given state (normally the ready pose), with no range springs. */
void tp_control_auto_gains(const struct tp_arm_state *state, enum tp_grip grip,
                           struct tp_arm_gains *out);

/* The range springs of a hand's joints: the skeleton's joint limits
 * (skeleton.c), held past by a critically damped spring of
 * TP_CONTROL_RANGE_FREQUENCY_FACTOR times the joint's servo frequency (the
 * shoulder's three DOFs, servoed on the torso's axes, have none). */
#define TP_CONTROL_RANGE_FREQUENCY_FACTOR 20.0
void tp_control_set_ranges(struct tp_arm_gains *gains, const struct tp_skeleton *sk,
                           enum tp_hand hand, enum tp_grip grip);

/* The targets of one step: the angles and desired velocities due at the end
 * of the step, and the target's angular accelerations. */
struct tp_arm_target_step {
    double angle_rad[TP_ARM_DOF];
    double velocity_rps[TP_ARM_DOF];
    double acceleration_rps2[TP_ARM_DOF];
};

/* One step's torques; step_s is the physics step. An axis whose gains were
 * set by hand (hand_tuned) is driven as in the paper, by the explicit law
 * tau = ks (T - S) + kd (T' - S') with no feed-forward: a bad choice then
 * shows, as in the paper's Figure 6. An automatic axis past an end of its
 * range is held back by its range spring. */
void tp_control_torques(const struct tp_arm_gains *gains, const struct tp_arm_state *state,
                        const struct tp_arm_target_step *target, double step_s,
                        double torque_nm[TP_ARM_DOF]);

/* The torso's turn: its servo's natural frequency, rad/s (an estimate,
 * below the shoulder's 20: the trunk carries both arms), and its critically
 * damped gains from the inertia it carries. */
#define TP_CONTROL_TORSO_FREQUENCY_RPS 15.0
struct tp_torso_gains {
    double ks, kd, inertia_kgm2;
};
void tp_control_torso_gains(const struct tp_torso_state *state, struct tp_torso_gains *out);

/* The hinge torque of one step, N m, by the same stable PD as the arms'
 * (one axis: (I + h kd) a = ks (T - q - h q') + kd (T' - q') + I T''). */
double tp_control_torso_torque(const struct tp_torso_gains *gains,
                               const struct tp_torso_state *state,
                               const struct tp_torso_target *target, double step_s);

#ifdef __cplusplus
}
#endif

#endif
