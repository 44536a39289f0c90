/* control.c — automatic servo gains and the stable PD law; see control.h.
 *
 * In: arm state, targets, gains. Out: generalized joint torques. Paper
 * section 3.1, equation 3, with the gains computed instead of hand-tuned.
 *
 * Stable PD (Tan et al. 2011): the spring and damper are evaluated at the
 * predicted next state (q + h q', q' + h q'') instead of the current one:
 *     tau = Ks (T - q - h q') + Kd (T' - q' - h q'') + M T'' + c - G,
 * with q'' the acceleration these torques produce, M q'' + c = tau + G,
 * i.e. (M + h Kd) q'' = Ks (...) + Kd (T' - q') + M T''. M is the arm's joint-space mass matrix (body.h), so the coupling
 * of the axes, and the shoulder's near-parallel Z and X axes when the arm
 * hangs, are accounted for. This stays stable for any gain at the step h,
 * where explicit PD diverges once kd h / I or ks h^2 / I grows (FACTS.md).
 * The feed-forward M T'' + c - G (inverse dynamics: c the Coriolis,
 * centrifugal and gyroscopic forces, G gravity) removes the tracking lag a
 * pure spring would show (Bouënard, CASA 2009: IK + ID).
 */
#include "control.h"

#include <math.h>

double tp_control_natural_frequency(enum tp_arm_dof dof, enum tp_grip grip)
{
    switch (dof) {
    case TP_SHOULDER_Z:
    case TP_SHOULDER_Y:
    case TP_SHOULDER_X:
        return 20.0; /* FACTS.md: shoulder 15-25 rad/s */
    case TP_ELBOW_FLEX:
        return 32.0; /* FACTS.md: elbow 25-40 rad/s */
    case TP_FOREARM_ROLL:
        return 40.0; /* between elbow and wrist: the forearm's light long axis */
    case TP_WRIST_FLEX:
    case TP_WRIST_DEV:
        return 50.0; /* FACTS.md: wrist 40-60 rad/s */
    case TP_GRIP_Y:
        return grip == TP_GERMAN ? 30.0 : 60.0; /* German fulcrum turns about Y */
    case TP_GRIP_Z:
        return grip == TP_FRENCH ? 30.0 : 60.0; /* French fulcrum turns about Z */
    default:
        return 20.0;
    }
}

void tp_control_auto_gains(const struct tp_arm_state *state, enum tp_grip grip,
                           struct tp_arm_gains *out)
{
    for (int d = 0; d < TP_ARM_DOF; d++) {
        double w = tp_control_natural_frequency((enum tp_arm_dof)d, grip);
        double inertia = state->inertia_kgm2[d];
        out->inertia_kgm2[d] = inertia;
        out->ks[d] = inertia * w * w; /* FACTS.md: critically damped servo */
        out->kd[d] = 2.0 * inertia * w;
        out->hand_tuned[d] = 0;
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

void tp_control_torques(const struct tp_arm_gains *gains, const struct tp_arm_state *state,
                        const struct tp_arm_target_step *target, double step_s,
                        double torque_nm[TP_ARM_DOF])
{
    /* explicit spring and damper at the predicted position, plus the
     * target's inertial feed-forward M T'' */
    double predicted[TP_ARM_DOF], inertial[TP_ARM_DOF], rhs[TP_ARM_DOF];
    double a[TP_ARM_DOF][TP_ARM_DOF];
    for (int i = 0; i < TP_ARM_DOF; i++) {
        double q = state->angle_rad[i], rate = state->velocity_rps[i];
        predicted[i] = gains->ks[i] * (target->angle_rad[i] - q - step_s * rate) +
                       gains->kd[i] * (target->velocity_rps[i] - rate);
        inertial[i] = 0;
        for (int j = 0; j < TP_ARM_DOF; j++) {
            inertial[i] += state->mass_matrix[i][j] * target->acceleration_rps2[j];
            a[i][j] = state->mass_matrix[i][j];
        }
        a[i][i] += step_s * gains->kd[i];
        rhs[i] = predicted[i] + inertial[i];
    }
    /* the acceleration these torques give: (M + h Kd) q'' = predicted + M T''
     * (gravity and velocity forces cancelled by their feed-forward) */
    solve(a, rhs);
    for (int i = 0; i < TP_ARM_DOF; i++)
        torque_nm[i] = predicted[i] - step_s * gains->kd[i] * rhs[i] + inertial[i] +
                       state->velocity_nm[i] - state->gravity_nm[i];
    for (int i = 0; i < TP_ARM_DOF; i++)
        if (gains->hand_tuned[i])
            torque_nm[i] = gains->ks[i] * (target->angle_rad[i] - state->angle_rad[i]) +
                           gains->kd[i] * (target->velocity_rps[i] - state->velocity_rps[i]);
}
