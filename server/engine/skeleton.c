/* skeleton.c — the player's kinematic model; see skeleton.h. */
#include "skeleton.h"

#include <math.h>
#include <string.h>

#define DEG (M_PI / 180.0)

/* de Leva (1996), "Adjustments to Zatsiorsky-Seluyanov's segment inertia
 * parameters", J. Biomechanics 29: male, reference subject 73 kg, 1.741 m. */
#define DE_LEVA_HEIGHT_M 1.741
static const struct {
    double mass_fraction, length_m, com_fraction, gyration[3]; /* sag, trans, long */
} de_leva[3] = {
    {0.0271, 0.2817, 0.5772, {0.285, 0.269, 0.158}}, /* upper arm */
    {0.0162, 0.2689, 0.4574, {0.276, 0.265, 0.121}}, /* forearm */
    {0.0061, 0.0862, 0.7900, {0.628, 0.513, 0.401}}, /* hand */
};

/* The trunk (cervicale to mid-hip, the same table): mass fraction, length and
 * radius of gyration about its long axis as a fraction of that length. */
#define DE_LEVA_TRUNK_MASS_FRACTION 0.4346
#define DE_LEVA_TRUNK_LENGTH_M 0.6033
#define DE_LEVA_TRUNK_GYRATION_LONG 0.169
/* The torso turns about the spine, behind the shoulders' line: the shoulder
 * joints' centres lie about in the chest's mid-plane, the thoracic spine a
 * third of the chest's depth behind them, and the chest's depth is about
 * 0.13 of the stature (estimates; the trunk that turns about it is de
 * Leva's, above): 0.04 of the stature, 7 cm for a 1.78 m player. */
#define SPINE_BEHIND_SHOULDERS_FRACTION 0.04

/* The fulcrum sits in the palm, about three quarters of de Leva's hand length
 * from the wrist; the shaft extends 9 cm behind it (estimate). */
#define FULCRUM_FRACTION_OF_HAND 0.75
#define STICK_BEHIND_FULCRUM_M 0.09

/* Where the player stands: shoulder joint centres at 0.80 of body height
 * above the floor and 0.105 of body height either side of the midline
 * (estimates, below the acromion's 0.818 of Drillis & Contini 1966, in
 * Winter 2009, Biomechanics and Motor Control of Human Movement, fig. 4.1),
 * the drum's head set at HEAD_HEIGHT_FRACTION of body height (a player sets
 * the drums to their own height: about the hip joint's, 0.530 in the same
 * figure), and as far from the head's centre as puts that centre,
 * STAND_AIM_DEPTH_M below the head, at STAND_REACH_FRACTION of the arm's
 * straight reach with the grip's mallet (shoulder to felt ball with every
 * joint straight): a centre stroke reaches out with the arm nearly
 * straight, the usual beating spot one third in from the rim is played with
 * the upper arm near hanging (estimates). The German grip's mallet, turned
 * inwards in the hand, reaches less far, so its player stands closer. The
 * shoulders never come nearer than STAND_NEAREST_M (the torso clear of the
 * kettle's rim, estimate). */
#define SHOULDER_HEIGHT_FRACTION 0.80
#define SHOULDER_HALF_WIDTH_FRACTION 0.105
#define HEAD_HEIGHT_FRACTION 0.53
#define STAND_REACH_FRACTION 0.995
#define STAND_AIM_DEPTH_M 0.03
#define STAND_NEAREST_M 0.45

static const char *const dof_names[TP_ARM_DOF] = {"shoulder_y", "shoulder_z",   "shoulder_x",
                                                  "elbow_flex", "forearm_roll", "wrist_flex",
                                                  "wrist_dev",  "grip_y",       "grip_z"};
static const char *const segment_names[TP_SEGMENT_COUNT] = {"upper_arm", "forearm", "hand",
                                                            "stick"};
/* The chain (skeleton.h): each DOF's axis and segment, and the joints. */
static const int dof_axis[TP_ARM_DOF] = {1, 2, 0, 1, 0, 1, 2, 1, 2};
static const enum tp_segment dof_segment[TP_ARM_DOF] = {
    TP_UPPER_ARM, TP_UPPER_ARM, TP_UPPER_ARM, TP_FOREARM, TP_FOREARM,
    TP_HAND,      TP_HAND,      TP_STICK,     TP_STICK};
static const struct tp_arm_joint_info joints[TP_ARM_JOINT_COUNT] = {
    {"Shoulder", TP_SHOULDER_Y, 3},  {"Elbow", TP_ELBOW_FLEX, 1},
    {"Forearm", TP_FOREARM_ROLL, 1}, {"Wrist", TP_WRIST_FLEX, 2},
    {"Stick", TP_GRIP_Y, 2},
};

const char *tp_arm_dof_name(enum tp_arm_dof dof)
{
    return dof >= 0 && dof < TP_ARM_DOF ? dof_names[dof] : "?";
}

int tp_arm_dof_axis(enum tp_arm_dof dof)
{
    return dof >= 0 && dof < TP_ARM_DOF ? dof_axis[dof] : 0;
}

enum tp_segment tp_arm_dof_segment(enum tp_arm_dof dof)
{
    return dof >= 0 && dof < TP_ARM_DOF ? dof_segment[dof] : TP_UPPER_ARM;
}

const struct tp_arm_joint_info *tp_arm_joint_info(enum tp_arm_joint joint)
{
    return &joints[joint >= 0 && joint < TP_ARM_JOINT_COUNT ? joint : 0];
}

const char *tp_segment_name(enum tp_segment segment)
{
    return segment >= 0 && segment < TP_SEGMENT_COUNT ? segment_names[segment] : "?";
}

void tp_rot_axis(int axis, double angle_rad, double out[9])
{
    double c = cos(angle_rad), s = sin(angle_rad);
    static const double identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(out, identity, sizeof identity);
    int i = (axis + 1) % 3, j = (axis + 2) % 3;
    out[i * 3 + i] = c;
    out[i * 3 + j] = -s;
    out[j * 3 + i] = s;
    out[j * 3 + j] = c;
}

void tp_rot_euler(const double r[9], const int axis[3], double angle_rad[3])
{
    /* R = Ri(a) Rj(b) Rk(c): sin b = e R[i][k], with e = +1 when (i, j, k)
     * is a cyclic order of (x, y, z) and -1 otherwise. */
    int i = axis[0], j = axis[1], k = axis[2];
    double e = (j - i + 3) % 3 == 1 ? 1.0 : -1.0;
    double sine = e * r[i * 3 + k];
    angle_rad[1] = asin(sine > 1 ? 1 : sine < -1 ? -1 : sine);
    angle_rad[0] = atan2(-e * r[j * 3 + k], r[k * 3 + k]);
    angle_rad[2] = atan2(-e * r[i * 3 + j], r[i * 3 + i]);
}

static void set_limits(struct tp_skeleton *sk)
{
    /* Right-arm ranges of motion, deg, in the model's angles (skeleton.h),
     * from the AAOS averages (Greene & Heckman 1994, The Clinical
     * Measurement of Joint Motion, American Academy of Orthopaedic
     * Surgeons) unless said otherwise:
     *   shoulder_y   flexion 180 (+90: the arm straight up), extension 60
     *                (-150: 60 deg behind hanging straight down at -90)
     *   shoulder_z   abduction 180, stopped at 85 deg, short of the arm
     *                straight out to the side where the angles are singular;
     *                adduction across the front of the body 40 (Kapandji
     *                1982, The Physiology of the Joints, vol. 1: 30-45 deg
     *                combined with flexion)
     *   shoulder_x   internal rotation 70, external rotation 90
     *   elbow_flex   flexion 0-150
     *   forearm_roll pronation 80 and supination 80 from thumbs up (-90)
     *   wrist_flex   flexion 80 (Y < 0), extension 70
     *   wrist_dev    radial deviation 20 (Z > 0), ulnar deviation 30
     *   grip_y, _z   not a joint of the body: the mallet turning in the
     *                fulcrum of thumb and fingers, 45 deg either way
     *                (estimate). */
    static const double lo[TP_ARM_DOF] = {-150, -85, -90, 0, -170, -80, -30, -45, -45};
    static const double hi[TP_ARM_DOF] = {90, 40, 70, 150, -10, 70, 20, 45, 45};
    for (int i = 0; i < TP_ARM_DOF; i++) {
        sk->dof_min[i] = lo[i] * DEG;
        sk->dof_max[i] = hi[i] * DEG;
    }
}

/* The shoulders' distance from the head's centre along x, m, for shoulders
 * shoulder_z_m above the head and half_width_m either side of the midline. */
static double stand_distance_m(const struct tp_skeleton *sk, double shoulder_z_m,
                               double half_width_m)
{
    double arm_m = 0.0, tip[3];
    for (int s = 0; s < TP_STICK; s++)
        arm_m += sk->segment[s].length_m;
    for (int k = 0; k < 3; k++)
        tip[k] = sk->segment[TP_STICK].length_m * sk->stick_dir[k];
    tip[0] -= arm_m;
    double along_m =
        STAND_REACH_FRACTION * sqrt(tip[0] * tip[0] + tip[1] * tip[1] + tip[2] * tip[2]);
    double drop_m = shoulder_z_m + STAND_AIM_DEPTH_M;
    double square_m2 = along_m * along_m - drop_m * drop_m - half_width_m * half_width_m;
    double distance_m = square_m2 > 0 ? sqrt(square_m2) : 0.0;
    return distance_m > STAND_NEAREST_M ? distance_m : STAND_NEAREST_M;
}

void tp_skeleton_build(struct tp_skeleton *sk, double height_m, double mass_kg,
                       enum tp_grip grip)
{
    memset(sk, 0, sizeof *sk);
    sk->height_m = height_m;
    sk->mass_kg = mass_kg;
    sk->grip = grip;
    double scale = height_m / DE_LEVA_HEIGHT_M;

    for (int s = 0; s < 3; s++) {
        struct tp_segment_geometry *g = &sk->segment[s];
        g->length_m = de_leva[s].length_m * scale;
        g->mass_kg = de_leva[s].mass_fraction * mass_kg;
        g->com_m = de_leva[s].com_fraction * g->length_m;
        g->gyration_m[0] = de_leva[s].gyration[2] * g->length_m; /* long axis */
        g->gyration_m[1] = de_leva[s].gyration[0] * g->length_m;
        g->gyration_m[2] = de_leva[s].gyration[1] * g->length_m;
    }
    sk->segment[TP_HAND].length_m *= FULCRUM_FRACTION_OF_HAND;
    if (sk->segment[TP_HAND].com_m > sk->segment[TP_HAND].length_m)
        sk->segment[TP_HAND].com_m = sk->segment[TP_HAND].length_m;

    /* The mallet: a uniform shaft with the felt ball at its end. */
    struct tp_segment_geometry *stick = &sk->segment[TP_STICK];
    sk->stick_back_m = STICK_BEHIND_FULCRUM_M;
    stick->length_m = TP_STICK_LENGTH_M - STICK_BEHIND_FULCRUM_M;
    stick->mass_kg = TP_MALLET_MASS_KG;
    stick->com_m = 0.5 * TP_STICK_LENGTH_M - STICK_BEHIND_FULCRUM_M + 0.03;
    stick->gyration_m[0] = 0.006;
    stick->gyration_m[1] = stick->gyration_m[2] = TP_STICK_LENGTH_M / sqrt(12.0);

    /* German grip: palm down, the stick turned ~35 deg inwards from the
     * forearm's line, so that forearm rotation swings the tip up and down
     * (Bouenard ENACTIVE 2008). French grip: thumbs up, the stick
     * nearly in line with the forearm, 10 deg inwards. */
    double inward = (grip == TP_GERMAN ? 35.0 : 10.0) * DEG;
    if (grip == TP_GERMAN) {
        sk->stick_dir[0] = -cos(inward);
        sk->stick_dir[1] = -sin(inward);
        sk->stick_dir[2] = 0.0;
    } else {
        /* thumbs up is a forearm roll of about -90 deg, which turns the hand's
         * -z into the player's inward direction */
        sk->stick_dir[0] = -cos(inward);
        sk->stick_dir[1] = 0.0;
        sk->stick_dir[2] = -sin(inward);
    }

    double shoulder_z = (SHOULDER_HEIGHT_FRACTION - HEAD_HEIGHT_FRACTION) * height_m;
    double half_width = SHOULDER_HALF_WIDTH_FRACTION * height_m;
    double shoulder_x = stand_distance_m(sk, shoulder_z, half_width);
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        sk->shoulder_m[h][0] = shoulder_x;
        sk->shoulder_m[h][1] = h == TP_RIGHT ? half_width : -half_width;
        sk->shoulder_m[h][2] = shoulder_z;
    }
    sk->spine_m[0] = shoulder_x + SPINE_BEHIND_SHOULDERS_FRACTION * height_m;
    sk->spine_m[1] = 0.0;
    sk->trunk_mass_kg = DE_LEVA_TRUNK_MASS_FRACTION * mass_kg;
    double trunk_gyration_m = DE_LEVA_TRUNK_GYRATION_LONG * DE_LEVA_TRUNK_LENGTH_M * scale;
    sk->trunk_inertia_z_kgm2 = sk->trunk_mass_kg * trunk_gyration_m * trunk_gyration_m;
    sk->torso_m[0] = shoulder_x + 0.02;
    sk->torso_m[1] = 0.0;
    sk->torso_m[2] = shoulder_z - 0.03;
    set_limits(sk);
}

/* Reflection in y = 0 keeps rotations about Y and negates those about X, Z. */
static const double mirror_sign[TP_ARM_DOF] = {1, -1, -1, 1, -1, 1, -1, 1, -1};

void tp_turn_about_axis(const double axis_m[2], double yaw_rad, double p_m[2])
{
    double c = cos(yaw_rad), s = sin(yaw_rad);
    double dx = p_m[0] - axis_m[0], dy = p_m[1] - axis_m[1];
    p_m[0] = axis_m[0] + c * dx - s * dy;
    p_m[1] = axis_m[1] + s * dx + c * dy;
}

/* x plus the multiple of 2 pi that brings it nearest to near. */
static double nearest_turn(double x, double near)
{
    return x + 2.0 * M_PI * round((near - x) / (2.0 * M_PI));
}

void tp_arm_swing(const double in[TP_ARM_DOF], double yaw_rad, double out[TP_ARM_DOF])
{
    if (out != in)
        memcpy(out, in, TP_ARM_DOF * sizeof out[0]);
    if (yaw_rad == 0.0)
        return;
    static const int shoulder_axes[3] = {1, 2, 0}; /* Y, Z, X */
    double r[9], turn[9];
    tp_rot_axis(2, yaw_rad, r);
    for (int k = 0; k < 3; k++) {
        tp_rot_axis(shoulder_axes[k], in[TP_SHOULDER_Y + k], turn);
        tp_rot_mul(r, turn, r);
    }
    double a[3];
    tp_rot_euler(r, shoulder_axes, a);
    out[TP_SHOULDER_Y] = nearest_turn(a[0], in[TP_SHOULDER_Y]);
    out[TP_SHOULDER_Z] = a[1];
    out[TP_SHOULDER_X] = nearest_turn(a[2], in[TP_SHOULDER_X]);
}

/* The step of the forward difference that gives a swung arm's rates, s. */
#define SWING_RATE_STEP_S 1e-4

void tp_arm_swing_rates(double q[TP_ARM_DOF], double dq[TP_ARM_DOF], double yaw_rad,
                        double yaw_rps)
{
    if (yaw_rad == 0.0 && yaw_rps == 0.0)
        return;
    double ahead[TP_ARM_DOF];
    for (int j = 0; j < TP_ARM_DOF; j++)
        ahead[j] = q[j] + SWING_RATE_STEP_S * dq[j];
    tp_arm_swing(ahead, yaw_rad + SWING_RATE_STEP_S * yaw_rps, ahead);
    tp_arm_swing(q, yaw_rad, q);
    for (int j = TP_SHOULDER_Y; j <= TP_SHOULDER_X; j++)
        dq[j] = (ahead[j] - q[j]) / SWING_RATE_STEP_S;
}

void tp_arm_mirror(const double in[TP_ARM_DOF], double out[TP_ARM_DOF])
{
    for (int i = 0; i < TP_ARM_DOF; i++)
        out[i] = mirror_sign[i] * in[i];
}

/* Forward kinematics of a right arm whose shoulder is at shoulder_m: each
 * segment's rotation is its parent's turned by its DOFs in chain order, and
 * each joint lies on the parent segment's -x axis at its length (the tip on
 * the stick's direction). */
static void right_arm_fk(const struct tp_skeleton *sk, const double shoulder_m[3],
                         const double q[TP_ARM_DOF], struct tp_arm_pose *pose)
{
    double *point[TP_SEGMENT_COUNT + 1] = {pose->shoulder_m, pose->elbow_m, pose->wrist_m,
                                           pose->fulcrum_m, pose->tip_m};
    double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(pose->shoulder_m, shoulder_m, 3 * sizeof(double));
    int dof = 0;
    for (int s = 0; s < TP_SEGMENT_COUNT; s++) {
        for (; dof < TP_ARM_DOF && (int)dof_segment[dof] == s; dof++) {
            double turn[9];
            tp_rot_axis(dof_axis[dof], q[dof], turn);
            tp_rot_mul(r, turn, r);
        }
        memcpy(pose->rotation[s], r, sizeof r);
        double length = sk->segment[s].length_m, along[3] = {-length, 0, 0};
        if (s == TP_STICK)
            for (int k = 0; k < 3; k++)
                along[k] = sk->stick_dir[k] * length;
        tp_rot_apply(r, along, point[s + 1]);
        for (int k = 0; k < 3; k++)
            point[s + 1][k] += point[s][k];
    }
}

void tp_arm_fk(const struct tp_skeleton *sk, enum tp_hand hand, const double q[TP_ARM_DOF],
               struct tp_arm_pose *pose)
{
    if (hand == TP_RIGHT) {
        right_arm_fk(sk, sk->shoulder_m[TP_RIGHT], q, pose);
        return;
    }
    /* The left arm is the right arm reflected in y = 0 (S = diag(1,-1,1)):
     * positions are reflected, rotations conjugated (S R S). */
    double mirrored[TP_ARM_DOF];
    tp_arm_mirror(q, mirrored);
    const double *left = sk->shoulder_m[TP_LEFT];
    double shoulder[3] = {left[0], -left[1], left[2]};
    right_arm_fk(sk, shoulder, mirrored, pose);
    double *points[5] = {pose->shoulder_m, pose->elbow_m, pose->wrist_m, pose->fulcrum_m,
                         pose->tip_m};
    for (int p = 0; p < 5; p++)
        points[p][1] = -points[p][1];
    for (int s = 0; s < TP_SEGMENT_COUNT; s++) {
        double *r = pose->rotation[s];
        r[1] = -r[1];
        r[3] = -r[3];
        r[5] = -r[5];
        r[7] = -r[7];
    }
}

/* Solves the n x n system a x = b in place (Gaussian elimination with
 * partial pivoting). Returns -1 when singular. */
static int solve(int n, double a[TP_ARM_DOF][TP_ARM_DOF], double b[TP_ARM_DOF])
{
    for (int c = 0; c < n; c++) {
        int pivot = c;
        for (int r = c + 1; r < n; r++)
            if (fabs(a[r][c]) > fabs(a[pivot][c]))
                pivot = r;
        if (fabs(a[pivot][c]) < 1e-15)
            return -1;
        if (pivot != c) {
            for (int k = 0; k < n; k++) {
                double t = a[c][k];
                a[c][k] = a[pivot][k];
                a[pivot][k] = t;
            }
            double t = b[c];
            b[c] = b[pivot];
            b[pivot] = t;
        }
        for (int r = c + 1; r < n; r++) {
            double f = a[r][c] / a[c][c];
            for (int k = c; k < n; k++)
                a[r][k] -= f * a[c][k];
            b[r] -= f * b[c];
        }
    }
    for (int c = n - 1; c >= 0; c--) {
        for (int k = c + 1; k < n; k++)
            b[c] -= a[c][k] * b[k];
        b[c] /= a[c][c];
    }
    return 0;
}

static double clamp(double x, double lo, double hi)
{
    return x < lo ? lo : x > hi ? hi : x;
}

double tp_arm_ik_tip(const struct tp_skeleton *sk, enum tp_hand hand, const double target_m[3],
                     const double mobility[TP_ARM_DOF], const double rest[TP_ARM_DOF],
                     double rest_pull, double q[TP_ARM_DOF], int iterations)
{
    /* Minimises |J dq - e|^2 + sum_i (damping + pull) dq_i^2 / w_i
     *           + pull * sum_i (q_i + dq_i - rest_i)^2 / w_i
     * over the free joints (w_i > 0): weighted damped least squares with a
     * pull towards the rest posture. */
    const double damping = 1e-4; /* (0.01 m per rad)^2 */
    const double delta = 1e-6;
    int free_index[TP_ARM_DOF], n = 0;
    for (int i = 0; i < TP_ARM_DOF; i++)
        if (mobility[i] > 0)
            free_index[n++] = i;

    struct tp_arm_pose pose;
    double error = 0;
    for (int it = 0; it <= iterations; it++) {
        tp_arm_fk(sk, hand, q, &pose);
        double e[3];
        for (int k = 0; k < 3; k++)
            e[k] = target_m[k] - pose.tip_m[k];
        error = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
        if (it == iterations || n == 0 || (error < 1e-7 && rest_pull == 0))
            break;

        double jac[3][TP_ARM_DOF];
        for (int c = 0; c < n; c++) {
            int i = free_index[c];
            double saved = q[i];
            struct tp_arm_pose moved;
            q[i] = saved + delta;
            tp_arm_fk(sk, hand, q, &moved);
            q[i] = saved;
            for (int k = 0; k < 3; k++)
                jac[k][c] = (moved.tip_m[k] - pose.tip_m[k]) / delta;
        }
        double a[TP_ARM_DOF][TP_ARM_DOF], b[TP_ARM_DOF];
        for (int r = 0; r < n; r++) {
            int i = free_index[r];
            double w = mobility[i];
            for (int c = 0; c < n; c++)
                a[r][c] = jac[0][r] * jac[0][c] + jac[1][r] * jac[1][c] + jac[2][r] * jac[2][c];
            a[r][r] += (damping + rest_pull) / w;
            b[r] = jac[0][r] * e[0] + jac[1][r] * e[1] + jac[2][r] * e[2] +
                   rest_pull / w * (rest[i] - q[i]);
        }
        if (solve(n, a, b) != 0)
            break;
        for (int c = 0; c < n; c++) {
            int i = free_index[c];
            double lo = sk->dof_min[i], hi = sk->dof_max[i];
            if (hand == TP_LEFT && mirror_sign[i] < 0) {
                lo = -sk->dof_max[i];
                hi = -sk->dof_min[i];
            }
            q[i] = clamp(q[i] + b[c], lo, hi);
        }
    }
    return error;
}
