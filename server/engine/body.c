/* body.c — the arms and mallets as ODE rigid bodies; see body.h.
 *
 * In: the skeleton (segment masses, lengths, radii of gyration: de Leva 1996
 * via skeleton.c) and joint angles. Out: joint states and tips; in: joint
 * torques. Paper section 3.1 (the biomechanical model B).
 *
 * Every body's frame is its segment's frame of skeleton.h, with the origin
 * moved to the centre of mass (ODE requires it). Joint angles are recovered
 * from the bodies' rotations by the same Euler decomposition as tp_arm_fk, so
 * that a planned angle and a simulated one mean the same thing. The
 * arms are read and driven in the torso's frame (positions about the seat,
 * rotations and angular velocities relative to the torso's): the mass matrix
 * is that of an arm on a still torso, the torso's own turn left to the
 * servos. The shoulder's velocities, torques and mass matrix are not on its
 * Euler axes, which turn parallel with the arm straight out to the side, but
 * on the torso's z, y and x axes (in that order, the slots of TP_SHOULDER_Z, _Y, _X): its
 * velocity is the upper arm's angular velocity, its torque the AMotor's,
 * with no singularity anywhere (control.c servos the shoulder's orientation
 * accordingly). A hand whose stroke is turned about the vertical through
 * its shoulder (tp_body_set_swing: a side drum's, a double stop's) is read
 * and driven in that turned frame, its velocity forces including the
 * frame's turn, so that the stroke meets the inertias it has unturned
 * (gravity is the same about any vertical axis). The left arm
 * is read and driven in its mirror image (the right arm's space, reflection
 * S = diag(1, -1, 1)): positions p -> S p, rotations R -> S R S, angular
 * vectors w -> -S w, and generalized quantities by tp_arm_mirror.
 */
#include "body.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#define GRAVITY_MPS2 9.81

struct arm {
    dBodyID segment[TP_SEGMENT_COUNT];
    dJointID shoulder_ball, shoulder_motor, elbow, wrist, grip;
    double proximal_local_m[TP_SEGMENT_COUNT][3]; /* proximal joint, body frame */
    double tip_local_m[3];                        /* mallet tip, stick frame */
    double inertia_local[TP_SEGMENT_COUNT][9];    /* kg m^2, body frame */
};

struct tp_body {
    dWorldID world;
    /* The world's own (self-threaded) stepping machinery: without one, ODE
     * steps every world with one shared default, and worlds could not be
     * stepped on separate threads at once. */
    dThreadingImplementationID threading;
    struct arm arm[TP_HAND_COUNT];
    /* The torso: a rigid body on a vertical hinge to the world at the
     * player's axis (seat_m, between the shoulders), carrying both shoulders.
     * The arms are read and driven in its frame (origin seat_m, axes the
     * world's when it faces the drums' front). */
    dBodyID torso;
    dJointID torso_hinge;
    double seat_m[3];
    double torso_acceleration_rps2; /* the torso's planned angular acceleration */
    /* each hand's shoulder frame turned about its shoulder (right arm's
     * space): angle, rate and acceleration (tp_body_set_swing) */
    double swing_rad[TP_HAND_COUNT], swing_rps[TP_HAND_COUNT], swing_rps2[TP_HAND_COUNT];
    double swing_turn[TP_HAND_COUNT][9]; /* Rz(-swing): torso frame to swung frame */
    int swung[TP_HAND_COUNT];            /* the frame turns or is turned */
    int free_mallet;
    struct tp_skeleton sk;
};

/* One segment's frame in the right arm's space. */
struct frame {
    double rotation[9];   /* local to world */
    double position_m[3]; /* centre of mass */
    double angular_rps[3];
    double proximal_m[3]; /* the proximal joint's centre */
    double inertia[9];    /* world-frame inertia tensor, kg m^2 */
    double mass_kg;
};

static void copy3(double out[3], const double in[3])
{
    memcpy(out, in, 3 * sizeof(double));
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const double a[3], const double b[3], double out[3])
{
    double x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2],
           z = a[0] * b[1] - a[1] * b[0];
    out[0] = x;
    out[1] = y;
    out[2] = z;
}

static void from_ode_rotation(const dReal *r, double out[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            out[i * 3 + j] = r[i * 4 + j];
}

static void to_ode_rotation(const double r[9], dMatrix3 out)
{
    memset(out, 0, sizeof(dMatrix3));
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            out[i * 4 + j] = r[i * 3 + j];
}

/* The column `axis` of a rotation: that local axis in world. */
static void column(const double r[9], int axis, double out[3])
{
    out[0] = r[axis];
    out[1] = r[3 + axis];
    out[2] = r[6 + axis];
}

/* R I R^T for a body-frame tensor I. */
static void rotate_tensor(const double r[9], const double local[9], double out[9])
{
    double tmp[9], rt[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            rt[i * 3 + j] = r[j * 3 + i];
    tp_rot_mul(r, local, tmp);
    tp_rot_mul(tmp, rt, out);
}

/* The reflection S in y = 0, for points and for tensors/rotations. */
static void mirror_point(double p[3])
{
    p[1] = -p[1];
}

static void mirror_matrix(double m[9])
{
    m[1] = -m[1];
    m[3] = -m[3];
    m[5] = -m[5];
    m[7] = -m[7];
}

static void mirror_pseudovector(double w[3])
{
    w[0] = -w[0];
    w[2] = -w[2];
}

/* A segment's centre of mass from its proximal joint, segment frame (right arm). */
static void com_local(const struct tp_skeleton *sk, int s, double out[3])
{
    double com = sk->segment[s].com_m;
    if (s == TP_STICK) {
        for (int k = 0; k < 3; k++)
            out[k] = sk->stick_dir[k] * com;
    } else {
        out[0] = -com;
        out[1] = out[2] = 0.0;
    }
}

static void segment_inertia(const struct tp_skeleton *sk, int s, double out[9])
{
    const struct tp_segment_geometry *g = &sk->segment[s];
    memset(out, 0, 9 * sizeof(double));
    if (s != TP_STICK) {
        for (int k = 0; k < 3; k++)
            out[k * 4] = g->mass_kg * g->gyration_m[k] * g->gyration_m[k];
        return;
    }
    /* a slender shaft along stick_dir: long and transverse radii of gyration */
    double along = g->mass_kg * g->gyration_m[0] * g->gyration_m[0];
    double across = g->mass_kg * g->gyration_m[1] * g->gyration_m[1];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double dd = sk->stick_dir[i] * sk->stick_dir[j];
            out[i * 3 + j] = along * dd + across * ((i == j) - dd);
        }
}

static void describe_arm(struct tp_body *body, enum tp_hand hand)
{
    struct arm *arm = &body->arm[hand];
    const struct tp_skeleton *sk = &body->sk;
    for (int s = 0; s < TP_SEGMENT_COUNT; s++) {
        double com[3];
        com_local(sk, s, com);
        segment_inertia(sk, s, arm->inertia_local[s]);
        if (hand == TP_LEFT) {
            mirror_point(com);
            mirror_matrix(arm->inertia_local[s]);
        }
        for (int k = 0; k < 3; k++)
            arm->proximal_local_m[s][k] = -com[k];
    }
    double length = sk->segment[TP_STICK].length_m;
    for (int k = 0; k < 3; k++)
        arm->tip_local_m[k] = sk->stick_dir[k] * length;
    if (hand == TP_LEFT)
        mirror_point(arm->tip_local_m);
    for (int k = 0; k < 3; k++)
        arm->tip_local_m[k] += arm->proximal_local_m[TP_STICK][k];
}

static const double *joint_point(const struct tp_arm_pose *pose, int s)
{
    const double *points[TP_SEGMENT_COUNT] = {pose->shoulder_m, pose->elbow_m, pose->wrist_m,
                                              pose->fulcrum_m};
    return points[s];
}

/* Places the bodies of one arm in the pose q, at rest. */
static void place_arm(struct tp_body *body, enum tp_hand hand, const double q[TP_ARM_DOF])
{
    struct arm *arm = &body->arm[hand];
    struct tp_arm_pose pose;
    tp_arm_fk(&body->sk, hand, q, &pose);
    for (int s = 0; s < TP_SEGMENT_COUNT; s++) {
        double offset[3], com[3];
        tp_rot_apply(pose.rotation[s], arm->proximal_local_m[s], offset);
        const double *joint = joint_point(&pose, s);
        for (int k = 0; k < 3; k++)
            com[k] = joint[k] - offset[k];
        dMatrix3 r;
        to_ode_rotation(pose.rotation[s], r);
        dBodySetPosition(arm->segment[s], com[0], com[1], com[2]);
        dBodySetRotation(arm->segment[s], r);
        dBodySetLinearVel(arm->segment[s], 0, 0, 0);
        dBodySetAngularVel(arm->segment[s], 0, 0, 0);
        dBodySetForce(arm->segment[s], 0, 0, 0);
        dBodySetTorque(arm->segment[s], 0, 0, 0);
    }
}

static dJointID universal(dWorldID world, dBodyID child, dBodyID parent, const double anchor[3],
                          const double child_axis[3], const double parent_axis[3])
{
    dJointID j = dJointCreateUniversal(world, 0);
    dJointAttach(j, child, parent);
    dJointSetUniversalAnchor(j, anchor[0], anchor[1], anchor[2]);
    dJointSetUniversalAxis1(j, child_axis[0], child_axis[1], child_axis[2]);
    dJointSetUniversalAxis2(j, parent_axis[0], parent_axis[1], parent_axis[2]);
    return j;
}

static void connect_arm(struct tp_body *body, enum tp_hand hand, const double q[TP_ARM_DOF])
{
    struct arm *arm = &body->arm[hand];
    struct tp_arm_pose pose;
    tp_arm_fk(&body->sk, hand, q, &pose);
    dBodyID *seg = arm->segment;
    double axis[TP_SEGMENT_COUNT][3][3];
    for (int s = 0; s < TP_SEGMENT_COUNT; s++)
        for (int k = 0; k < 3; k++)
            column(pose.rotation[s], k, axis[s][k]);

    /* The shoulder is a ball joint on the torso, built with the torso facing
     * front (its frame then the world's). */
    arm->shoulder_ball = dJointCreateBall(body->world, 0);
    dJointAttach(arm->shoulder_ball, seg[TP_UPPER_ARM], body->torso);
    dJointSetBallAnchor(arm->shoulder_ball, pose.shoulder_m[0], pose.shoulder_m[1],
                        pose.shoulder_m[2]);
    /* The shoulder's torques go through an AMotor on the torso's axes (fixed
     * to its body 2, the torso); its Y, Z, X angles are read by decompose()
     * below. */
    arm->shoulder_motor = dJointCreateAMotor(body->world, 0);
    dJointAttach(arm->shoulder_motor, seg[TP_UPPER_ARM], body->torso);
    dJointSetAMotorMode(arm->shoulder_motor, dAMotorUser);
    dJointSetAMotorNumAxes(arm->shoulder_motor, 3);
    dJointSetAMotorAxis(arm->shoulder_motor, 0, 2, 1, 0, 0);
    dJointSetAMotorAxis(arm->shoulder_motor, 1, 2, 0, 1, 0);
    dJointSetAMotorAxis(arm->shoulder_motor, 2, 2, 0, 0, 1);

    arm->elbow = universal(body->world, seg[TP_FOREARM], seg[TP_UPPER_ARM], pose.elbow_m,
                           axis[TP_FOREARM][0], axis[TP_UPPER_ARM][1]);
    arm->wrist = universal(body->world, seg[TP_HAND], seg[TP_FOREARM], pose.wrist_m,
                           axis[TP_HAND][2], axis[TP_FOREARM][1]);
    arm->grip = universal(body->world, seg[TP_STICK], seg[TP_HAND], pose.fulcrum_m,
                          axis[TP_STICK][2], axis[TP_HAND][1]);
}

static dBodyID create_segment(struct tp_body *body, const struct arm *arm, int s)
{
    dBodyID b = dBodyCreate(body->world);
    const double *i = arm->inertia_local[s];
    dMass mass;
    dMassSetParameters(&mass, body->sk.segment[s].mass_kg, 0, 0, 0, i[0], i[4], i[8], i[1],
                       i[2], i[5]);
    dBodySetMass(b, &mass);
    return b;
}

/* ODE is initialised once for the process, whichever thread first makes a
 * body: its initialisation count is not safe to change from several threads,
 * and bodies are made and freed on different threads by the daemon. */
static pthread_once_t ode_initialised = PTHREAD_ONCE_INIT;

static void initialise_ode(void)
{
    dInitODE2(0);
}

static struct tp_body *create_world(const struct tp_skeleton *sk)
{
    pthread_once(&ode_initialised, initialise_ode);
    if (!dAllocateODEDataForThread(dAllocateMaskAll))
        return NULL;
    struct tp_body *body = calloc(1, sizeof *body);
    if (!body)
        return NULL;
    body->sk = *sk;
    body->world = dWorldCreate();
    /* each world its own threading implementation: ODE's shared default one
     * breaks when two threads step two worlds at once */
    body->threading = dThreadingAllocateSelfThreadedImplementation();
    if (!body->threading) {
        dWorldDestroy(body->world);
        free(body);
        return NULL;
    }
    dWorldSetStepThreadingImplementation(
        body->world, dThreadingImplementationGetFunctions(body->threading), body->threading);
    dWorldSetGravity(body->world, 0, 0, -GRAVITY_MPS2);
    return body;
}

/* The torso facing front, at rest. */
static void place_torso(struct tp_body *body)
{
    dMatrix3 r;
    dRSetIdentity(r);
    dBodySetPosition(body->torso, body->seat_m[0], body->seat_m[1], body->seat_m[2]);
    dBodySetRotation(body->torso, r);
    dBodySetLinearVel(body->torso, 0, 0, 0);
    dBodySetAngularVel(body->torso, 0, 0, 0);
    dBodySetForce(body->torso, 0, 0, 0);
    dBodySetTorque(body->torso, 0, 0, 0);
}

/* The trunk of de Leva (1996) as one body with its centre of mass on the
 * hinge's axis (so gravity puts no load on the turn), at shoulder height:
 * only its inertia about the vertical axis matters to the hinge. */
static void create_torso(struct tp_body *body)
{
    const struct tp_skeleton *sk = &body->sk;
    body->seat_m[0] = sk->spine_m[0];
    body->seat_m[1] = sk->spine_m[1];
    body->seat_m[2] = sk->shoulder_m[TP_RIGHT][2];
    body->torso = dBodyCreate(body->world);
    double i_z = sk->trunk_inertia_z_kgm2;
    dMass mass;
    dMassSetParameters(&mass, sk->trunk_mass_kg, 0, 0, 0, i_z, i_z, i_z, 0, 0, 0);
    dBodySetMass(body->torso, &mass);
    place_torso(body);
    body->torso_hinge = dJointCreateHinge(body->world, 0);
    dJointAttach(body->torso_hinge, body->torso, 0);
    dJointSetHingeAnchor(body->torso_hinge, body->seat_m[0], body->seat_m[1], body->seat_m[2]);
    dJointSetHingeAxis(body->torso_hinge, 0, 0, 1);
    tp_body_set_torso_free(body, 0);
}

struct tp_body *tp_body_new(const struct tp_skeleton *sk, const double (*q)[TP_ARM_DOF])
{
    struct tp_body *body = create_world(sk);
    if (!body)
        return NULL;
    create_torso(body);
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        describe_arm(body, (enum tp_hand)h);
        for (int s = 0; s < TP_SEGMENT_COUNT; s++)
            body->arm[h].segment[s] = create_segment(body, &body->arm[h], s);
        place_arm(body, (enum tp_hand)h, q[h]);
        connect_arm(body, (enum tp_hand)h, q[h]);
    }
    return body;
}

struct tp_body *tp_body_new_free_mallet(const struct tp_skeleton *sk, const double tip_m[3])
{
    struct tp_body *body = create_world(sk);
    if (!body)
        return NULL;
    body->free_mallet = 1;
    describe_arm(body, TP_RIGHT);
    struct arm *arm = &body->arm[TP_RIGHT];
    dBodyID stick = create_segment(body, arm, TP_STICK);
    for (int s = 0; s < TP_SEGMENT_COUNT; s++)
        arm->segment[s] = stick;
    dBodySetPosition(stick, tip_m[0] - arm->tip_local_m[0], tip_m[1] - arm->tip_local_m[1],
                     tip_m[2] - arm->tip_local_m[2]);
    body->arm[TP_LEFT] = *arm;
    return body;
}

int tp_body_prepare_thread(void)
{
    pthread_once(&ode_initialised, initialise_ode);
    return dAllocateODEDataForThread(dAllocateMaskAll) ? 0 : -1;
}

void tp_body_free(struct tp_body *body)
{
    if (!body)
        return;
    dWorldSetStepThreadingImplementation(body->world, NULL, NULL);
    dThreadingFreeImplementation(body->threading);
    dWorldDestroy(body->world);
    free(body);
}

void tp_body_reset(struct tp_body *body, const double (*q)[TP_ARM_DOF])
{
    if (body->free_mallet)
        return;
    place_torso(body);
    for (int h = 0; h < TP_HAND_COUNT; h++)
        place_arm(body, (enum tp_hand)h, q[h]);
}

void tp_body_set_arm_enabled(struct tp_body *body, enum tp_hand hand, int enabled)
{
    if (body->free_mallet)
        return;
    /* the shoulder's joints too: ODE wakes every body jointed to an enabled
     * one, and the torso carries both arms */
    struct arm *arm = &body->arm[hand];
    if (enabled) {
        dJointEnable(arm->shoulder_ball);
        dJointEnable(arm->shoulder_motor);
    } else {
        dJointDisable(arm->shoulder_ball);
        dJointDisable(arm->shoulder_motor);
    }
    for (int s = 0; s < TP_SEGMENT_COUNT; s++) {
        dBodyID b = body->arm[hand].segment[s];
        if (enabled) {
            dBodyEnable(b);
        } else {
            dBodySetLinearVel(b, 0, 0, 0);
            dBodySetAngularVel(b, 0, 0, 0);
            dBodyDisable(b);
        }
    }
}

/* The torso's rotation (identity for a free mallet, which has none) and its
 * transpose. */
static void torso_rotation(const struct tp_body *body, double r[9], double rt[9])
{
    if (body->free_mallet) {
        static const double identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        memcpy(r, identity, sizeof identity);
    } else {
        from_ode_rotation(dBodyGetRotation(body->torso), r);
    }
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            rt[i * 3 + j] = r[j * 3 + i];
}

/* A world point in the torso's frame. */
static void point_in_torso(const struct tp_body *body, const double rt[9], const dReal *p,
                           double out[3])
{
    double d[3] = {p[0] - body->seat_m[0], p[1] - body->seat_m[1], p[2] - body->seat_m[2]};
    tp_rot_apply(rt, d, out);
    for (int k = 0; k < 3; k++)
        out[k] += body->seat_m[k];
}

/* The turn from the right-arm-space torso frame into a hand's swung frame
 * (Rz(-swing)); NULL when it is not swung. */
static const double *swing_rotation(const struct tp_body *body, enum tp_hand hand)
{
    return body->swung[hand] ? body->swing_turn[hand] : NULL;
}

/* A point of the right arm's space turned by r about the vertical through
 * the right shoulder. */
static void swing_point(const struct tp_body *body, const double r[9], double p[3])
{
    const double *o = body->sk.shoulder_m[TP_RIGHT];
    double d[3] = {p[0] - o[0], p[1] - o[1], p[2] - o[2]};
    tp_rot_apply(r, d, p);
    for (int k = 0; k < 3; k++)
        p[k] += o[k];
}

/* One segment's frame turned into the hand's swung frame by r, its angular
 * velocity made relative to that frame (turning at rate_rps about z). */
static void swing_segment(const struct tp_body *body, const double r[9], double rate_rps,
                          struct frame *f)
{
    double m[9];
    tp_rot_mul(r, f->rotation, m);
    memcpy(f->rotation, m, sizeof m);
    rotate_tensor(r, f->inertia, m);
    memcpy(f->inertia, m, sizeof m);
    swing_point(body, r, f->position_m);
    swing_point(body, r, f->proximal_m);
    double w[3];
    tp_rot_apply(r, f->angular_rps, w);
    w[2] -= rate_rps;
    copy3(f->angular_rps, w);
}

/* The segments of one arm in the torso's frame (or the hand's swung frame),
 * right arm's space, their angular velocities relative to that frame's. */
static void read_frames(const struct tp_body *body, enum tp_hand hand,
                        struct frame f[TP_SEGMENT_COUNT])
{
    const struct arm *arm = &body->arm[hand];
    double r[9], rt[9], torso_w[3] = {0, 0, 0};
    torso_rotation(body, r, rt);
    if (!body->free_mallet)
        copy3(torso_w, dBodyGetAngularVel(body->torso));
    for (int s = 0; s < TP_SEGMENT_COUNT; s++) {
        dBodyID b = arm->segment[s];
        double world[9], w[3];
        from_ode_rotation(dBodyGetRotation(b), world);
        tp_rot_mul(rt, world, f[s].rotation);
        point_in_torso(body, rt, dBodyGetPosition(b), f[s].position_m);
        const dReal *aw = dBodyGetAngularVel(b);
        for (int k = 0; k < 3; k++)
            w[k] = aw[k] - torso_w[k];
        tp_rot_apply(rt, w, f[s].angular_rps);
        double offset[3];
        tp_rot_apply(f[s].rotation, arm->proximal_local_m[s], offset);
        for (int k = 0; k < 3; k++)
            f[s].proximal_m[k] = f[s].position_m[k] + offset[k];
        rotate_tensor(f[s].rotation, arm->inertia_local[s], f[s].inertia);
        f[s].mass_kg = body->sk.segment[s].mass_kg;
        if (hand == TP_LEFT) {
            mirror_matrix(f[s].rotation);
            mirror_matrix(f[s].inertia);
            mirror_point(f[s].position_m);
            mirror_point(f[s].proximal_m);
            mirror_pseudovector(f[s].angular_rps);
        }
    }
    const double *swing = swing_rotation(body, hand);
    if (swing)
        for (int s = 0; s < TP_SEGMENT_COUNT; s++)
            swing_segment(body, swing, body->swing_rps[hand], &f[s]);
}

/* R_a^T R_b */
static void relative(const double a[9], const double b[9], double out[9])
{
    double at[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            at[i * 3 + j] = a[j * 3 + i];
    tp_rot_mul(at, b, out);
}

/* Joint angles (right-arm space) by the decomposition of tp_arm_fk's chain:
 * shoulder Ry Rz Rx, elbow Ry Rx, wrist and grip Ry Rz. */
static void decompose(const struct frame f[TP_SEGMENT_COUNT], double q[TP_ARM_DOF])
{
    const double *u = f[TP_UPPER_ARM].rotation;
    const int shoulder_axes[3] = {tp_arm_dof_axis(TP_SHOULDER_Y),
                                  tp_arm_dof_axis(TP_SHOULDER_Z),
                                  tp_arm_dof_axis(TP_SHOULDER_X)};
    tp_rot_euler(u, shoulder_axes, q + TP_SHOULDER_Y);
    double m[9];
    relative(u, f[TP_FOREARM].rotation, m);
    q[TP_ELBOW_FLEX] = atan2(-m[6], m[0]);
    q[TP_FOREARM_ROLL] = atan2(-m[5], m[4]);
    relative(f[TP_FOREARM].rotation, f[TP_HAND].rotation, m);
    q[TP_WRIST_FLEX] = atan2(m[2], m[8]);
    q[TP_WRIST_DEV] = atan2(m[3], m[4]);
    relative(f[TP_HAND].rotation, f[TP_STICK].rotation, m);
    q[TP_GRIP_Y] = atan2(m[2], m[8]);
    q[TP_GRIP_Z] = atan2(m[3], m[4]);
}

/* The world axis of every degree of freedom (right-arm space) and the
 * segment each one turns (the first of its distal chain). */

static void dof_axes(const struct frame f[TP_SEGMENT_COUNT], double axis[TP_ARM_DOF][3])
{
    for (int k = 0; k < 3; k++) {
        axis[TP_SHOULDER_Z][k] = k == 2;
        axis[TP_SHOULDER_Y][k] = k == 1;
        axis[TP_SHOULDER_X][k] = k == 0;
    }
    column(f[TP_UPPER_ARM].rotation, 1, axis[TP_ELBOW_FLEX]);
    column(f[TP_FOREARM].rotation, 0, axis[TP_FOREARM_ROLL]);
    column(f[TP_FOREARM].rotation, 1, axis[TP_WRIST_FLEX]);
    column(f[TP_HAND].rotation, 2, axis[TP_WRIST_DEV]);
    column(f[TP_HAND].rotation, 1, axis[TP_GRIP_Y]);
    column(f[TP_STICK].rotation, 2, axis[TP_GRIP_Z]);
}

static void joint_rates(const struct frame f[TP_SEGMENT_COUNT], double axis[TP_ARM_DOF][3],
                        double rate[TP_ARM_DOF])
{
    for (int d = TP_SHOULDER_Y; d <= TP_SHOULDER_X; d++)
        rate[d] = dot3(f[TP_UPPER_ARM].angular_rps, axis[d]);
    for (int d = TP_ELBOW_FLEX; d < TP_ARM_DOF; d++) {
        int s = tp_arm_dof_segment((enum tp_arm_dof)d);
        double rel[3];
        for (int k = 0; k < 3; k++)
            rel[k] = f[s].angular_rps[k] - f[s - 1].angular_rps[k];
        rate[d] = dot3(rel, axis[d]);
    }
}

/* The acceleration of point `to` of a rigid segment turning at w with
 * angular acceleration alpha, from that of its point `from`. */
static void rigid_acceleration(const double w[3], const double alpha[3], const double from[3],
                               const double to[3], const double from_acc[3], double out[3])
{
    double r[3] = {to[0] - from[0], to[1] - from[1], to[2] - from[2]};
    double ar[3], wr[3], wwr[3];
    cross3(alpha, r, ar);
    cross3(w, r, wr);
    cross3(w, wr, wwr);
    for (int i = 0; i < 3; i++)
        out[i] = from_acc[i] + ar[i] + wwr[i];
}

/* A distal chain's composite rigid body about a reference point o: mass,
 * first moment h = sum m_s (c_s - o) and inertia about o,
 * sum I_s - m_s [c_s - o]x^2. */
struct composite {
    double mass_kg, moment_kgm[3], inertia[9];
};

static void composites(const struct frame f[TP_SEGMENT_COUNT], const double origin[3],
                       struct composite out[TP_SEGMENT_COUNT])
{
    struct composite sum = {0, {0, 0, 0}, {0, 0, 0, 0, 0, 0, 0, 0, 0}};
    for (int s = TP_SEGMENT_COUNT - 1; s >= 0; s--) {
        double m = f[s].mass_kg, c[3];
        for (int k = 0; k < 3; k++) {
            c[k] = f[s].position_m[k] - origin[k];
            sum.moment_kgm[k] += m * c[k];
        }
        double cc = dot3(c, c);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                sum.inertia[i * 3 + j] +=
                    f[s].inertia[i * 3 + j] + m * ((i == j ? cc : 0.0) - c[i] * c[j]);
        sum.mass_kg += m;
        out[s] = sum;
    }
}

/* The joint-space mass matrix of the arm (coupling included) and the
 * generalized gravity force on each axis, by the composite rigid body
 * algorithm: axis d is the unit twist (a_d, p_d x a_d) about the reference
 * point (p_d its pivot); the chain distal to it, a composite body, then has
 * linear momentum P_d = m v_d + a_d x h and angular momentum L_d = I a_d +
 * h x v_d, and M_ij = a_i . L_j + v_i . P_j for i <= j (the chain distal to
 * j moves with both axes). Gravity's virtual work is m g . (a_d x (c - p_d))
 * over that chain. */
static void chain_loads(const struct frame f[TP_SEGMENT_COUNT], double axis[TP_ARM_DOF][3],
                        double mass[TP_ARM_DOF][TP_ARM_DOF], double gravity[TP_ARM_DOF])
{
    const double *origin = f[TP_UPPER_ARM].proximal_m;
    struct composite chain[TP_SEGMENT_COUNT];
    composites(f, origin, chain);
    double twist_linear[TP_ARM_DOF][3], momentum[TP_ARM_DOF][3], angular[TP_ARM_DOF][3];
    for (int d = 0; d < TP_ARM_DOF; d++) {
        int segment = tp_arm_dof_segment((enum tp_arm_dof)d);
        const struct composite *c = &chain[segment];
        const double *pivot = f[segment].proximal_m;
        double p[3] = {pivot[0] - origin[0], pivot[1] - origin[1], pivot[2] - origin[2]};
        double turn[3], lever[3], offset[3];
        cross3(p, axis[d], twist_linear[d]);
        cross3(axis[d], c->moment_kgm, turn);
        tp_rot_apply(c->inertia, axis[d], angular[d]);
        cross3(c->moment_kgm, twist_linear[d], lever);
        for (int k = 0; k < 3; k++) {
            momentum[d][k] = c->mass_kg * twist_linear[d][k] + turn[k];
            angular[d][k] += lever[k];
            offset[k] = c->moment_kgm[k] - c->mass_kg * p[k];
        }
        gravity[d] = -GRAVITY_MPS2 * (axis[d][0] * offset[1] - axis[d][1] * offset[0]);
    }
    for (int i = 0; i < TP_ARM_DOF; i++)
        for (int j = i; j < TP_ARM_DOF; j++)
            mass[i][j] = mass[j][i] =
                dot3(axis[i], angular[j]) + dot3(twist_linear[i], momentum[j]);
}

/* The torso's turn as the arm feels it, in the arm's frame (right arm's
 * space): its angular velocity and acceleration, and a point of its axis;
 * and the turn of the shoulder's axes (the torso's, plus the arm's swing). */
struct turning_frame {
    double angular_rps[3], acceleration_rps2[3], axis_m[3];
    double axes_rps[3], axes_rps2[3];
};

/* The generalized velocity-product forces (Coriolis, centrifugal,
 * gyroscopic) c(q, q') of M q'' + c = tau + G: the virtual power of the
 * segments' accelerations at q'' = 0. Frame k turns with w_k = sum_{j<=k}
 * q'_j a_j; its axis a_k, fixed in frame k-1, turns at w_{k-1} x a_k (the
 * shoulder's world axes do not turn), so the
 * frames' angular accelerations are sum_j q'_j (w_{j-1} x a_j); points follow
 * a(P) = a(P0) + alpha x r + w x (w x r) along the chain. */
static void velocity_forces(const struct frame f[TP_SEGMENT_COUNT], double axis[TP_ARM_DOF][3],
                            const double rate[TP_ARM_DOF], const struct turning_frame *base,
                            double out[TP_ARM_DOF])
{
    static const int last_dof[TP_SEGMENT_COUNT] = {TP_SHOULDER_X, TP_FOREARM_ROLL, TP_WRIST_DEV,
                                                   TP_GRIP_Z};
    double w[3], alpha[3];
    copy3(w, base->axes_rps);
    copy3(alpha, base->axes_rps2);
    double seg_w[TP_SEGMENT_COUNT][3], seg_alpha[TP_SEGMENT_COUNT][3];
    for (int k = 0, s = 0; k < TP_ARM_DOF; k++) {
        double turn[3];
        /* the shoulder's axes are the torso's (or the swung frame's), turning
         * with it */
        cross3(k > TP_SHOULDER_X ? w : base->axes_rps, axis[k], turn);
        for (int i = 0; i < 3; i++) {
            alpha[i] += rate[k] * turn[i];
            w[i] += rate[k] * axis[k][i];
        }
        if (k == last_dof[s]) {
            copy3(seg_w[s], w);
            copy3(seg_alpha[s], alpha);
            s++;
        }
    }
    double pivot_acc[3], com_acc[TP_SEGMENT_COUNT][3], still[3] = {0, 0, 0};
    rigid_acceleration(base->angular_rps, base->acceleration_rps2, base->axis_m,
                       f[TP_UPPER_ARM].proximal_m, still, pivot_acc);
    for (int s = 0; s < TP_SEGMENT_COUNT; s++) {
        if (s > 0)
            rigid_acceleration(seg_w[s - 1], seg_alpha[s - 1], f[s - 1].proximal_m,
                               f[s].proximal_m, pivot_acc, pivot_acc);
        rigid_acceleration(seg_w[s], seg_alpha[s], f[s].proximal_m, f[s].position_m, pivot_acc,
                           com_acc[s]);
    }
    /* each segment's inertial force m a and moment I alpha + w x I w, summed
     * over the chain distal to it (the moment about the shoulder o) */
    const double *origin = f[TP_UPPER_ARM].proximal_m;
    double force[TP_SEGMENT_COUNT][3], moment[TP_SEGMENT_COUNT][3];
    double force_sum[3] = {0, 0, 0}, moment_sum[3] = {0, 0, 0};
    for (int s = TP_SEGMENT_COUNT - 1; s >= 0; s--) {
        double iw[3], gyro[3], own[3], lever[3], c[3], inertial[3];
        tp_rot_apply(f[s].inertia, seg_w[s], iw);
        tp_rot_apply(f[s].inertia, seg_alpha[s], own);
        cross3(seg_w[s], iw, gyro);
        for (int i = 0; i < 3; i++) {
            inertial[i] = f[s].mass_kg * com_acc[s][i];
            force_sum[i] += inertial[i];
            c[i] = f[s].position_m[i] - origin[i];
        }
        cross3(c, inertial, lever);
        for (int i = 0; i < 3; i++)
            moment_sum[i] += own[i] + gyro[i] + lever[i];
        copy3(force[s], force_sum);
        copy3(moment[s], moment_sum);
    }
    /* the virtual power of the chain's wrench about the pivot p_d on axis d */
    for (int d = 0; d < TP_ARM_DOF; d++) {
        int s = tp_arm_dof_segment((enum tp_arm_dof)d);
        double p[3], lever[3];
        for (int i = 0; i < 3; i++)
            p[i] = f[s].proximal_m[i] - origin[i];
        cross3(p, force[s], lever);
        out[d] = axis[d][0] * (moment[s][0] - lever[0]) +
                 axis[d][1] * (moment[s][1] - lever[1]) +
                 axis[d][2] * (moment[s][2] - lever[2]);
    }
}

static const double dof_mirror_sign[TP_ARM_DOF] = {1, -1, -1, 1, -1, 1, -1, 1, -1};

void tp_body_read_angles(const struct tp_body *body, enum tp_hand hand,
                         double angle_rad[TP_ARM_DOF])
{
    struct frame f[TP_SEGMENT_COUNT];
    double r[9], rt[9];
    torso_rotation(body, r, rt);
    const double *swing = swing_rotation(body, hand);
    for (int s = 0; s < TP_SEGMENT_COUNT; s++) {
        double world[9];
        from_ode_rotation(dBodyGetRotation(body->arm[hand].segment[s]), world);
        tp_rot_mul(rt, world, f[s].rotation);
        if (hand == TP_LEFT)
            mirror_matrix(f[s].rotation);
        if (swing)
            tp_rot_mul(swing, f[s].rotation, f[s].rotation);
    }
    decompose(f, angle_rad);
    if (hand == TP_LEFT)
        tp_arm_mirror(angle_rad, angle_rad);
}

void tp_body_read(const struct tp_body *body, enum tp_hand hand, struct tp_arm_state *out)
{
    struct frame f[TP_SEGMENT_COUNT];
    double(*axis)[3] = out->axis;
    read_frames(body, hand, f);
    decompose(f, out->angle_rad);
    dof_axes(f, axis);
    joint_rates(f, axis, out->velocity_rps);
    chain_loads(f, axis, out->mass_matrix, out->gravity_nm);
    struct turning_frame base;
    memset(&base, 0, sizeof base);
    copy3(base.axis_m, body->seat_m);
    if (!body->free_mallet) {
        base.angular_rps[2] = dJointGetHingeAngleRate(body->torso_hinge);
        base.acceleration_rps2[2] = body->torso_acceleration_rps2;
    }
    if (hand == TP_LEFT) {
        mirror_pseudovector(base.angular_rps);
        mirror_pseudovector(base.acceleration_rps2);
        mirror_point(base.axis_m);
    }
    copy3(base.axes_rps, base.angular_rps);
    copy3(base.axes_rps2, base.acceleration_rps2);
    const double *swing = swing_rotation(body, hand);
    if (swing) {
        swing_point(body, swing, base.axis_m);
        base.axes_rps[2] += body->swing_rps[hand];
        base.axes_rps2[2] += body->swing_rps2[hand];
    }
    velocity_forces(f, axis, out->velocity_rps, &base, out->velocity_nm);
    if (hand == TP_LEFT) {
        tp_arm_mirror(out->velocity_nm, out->velocity_nm);
        tp_arm_mirror(out->angle_rad, out->angle_rad);
        tp_arm_mirror(out->velocity_rps, out->velocity_rps);
        tp_arm_mirror(out->gravity_nm, out->gravity_nm);
        for (int i = 0; i < TP_ARM_DOF; i++)
            for (int j = 0; j < TP_ARM_DOF; j++)
                out->mass_matrix[i][j] *= dof_mirror_sign[i] * dof_mirror_sign[j];
    }
    for (int d = 0; d < TP_ARM_DOF; d++)
        out->inertia_kgm2[d] = out->mass_matrix[d][d];
}

/* World torques on each segment from its proximal joint (right-arm space). */
static void joint_torques(const double axis[TP_ARM_DOF][3], const double torque[TP_ARM_DOF],
                          double out[TP_SEGMENT_COUNT][3])
{
    for (int k = 0; k < 3; k++) {
        out[TP_UPPER_ARM][k] = torque[TP_SHOULDER_Z] * axis[TP_SHOULDER_Z][k] +
                               torque[TP_SHOULDER_Y] * axis[TP_SHOULDER_Y][k] +
                               torque[TP_SHOULDER_X] * axis[TP_SHOULDER_X][k];
        out[TP_FOREARM][k] = torque[TP_ELBOW_FLEX] * axis[TP_ELBOW_FLEX][k] +
                             torque[TP_FOREARM_ROLL] * axis[TP_FOREARM_ROLL][k];
        out[TP_HAND][k] = torque[TP_WRIST_FLEX] * axis[TP_WRIST_FLEX][k] +
                          torque[TP_WRIST_DEV] * axis[TP_WRIST_DEV][k];
        out[TP_STICK][k] =
            torque[TP_GRIP_Y] * axis[TP_GRIP_Y][k] + torque[TP_GRIP_Z] * axis[TP_GRIP_Z][k];
    }
}

static void add_universal(dJointID j, const double tau_child[3])
{
    dVector3 a1, a2;
    dJointGetUniversalAxis1(j, a1);
    dJointGetUniversalAxis2(j, a2);
    double b1[3] = {a1[0], a1[1], a1[2]}, b2[3] = {a2[0], a2[1], a2[2]};
    dJointAddUniversalTorques(j, dot3(tau_child, b1), dot3(tau_child, b2));
}

void tp_body_apply(struct tp_body *body, enum tp_hand hand, const struct tp_arm_state *state,
                   const double torque_nm[TP_ARM_DOF])
{
    if (body->free_mallet)
        return;
    double torque[TP_ARM_DOF], tau[TP_SEGMENT_COUNT][3];
    memcpy(torque, torque_nm, sizeof torque);
    if (hand == TP_LEFT)
        tp_arm_mirror(torque, torque);
    joint_torques((const double(*)[3])state->axis, torque, tau);
    const double *swing = swing_rotation(body, hand);
    if (swing) {
        /* back from the swung frame: its transpose, Rz(+swing) */
        double back[9];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                back[i * 3 + j] = swing[j * 3 + i];
        for (int s = 0; s < TP_SEGMENT_COUNT; s++)
            tp_rot_apply(back, tau[s], tau[s]);
    }
    if (hand == TP_LEFT)
        for (int s = 0; s < TP_SEGMENT_COUNT; s++)
            mirror_pseudovector(tau[s]);

    struct arm *arm = &body->arm[hand];
    /* the AMotor's body 1 is the upper arm: it receives +tau, on the torso's
     * axes; the universals' axes are read in world */
    const double *t = tau[TP_UPPER_ARM];
    dJointAddAMotorTorques(arm->shoulder_motor, t[0], t[1], t[2]);
    double r[9], rt[9];
    torso_rotation(body, r, rt);
    for (int s = TP_FOREARM; s < TP_SEGMENT_COUNT; s++)
        tp_rot_apply(r, tau[s], tau[s]);
    add_universal(arm->elbow, tau[TP_FOREARM]);
    add_universal(arm->wrist, tau[TP_HAND]);
    add_universal(arm->grip, tau[TP_STICK]);
}

void tp_body_step(struct tp_body *body, double step_s)
{
    dWorldStep(body->world, step_s);
}

void tp_body_tip(const struct tp_body *body, enum tp_hand hand, double tip_m[3],
                 double velocity_mps[3])
{
    const struct arm *arm = &body->arm[hand];
    dBodyID stick = arm->segment[TP_STICK];
    const double *l = arm->tip_local_m;
    dVector3 p, v;
    dBodyGetRelPointPos(stick, l[0], l[1], l[2], p);
    dBodyGetRelPointVel(stick, l[0], l[1], l[2], v);
    for (int k = 0; k < 3; k++) {
        tip_m[k] = p[k];
        if (velocity_mps)
            velocity_mps[k] = v[k];
    }
}

void tp_body_pose(const struct tp_body *body, enum tp_hand hand, struct tp_arm_pose *pose)
{
    const struct arm *arm = &body->arm[hand];
    double *points[TP_SEGMENT_COUNT] = {pose->shoulder_m, pose->elbow_m, pose->wrist_m,
                                        pose->fulcrum_m};
    for (int s = 0; s < TP_SEGMENT_COUNT; s++) {
        dBodyID b = arm->segment[s];
        const double *l = arm->proximal_local_m[s];
        dVector3 p;
        dBodyGetRelPointPos(b, l[0], l[1], l[2], p);
        copy3(points[s], p);
        from_ode_rotation(dBodyGetRotation(b), pose->rotation[s]);
    }
    tp_body_tip(body, hand, pose->tip_m, NULL);
}

static double norm3(const dReal *v)
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

void tp_body_max_speed(const struct tp_body *body, double *linear_mps, double *angular_rps)
{
    double linear = 0, angular = 0;
    for (int h = 0; h < TP_HAND_COUNT; h++)
        for (int s = 0; s < TP_SEGMENT_COUNT; s++) {
            dBodyID b = body->arm[h].segment[s];
            double v = norm3(dBodyGetLinearVel(b)), w = norm3(dBodyGetAngularVel(b));
            const dReal *p = dBodyGetPosition(b);
            if (!isfinite(v) || !isfinite(w) || !isfinite(p[0] + p[1] + p[2])) {
                *linear_mps = *angular_rps = INFINITY;
                return;
            }
            linear = fmax(linear, v);
            angular = fmax(angular, w);
        }
    if (!body->free_mallet && !isfinite(dJointGetHingeAngle(body->torso_hinge))) {
        *linear_mps = *angular_rps = INFINITY;
        return;
    }
    *linear_mps = linear;
    *angular_rps = angular;
}

void tp_body_read_torso(const struct tp_body *body, struct tp_torso_state *out)
{
    out->yaw_rad = out->rate_rps = 0.0;
    out->inertia_kgm2 = body->sk.trunk_inertia_z_kgm2;
    if (body->free_mallet)
        return;
    out->yaw_rad = dJointGetHingeAngle(body->torso_hinge);
    out->rate_rps = dJointGetHingeAngleRate(body->torso_hinge);
    /* each enabled segment's inertia about the vertical axis through the
     * seat: its own I_zz and m d^2 (the arms turn with the torso) */
    for (int h = 0; h < TP_HAND_COUNT; h++)
        for (int s = 0; s < TP_SEGMENT_COUNT; s++) {
            dBodyID b = body->arm[h].segment[s];
            if (!dBodyIsEnabled(b))
                continue;
            double r[9], world[9];
            from_ode_rotation(dBodyGetRotation(b), r);
            rotate_tensor(r, body->arm[h].inertia_local[s], world);
            const dReal *p = dBodyGetPosition(b);
            double dx = p[0] - body->seat_m[0], dy = p[1] - body->seat_m[1];
            out->inertia_kgm2 += world[8] + body->sk.segment[s].mass_kg * (dx * dx + dy * dy);
        }
}

void tp_body_set_torso_free(struct tp_body *body, int free)
{
    if (body->free_mallet)
        return;
    /* locked: the hinge's stops both at facing front */
    double stop = free ? dInfinity : 0.0;
    dJointSetHingeParam(body->torso_hinge, dParamLoStop, -stop);
    dJointSetHingeParam(body->torso_hinge, dParamHiStop, stop);
}

void tp_body_set_torso_acceleration(struct tp_body *body, double acceleration_rps2)
{
    body->torso_acceleration_rps2 = acceleration_rps2;
}

void tp_body_set_swing(struct tp_body *body, enum tp_hand hand, double yaw_rad, double rate_rps,
                       double acceleration_rps2)
{
    if (hand != TP_LEFT && hand != TP_RIGHT)
        return;
    body->swing_rad[hand] = yaw_rad;
    body->swing_rps[hand] = rate_rps;
    body->swing_rps2[hand] = acceleration_rps2;
    body->swung[hand] = yaw_rad != 0.0 || rate_rps != 0.0;
    if (body->swung[hand])
        tp_rot_axis(2, -yaw_rad, body->swing_turn[hand]);
}

void tp_body_apply_torso(struct tp_body *body, double torque_nm)
{
    if (!body->free_mallet)
        dJointAddHingeTorque(body->torso_hinge, torque_nm);
}

dWorldID tp_body_world(const struct tp_body *body)
{
    return body->world;
}

dBodyID tp_body_stick(const struct tp_body *body, enum tp_hand hand)
{
    return body->arm[hand].segment[TP_STICK];
}
