/* control.c — automatic servo gains and the stable PD law; see control.h.
 *
 * In: arm state, targets, gains. Out: generalized joint torques. Paper
 * section 3.1, equation 3, with the gains computed instead of hand-tuned.
 *
 * Stable PD (Tan et al. 2011): the spring and damper are evaluated at the
 * predicted next state (q + h q', q' + h q'') instead of the current one:
 *     tau = Ks (T - q - h q') + Kd (T' - q' - h q'') + M T'' + c - G,
 * with q'' the acceleration these torques produce, M q'' + c = tau + G,
 * i.e. (M + h Kd) q'' = Ks (...) + Kd (T' - q') + M T''. M is the arm's
 * joint-space mass matrix (body.h), so the coupling of the axes is accounted
 * for. This stays stable for any gain at the step h,
 * where explicit PD diverges once kd h / I or ks h^2 / I grows (Tan, Liu, Turk 2011).
 * The feed-forward M T'' + c - G (inverse dynamics: c the Coriolis,
 * centrifugal and gyroscopic forces, G gravity) removes the tracking lag a
 * pure spring would show (Bouënard, CASA 2009: IK + ID).
 *
 * The shoulder's three DOFs are servoed on the torso's z, y and x axes
 * (body.h: its velocities, torques and mass matrix are on those axes), not
 * on its Euler axes: the spring takes the orientation error between the
 * target and the actual upper arm as a rotation vector, the damper the
 * angular velocity error, and the target's Euler rates and accelerations
 * are turned into an angular velocity and acceleration (the forward map,
 * regular everywhere). This is T - q to first order, and stays the small
 * turn it is even near the Euler angles' singularity (the arm straight out
 * to the side), where T - q would not.
 */
#include "control.h"

#include <math.h>
#include <string.h>

double tp_control_natural_frequency(enum tp_arm_dof dof, enum tp_grip grip)
{
    switch (dof) {
    case TP_SHOULDER_Z:
    case TP_SHOULDER_Y:
    case TP_SHOULDER_X: return 25.0; /* estimate: shoulder 15-25 rad/s */
    case TP_ELBOW_FLEX: return 32.0; /* estimate: elbow 25-40 rad/s */
    case TP_FOREARM_ROLL:
        return 40.0; /* between elbow and wrist: the forearm's light long axis */
    case TP_WRIST_FLEX:
    case TP_WRIST_DEV: return 50.0;                         /* estimate: wrist 40-60 rad/s */
    case TP_GRIP_Y: return grip == TP_GERMAN ? 30.0 : 60.0; /* German fulcrum turns about Y */
    case TP_GRIP_Z: return grip == TP_FRENCH ? 30.0 : 60.0; /* French fulcrum turns about Z */
    default: return 20.0;
    }
}

/* A critically damped spring and damper of natural frequency w on inertia. */
static void critically_damped(double inertia, double w, double *ks, double *kd)
{
    *ks = inertia * w * w;
    *kd = 2.0 * inertia * w;
}

void tp_control_auto_gains(const struct tp_arm_state *state, enum tp_grip grip,
                           struct tp_arm_gains *out)
{
    for (int d = 0; d < TP_ARM_DOF; d++) {
        double w = tp_control_natural_frequency((enum tp_arm_dof)d, grip);
        double inertia = state->inertia_kgm2[d];
        out->inertia_kgm2[d] = inertia;
        critically_damped(inertia, w, &out->ks[d], &out->kd[d]);
        out->hand_tuned[d] = 0;
        out->range_min_rad[d] = -INFINITY;
        out->range_max_rad[d] = INFINITY;
        out->range_ks[d] = out->range_kd[d] = 0.0;
    }
}

static enum tp_arm_dof fulcrum_axis(enum tp_grip grip)
{
    return grip == TP_FRENCH ? TP_GRIP_Z : TP_GRIP_Y;
}

void tp_control_roll_grip(struct tp_arm_gains *gains, enum tp_grip grip)
{
    enum tp_arm_dof d = fulcrum_axis(grip);
    if (gains->hand_tuned[d])
        return;
    critically_damped(gains->inertia_kgm2[d], TP_CONTROL_ROLL_FULCRUM_RPS, &gains->ks[d],
                      &gains->kd[d]);
}

void tp_control_set_ranges(struct tp_arm_gains *gains, const struct tp_skeleton *sk,
                           enum tp_hand hand, enum tp_grip grip)
{
    double lo[TP_ARM_DOF], hi[TP_ARM_DOF];
    memcpy(lo, sk->dof_min, sizeof lo);
    memcpy(hi, sk->dof_max, sizeof hi);
    if (hand == TP_LEFT) {
        tp_arm_mirror(sk->dof_min, hi);
        tp_arm_mirror(sk->dof_max, lo);
        for (int d = 0; d < TP_ARM_DOF; d++)
            if (lo[d] > hi[d]) {
                double t = lo[d];
                lo[d] = hi[d];
                hi[d] = t;
            }
    }
    for (int d = TP_SHOULDER_X + 1; d < TP_ARM_DOF; d++) {
        double w = TP_CONTROL_RANGE_FREQUENCY_FACTOR *
                   tp_control_natural_frequency((enum tp_arm_dof)d, grip);
        gains->range_min_rad[d] = lo[d];
        gains->range_max_rad[d] = hi[d];
        critically_damped(gains->inertia_kgm2[d], w, &gains->range_ks[d], &gains->range_kd[d]);
    }
}

/* Solves a x = b (n = TP_ARM_DOF) in place by Cholesky factorization: a is
 * symmetric positive definite here (M + h Kd). A pivot that is not positive
 * (a state the watchdog will catch) leaves that unknown at 0. */
static void solve(double a[TP_ARM_DOF][TP_ARM_DOF], double b[TP_ARM_DOF])
{
    const int n = TP_ARM_DOF;
    for (int j = 0; j < n; j++) {
        double d = a[j][j];
        for (int k = 0; k < j; k++)
            d -= a[j][k] * a[j][k];
        d = d > 1e-300 ? sqrt(d) : 0.0;
        a[j][j] = d;
        for (int i = j + 1; i < n; i++) {
            double v = a[i][j];
            for (int k = 0; k < j; k++)
                v -= a[i][k] * a[j][k];
            a[i][j] = d > 0 ? v / d : 0.0;
        }
    }
    for (int i = 0; i < n; i++) {
        for (int k = 0; k < i; k++)
            b[i] -= a[i][k] * b[k];
        b[i] = a[i][i] > 0 ? b[i] / a[i][i] : 0.0;
    }
    for (int i = n - 1; i >= 0; i--) {
        for (int k = i + 1; k < n; k++)
            b[i] -= a[k][i] * b[k];
        b[i] = a[i][i] > 0 ? b[i] / a[i][i] : 0.0;
    }
}

/* The shoulder's rotation R1 R2 R3 (tp_arm_fk's order, skeleton.h) from a
 * hand's angles, and its three joint axes in that hand's world: the first
 * DOF's axis, then each next one turned by the rotations before it. */
static void shoulder_frame(const double q[TP_ARM_DOF], double rotation[9], double axis[3][3])
{
    static const double identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    double r[9];
    for (int k = 0; k < 9; k++)
        r[k] = identity[k];
    for (int i = 0; i < 3; i++) {
        int a = tp_arm_dof_axis((enum tp_arm_dof)(TP_SHOULDER_Y + i));
        for (int k = 0; k < 3; k++)
            axis[i][k] = r[k * 3 + a];
        double turn[9];
        tp_rot_axis(a, q[TP_SHOULDER_Y + i], turn);
        tp_rot_mul(r, turn, r);
    }
    for (int k = 0; k < 9; k++)
        rotation[k] = r[k];
}

/* The rotation vector (axis times angle, rad) that turns b into a: the
 * logarithm of a b^T. */
static void rotation_error(const double a[9], const double b[9], double out[3])
{
    double e[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            e[i * 3 + j] =
                a[i * 3] * b[j * 3] + a[i * 3 + 1] * b[j * 3 + 1] + a[i * 3 + 2] * b[j * 3 + 2];
    double half_skew[3] = {0.5 * (e[7] - e[5]), 0.5 * (e[2] - e[6]), 0.5 * (e[3] - e[1])};
    double sine = sqrt(half_skew[0] * half_skew[0] + half_skew[1] * half_skew[1] +
                       half_skew[2] * half_skew[2]);
    double cosine = 0.5 * (e[0] + e[4] + e[8] - 1.0);
    double angle = atan2(sine, cosine);
    double factor = sine > 1e-12 ? angle / sine : 1.0;
    for (int k = 0; k < 3; k++)
        out[k] = factor * half_skew[k];
}

/* A world vector (x, y, z) into the shoulder's slots (z, y, x: body.h). */
static void into_shoulder_slots(const double v[3], double out[TP_ARM_DOF])
{
    out[TP_SHOULDER_Z] = v[2];
    out[TP_SHOULDER_Y] = v[1];
    out[TP_SHOULDER_X] = v[0];
}

/* The target's angular velocity and acceleration of the upper arm from its
 * Euler rates T' and accelerations T'' (in chain order 1, 2, 3): w = sum
 * T'_i a_i, and alpha = sum T''_i a_i + T'_2 (w_1 x a_2) + T'_3 ((w_1 + w_2)
 * x a_3), as a_2 turns with the first rotation and a_3 with the first two. */
static void shoulder_target_motion(const struct tp_arm_target_step *target,
                                   const double axis[3][3], double w[3], double alpha[3])
{
    const double *rate = target->velocity_rps + TP_SHOULDER_Y;
    const double *acc = target->acceleration_rps2 + TP_SHOULDER_Y;
    double yaw_w[3], upper_w[3], turn_y[3], turn_x[3];
    for (int k = 0; k < 3; k++) {
        yaw_w[k] = rate[0] * axis[0][k];
        upper_w[k] = yaw_w[k] + rate[1] * axis[1][k];
    }
    turn_y[0] = yaw_w[1] * axis[1][2] - yaw_w[2] * axis[1][1];
    turn_y[1] = yaw_w[2] * axis[1][0] - yaw_w[0] * axis[1][2];
    turn_y[2] = yaw_w[0] * axis[1][1] - yaw_w[1] * axis[1][0];
    turn_x[0] = upper_w[1] * axis[2][2] - upper_w[2] * axis[2][1];
    turn_x[1] = upper_w[2] * axis[2][0] - upper_w[0] * axis[2][2];
    turn_x[2] = upper_w[0] * axis[2][1] - upper_w[1] * axis[2][0];
    for (int k = 0; k < 3; k++) {
        w[k] = upper_w[k] + rate[2] * axis[2][k];
        alpha[k] = acc[0] * axis[0][k] + acc[1] * axis[1][k] + acc[2] * axis[2][k] +
                   rate[1] * turn_y[k] + rate[2] * turn_x[k];
    }
}

/* The servo errors of every DOF: the position error now and at the
 * predicted next state (h ahead), the velocity error, and the target's
 * acceleration; the shoulder's on the world axes (see the header). */
static void servo_errors(const struct tp_arm_state *state,
                         const struct tp_arm_target_step *target, double step_s,
                         double now[TP_ARM_DOF], double ahead[TP_ARM_DOF],
                         double rate[TP_ARM_DOF], double acceleration[TP_ARM_DOF])
{
    for (int i = 0; i < TP_ARM_DOF; i++) {
        now[i] = target->angle_rad[i] - state->angle_rad[i];
        ahead[i] = now[i] - step_s * state->velocity_rps[i];
        rate[i] = target->velocity_rps[i] - state->velocity_rps[i];
        acceleration[i] = target->acceleration_rps2[i];
    }
    double wanted[9], actual[9], wanted_axis[3][3], actual_axis[3][3];
    shoulder_frame(target->angle_rad, wanted, wanted_axis);
    shoulder_frame(state->angle_rad, actual, actual_axis);
    double turn[3], wanted_w[3], wanted_alpha[3], turn_ahead[3], spin[3];
    double actual_w[3] = {state->velocity_rps[TP_SHOULDER_X],
                          state->velocity_rps[TP_SHOULDER_Y],
                          state->velocity_rps[TP_SHOULDER_Z]};
    rotation_error(wanted, actual, turn);
    shoulder_target_motion(target, (const double(*)[3])wanted_axis, wanted_w, wanted_alpha);
    for (int k = 0; k < 3; k++) {
        turn_ahead[k] = turn[k] - step_s * actual_w[k];
        spin[k] = wanted_w[k] - actual_w[k];
    }
    into_shoulder_slots(turn, now);
    into_shoulder_slots(turn_ahead, ahead);
    into_shoulder_slots(spin, rate);
    into_shoulder_slots(wanted_alpha, acceleration);
}

/* The range spring's pull of DOF d at the predicted angle (ahead of now by
 * step_s), N m, and its damping, N m s / rad, when the joint is past an end
 * of its range; 0 and 0 inside it. */
static double range_pull(const struct tp_arm_gains *gains, const struct tp_arm_state *state,
                         int d, double step_s, double *damping)
{
    double angle = state->angle_rad[d], ahead = angle + step_s * state->velocity_rps[d];
    double end = angle > gains->range_max_rad[d]   ? gains->range_max_rad[d]
                 : angle < gains->range_min_rad[d] ? gains->range_min_rad[d]
                                                   : angle;
    *damping = end != angle ? gains->range_kd[d] : 0.0;
    return end != angle ? gains->range_ks[d] * (end - ahead) : 0.0;
}

void tp_control_torques(const struct tp_arm_gains *gains, const struct tp_arm_state *state,
                        const struct tp_arm_target_step *target, double step_s,
                        double torque_nm[TP_ARM_DOF])
{
    /* explicit spring and damper at the predicted position, plus the
     * target's inertial feed-forward M T'' */
    double now[TP_ARM_DOF], ahead[TP_ARM_DOF], rate[TP_ARM_DOF], acceleration[TP_ARM_DOF];
    servo_errors(state, target, step_s, now, ahead, rate, acceleration);
    double predicted[TP_ARM_DOF], inertial[TP_ARM_DOF], rhs[TP_ARM_DOF];
    double a[TP_ARM_DOF][TP_ARM_DOF];
    double range[TP_ARM_DOF], range_kd[TP_ARM_DOF], kd[TP_ARM_DOF];
    for (int i = 0; i < TP_ARM_DOF; i++) {
        range[i] =
            gains->hand_tuned[i] ? 0.0 : range_pull(gains, state, i, step_s, &range_kd[i]);
        if (gains->hand_tuned[i])
            range_kd[i] = 0.0;
        kd[i] = gains->kd[i] + range_kd[i];
        predicted[i] = gains->ks[i] * ahead[i] + gains->kd[i] * rate[i] + range[i] -
                       range_kd[i] * state->velocity_rps[i];
        inertial[i] = 0;
        for (int j = 0; j < TP_ARM_DOF; j++) {
            inertial[i] += state->mass_matrix[i][j] * acceleration[j];
            a[i][j] = state->mass_matrix[i][j];
        }
        a[i][i] += step_s * kd[i];
        rhs[i] = predicted[i] + inertial[i];
    }
    /* the acceleration these torques give: (M + h Kd) q'' = predicted + M T''
     * (gravity and velocity forces cancelled by their feed-forward) */
    solve(a, rhs);
    for (int i = 0; i < TP_ARM_DOF; i++)
        torque_nm[i] = predicted[i] - step_s * kd[i] * rhs[i] + inertial[i] +
                       state->velocity_nm[i] - state->gravity_nm[i];
    for (int i = 0; i < TP_ARM_DOF; i++)
        if (gains->hand_tuned[i])
            torque_nm[i] = gains->ks[i] * now[i] + gains->kd[i] * rate[i];
}

void tp_control_torso_gains(const struct tp_torso_state *state, struct tp_torso_gains *out)
{
    double w = TP_CONTROL_TORSO_FREQUENCY_RPS;
    out->inertia_kgm2 = state->inertia_kgm2;
    out->ks = state->inertia_kgm2 * w * w;
    out->kd = 2.0 * state->inertia_kgm2 * w;
}

double tp_control_torso_torque(const struct tp_torso_gains *gains,
                               const struct tp_torso_state *state,
                               const struct tp_torso_target *target, double step_s)
{
    double ahead = target->yaw_rad - state->yaw_rad - step_s * state->rate_rps;
    double predicted = gains->ks * ahead + gains->kd * (target->rate_rps - state->rate_rps);
    double inertial = state->inertia_kgm2 * target->acceleration_rps2;
    double acceleration = (predicted + inertial) / (state->inertia_kgm2 + step_s * gains->kd);
    return predicted - step_s * gains->kd * acceleration + inertial;
}
