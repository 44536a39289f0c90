/* gen-gestures.c — generates the synthetic gesture database (the paper's
 * section 2 motion-capture database of single-beat units, which is not
 * public).
 *
 * In: nothing but the output directory (gen-gestures DIR [-v]). Out: DIR/
 * index.tsv and one BVH file per unit: 3 performers x 2 grips x 6 variations
 * (the paper's five and the roll stroke) x 3 locations = 108 right-hand
 * strokes at 240 Hz, each from about one beat before its impact to half a
 * beat after, mf: the five at the performer's tempo, the roll stroke at
 * ROLL_TEMPO_BPM, one hand's beat in a single-stroke roll.
 *
 * A kinematic model of a player: the designed stick-tip path of
 * stroke_model.h, aimed at the beating spot, solved frame by frame into the
 * joint angles of skeleton.h by tp_arm_ik_tip, the grip choosing which joints
 * move (mobility weights and rest posture) and each performer adding style
 * (preparation scale, timing skew, rest posture). The left arm holds its
 * ready pose. Deterministic: no randomness, fixed number formatting.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "bvh.h"
#include "skeleton.h"
#include "stroke_model.h"
#include "typology.h"

#define FRAME_RATE_HZ 240.0
#define DEG (180.0 / M_PI)
/* Largest tip error the inverse kinematics may leave near the impact (within
 * IMPACT_WINDOW_S of it) and elsewhere, m. Near the impact the path must be
 * met (the physics needs the aimed depth); in the preparation a joint limit
 * may leave the tip a little short of its designed height. */
#define MAX_IMPACT_ERROR_M 5e-4
#define MAX_TIP_ERROR_M 0.015
#define IMPACT_WINDOW_S 0.03
/* The units keep this far inside the skeleton's joint limits, rad: a joint
 * held at a limit and leaving it makes a kink that the planner's cubic
 * interpolation overshoots by a fraction of a degree. */
#define LIMIT_INSET_RAD (1.0 * M_PI / 180.0)

struct performer_spec {
    const char *name;
    double height_m, mass_kg, tempo_bpm;
    struct tp_stroke_style style;
    double elbow_rest_rad;    /* added to the grip's rest elbow flexion */
    double shoulder_rest_rad; /* the rest upper arm swung this much further out */
};

/* Three performers of different build and style (heights and masses chosen
 * around de Leva's 1.741 m, 73 kg reference; tempi like the paper's "various
 * tempi"). The shortest prepares lowest: the mallet, the same for all, is
 * longer for her arm. */
static const struct performer_spec performers[] = {
    {"anna", 1.62, 58.0, 72.0, {0.85, 0.00}, 0.10, 0.00},
    {"boris", 1.76, 74.0, 90.0, {1.00, 0.08}, 0.00, 0.08},
    {"carl", 1.88, 90.0, 108.0, {1.08, 0.15}, -0.10, 0.15},
};
#define PERFORMER_COUNT (int)(sizeof performers / sizeof performers[0])

/* The tempo a roll stroke is captured at, bpm: each hand strikes 4 times a
 * second, a roll of 8 strokes per second, mid-range for the timpani
 * (estimate: 6-8 strokes/s on a 32-inch drum, 9-12 on a 23-inch). */
#define ROLL_TEMPO_BPM 240.0

static double unit_tempo_bpm(const struct performer_spec *spec, enum tp_variation variation)
{
    return variation == TP_ROLL ? ROLL_TEMPO_BPM : spec->tempo_bpm;
}

/* Ready height of the felt ball's bottom above the head, m (estimate). */
static const double ready_height_m[TP_GRIP_COUNT] = {[TP_GERMAN] = 0.07, [TP_FRENCH] = 0.08};

/* Rest posture of the right arm (rad, skeleton.h order), the posture the
 * inverse kinematics is drawn to. German: the upper arm hanging, the elbow
 * 17 deg out and bent about 100 deg, the forearm pronated 76 deg and the
 * wrist flexed, so that the palm faces down and the stick slopes down to the
 * head (the forearm's inside facing the head). French: the upper arm 6 deg
 * behind hanging and 9 deg out, turned in a little, the elbow bent 80 deg,
 * thumbs up (roll about -95 deg), the mallet tipped down in the fingers and
 * the wrist's ulnar deviation. Found by hand so that the ready pose and the
 * strokes stay inside the joint limits of skeleton.h for all three
 * performers, the French upper arm as near vertical as standing where the
 * arm reaches the head's centre allows. */
static const double rest_posture[TP_GRIP_COUNT][TP_ARM_DOF] = {
    [TP_GERMAN] = {-1.62, -0.30, 0.20, 1.70, -0.25, -0.65, 0.10, -0.30, 0.08},
    [TP_FRENCH] = {-1.68, -0.15, 0.25, 1.40, -1.65, 0.0, -0.15, 0.0, -0.20},
};

/* Which joints move, as relative mobility weights of tp_arm_ik_tip (server/doc/sources.md,
 * Bouenard ENACTIVE 2008). German: the shoulder nearly held (its measured
 * ranges are 8, 3, 12 deg), the elbow held back so that forearm roll and
 * wrist share the stroke. French: the elbow first, then the wrist's
 * deviation and the fingers (thumbs up turns both horizontal, so they lift
 * the mallet), the shoulder moving some (measured 27, 22, 22 deg) but
 * hardly its elevation, which keeps the upper arm near vertical. */
static const double grip_mobility[TP_GRIP_COUNT][TP_ARM_DOF] = {
    [TP_GERMAN] = {0.02, 0.02, 0.02, 0.08, 1.0, 1.0, 0.2, 0.5, 0.05},
    [TP_FRENCH] = {0.2, 0.3, 0.2, 1.0, 0.08, 0.2, 0.6, 0.05, 0.4},
};
/* Pull towards the rest posture in the inverse kinematics (m^2 per rad^2). */
#define REST_PULL 0.02

/* How much more the vertical accent frees the shoulder and the elbow, by
 * grip (the German grip holds them back otherwise). */
static const double vertical_shoulder_gain[TP_GRIP_COUNT] = {
    [TP_GERMAN] = 6.0, [TP_FRENCH] = 2.0};
static const double vertical_elbow_gain[TP_GRIP_COUNT] = {[TP_GERMAN] = 4.0, [TP_FRENCH] = 0.5};

/* The joints' mobility for a variation, engagement 0 (at the ready pose) to
 * 1 (in the stroke): the vertical accent descends steeply with more elbow
 * and shoulder. */
static void mobility_for(enum tp_grip grip, enum tp_variation variation, double engagement,
                         double mobility[TP_ARM_DOF])
{
    memcpy(mobility, grip_mobility[grip], sizeof grip_mobility[grip]);
    if (variation == TP_VERTICAL_ACCENT) {
        for (int i = TP_SHOULDER_Y; i <= TP_SHOULDER_X; i++)
            mobility[i] *= 1.0 + vertical_shoulder_gain[grip] * engagement;
        mobility[TP_ELBOW_FLEX] *= 1.0 + vertical_elbow_gain[grip] * engagement;
    }
}

static void rest_for(const struct performer_spec *p, enum tp_grip grip, double rest[TP_ARM_DOF])
{
    memcpy(rest, rest_posture[grip], sizeof rest_posture[grip]);
    rest[TP_ELBOW_FLEX] += p->elbow_rest_rad;
    rest[TP_SHOULDER_Z] -= p->shoulder_rest_rad;
}

/* Every joint takes at least this share of the final, exact correction. */
#define MOBILITY_FLOOR 0.02
/* Iterations of the styled solve (warm-started, it converges in a few) and
 * of the exact corrections. */
#define STYLED_ITERATIONS 60
#define EXACT_ITERATIONS 40

/* Solves one frame. The styled posture (in/out) follows the grip's style: its
 * mobility, pulled towards its rest posture, so that it is a smooth function
 * of the target alone. q gets the styled posture corrected exactly onto the
 * target, every joint helping a little, and where a joint limit still leaves
 * the tip short, every joint freely from there. Returns the remaining tip error, m. */
static double solve_frame(const struct tp_skeleton *sk, const double target[3],
                          const double mobility[TP_ARM_DOF], const double rest[TP_ARM_DOF],
                          double styled[TP_ARM_DOF], double q[TP_ARM_DOF])
{
    static const double all[TP_ARM_DOF] = {1, 1, 1, 1, 1, 1, 1, 1, 1};
    double exact[TP_ARM_DOF];
    for (int i = 0; i < TP_ARM_DOF; i++)
        exact[i] = mobility[i] > MOBILITY_FLOOR ? mobility[i] : MOBILITY_FLOOR;
    tp_arm_ik_tip(sk, TP_RIGHT, target, mobility, rest, REST_PULL, styled, STYLED_ITERATIONS);
    memcpy(q, styled, TP_ARM_DOF * sizeof(double));
    double error = tp_arm_ik_tip(sk, TP_RIGHT, target, exact, rest, 0.0, q, EXACT_ITERATIONS);
    if (error > 1e-4)
        error = tp_arm_ik_tip(sk, TP_RIGHT, target, all, rest, 0.0, q, EXACT_ITERATIONS);
    return error;
}

struct player {
    const struct performer_spec *spec;
    enum tp_grip grip;
    struct tp_skeleton skeleton;
    double rest[TP_ARM_DOF];
    double ready_styled[TP_ARM_DOF], ready_q[TP_ARM_DOF];
    double ready_xy_m[2];
    double ready_tip_m[3];
};

/* The ready pose: the legato style solved, to convergence, for the tip at the
 * ready height above the one-third spot. */
static int player_make(struct player *pl, const struct performer_spec *spec, enum tp_grip grip)
{
    pl->spec = spec;
    pl->grip = grip;
    tp_skeleton_build(&pl->skeleton, spec->height_m, spec->mass_kg, grip);
    for (int i = 0; i < TP_ARM_DOF; i++) {
        pl->skeleton.dof_min[i] += LIMIT_INSET_RAD;
        pl->skeleton.dof_max[i] -= LIMIT_INSET_RAD;
    }
    rest_for(spec, grip, pl->rest);
    tp_stroke_spot(TP_ONE_THIRD, TP_RIGHT, TP_STROKE_HEAD_RADIUS_M, pl->ready_xy_m);
    double mobility[TP_ARM_DOF];
    mobility_for(grip, TP_LEGATO, 0.0, mobility);
    struct tp_stroke_shape probe;
    tp_stroke_shape_make(&probe, grip, TP_LEGATO, TP_MF, spec->tempo_bpm, &spec->style, -1, 1,
                         ready_height_m[grip], pl->ready_xy_m, pl->ready_xy_m);
    tp_stroke_tip(&probe, -1, pl->ready_tip_m);
    memcpy(pl->ready_styled, pl->rest, sizeof pl->rest);
    for (int pass = 0; pass < 10; pass++)
        solve_frame(&pl->skeleton, pl->ready_tip_m, mobility, pl->rest, pl->ready_styled,
                    pl->ready_q);
    return solve_frame(&pl->skeleton, pl->ready_tip_m, mobility, pl->rest, pl->ready_styled,
                       pl->ready_q) < MAX_IMPACT_ERROR_M
               ? 0
               : -1;
}

/* ------------------------------------------------------------- the file */

static const enum tp_bvh_channel root_channels[6] = {TP_BVH_XPOSITION, TP_BVH_YPOSITION,
                                                     TP_BVH_ZPOSITION, TP_BVH_ZROTATION,
                                                     TP_BVH_YROTATION, TP_BVH_XROTATION};
/* One arm's chain under the torso: skeleton.h's joints, each with its
 * degrees of freedom as rotation channels in chain order (the roll sits
 * mid-forearm, kinematically the same as at the elbow). Returns the
 * shoulder's index. */
static int add_arm(struct tp_bvh *bvh, const struct tp_skeleton *sk, enum tp_hand hand,
                   int torso)
{
    double side = hand == TP_RIGHT ? 1.0 : -1.0;
    double half_forearm = -0.5 * sk->segment[TP_FOREARM].length_m;
    double stick = sk->segment[TP_STICK].length_m;
    const double *shoulder = sk->shoulder_m[hand];
    double offsets[TP_ARM_JOINT_COUNT + 1][3] = {
        {shoulder[0] - sk->torso_m[0], shoulder[1] - sk->torso_m[1],
         shoulder[2] - sk->torso_m[2]},
        {-sk->segment[TP_UPPER_ARM].length_m, 0, 0},
        {half_forearm, 0, 0},
        {half_forearm, 0, 0},
        {-sk->segment[TP_HAND].length_m, 0, 0},
        {sk->stick_dir[0] * stick, side * sk->stick_dir[1] * stick, sk->stick_dir[2] * stick},
    };
    int parent = torso, first = -1;
    for (int j = 0; j < TP_ARM_JOINT_COUNT; j++) {
        const struct tp_arm_joint_info *info = tp_arm_joint_info((enum tp_arm_joint)j);
        enum tp_bvh_channel channels[3];
        for (int i = 0; i < info->dof_count; i++)
            channels[i] = (enum tp_bvh_channel)(
                TP_BVH_XROTATION + tp_arm_dof_axis((enum tp_arm_dof)(info->first_dof + i)));
        char name[64];
        snprintf(name, sizeof name, "%s%s", hand == TP_RIGHT ? "Right" : "Left", info->name);
        parent = tp_bvh_add_joint(bvh, name, parent, offsets[j], info->dof_count, channels);
        if (j == 0)
            first = parent;
    }
    tp_bvh_add_joint(bvh, NULL, parent, offsets[TP_ARM_JOINT_COUNT], 0, NULL);
    return first;
}

/* The hierarchy; *right and *left get the first channel of each arm. */
static void build_hierarchy(struct tp_bvh *bvh, const struct tp_skeleton *sk, int *right,
                            int *left)
{
    memset(bvh, 0, sizeof *bvh);
    int torso = tp_bvh_add_joint(bvh, "Torso", -1, sk->torso_m, 6, root_channels);
    *right = bvh->joints[add_arm(bvh, sk, TP_RIGHT, torso)].first_channel;
    *left = bvh->joints[add_arm(bvh, sk, TP_LEFT, torso)].first_channel;
}

/* The arm's 9 channels are in skeleton.h's DOF order. */
static void put_arm(double *row, int first, const double q[TP_ARM_DOF])
{
    for (int i = 0; i < TP_ARM_DOF; i++)
        row[first + i] = q[i] * DEG;
}

/* ------------------------------------------------------------ one unit */

struct unit_report {
    int frame_count, impact_frame;
    double preparation_height_m, striking_speed_mps, max_error_m, impact_error_m;
    double tip_range_m, aimed_r;
};

/* The beating spot of a location: its r/a at 0.2 rad towards the right
 * hand's side, on the player's side of the head. Returns the r/a. */
static double beating_spot(enum tp_location location, double spot[2])
{
    double r = tp_location_radius(location), angle = 0.2;
    spot[0] = r * TP_STROKE_HEAD_RADIUS_M * cos(angle);
    spot[1] = r * TP_STROKE_HEAD_RADIUS_M * sin(angle);
    return r;
}

/* Solves every frame of the shape into the right arm's channels. */
static void solve_unit(const struct player *pl, enum tp_variation variation,
                       const struct tp_stroke_shape *shape, int impact, struct tp_bvh *bvh,
                       int right, struct unit_report *report)
{
    double styled[TP_ARM_DOF], q[TP_ARM_DOF], mobility[TP_ARM_DOF];
    memcpy(styled, pl->ready_styled, sizeof styled);
    double low = INFINITY, high = -INFINITY;
    report->max_error_m = report->impact_error_m = 0;
    for (int f = 0; f < bvh->frame_count; f++) {
        double target[3], t_s = (f - impact) / FRAME_RATE_HZ;
        tp_stroke_tip(shape, t_s, target);
        mobility_for(pl->grip, variation, tp_stroke_engagement(shape, t_s), mobility);
        double error = solve_frame(&pl->skeleton, target, mobility, pl->rest, styled, q);
        report->max_error_m = fmax(report->max_error_m, error);
        if (fabs(t_s) <= IMPACT_WINDOW_S)
            report->impact_error_m = fmax(report->impact_error_m, error);
        low = fmin(low, target[2]);
        high = fmax(high, target[2]);
        put_arm(bvh->frames + (size_t)f * (size_t)bvh->channel_count, right, q);
    }
    report->tip_range_m = high - low;
}

static int generate_unit(const struct player *pl, enum tp_variation variation,
                         enum tp_location location, struct tp_bvh *bvh,
                         struct unit_report *report)
{
    double tempo_bpm = unit_tempo_bpm(pl->spec, variation);
    double beat_s = 60.0 / tempo_bpm;
    int impact = (int)lround(beat_s * FRAME_RATE_HZ);
    int frames = impact + (int)lround(0.5 * beat_s * FRAME_RATE_HZ) + 1;
    int right, left;
    build_hierarchy(bvh, &pl->skeleton, &right, &left);
    if (tp_bvh_alloc_frames(bvh, frames, 1.0 / FRAME_RATE_HZ) != 0)
        return -1;
    double spot[2], left_q[TP_ARM_DOF];
    report->aimed_r = beating_spot(location, spot);
    struct tp_stroke_shape shape;
    tp_stroke_shape_make(&shape, pl->grip, variation, TP_MF, tempo_bpm, &pl->spec->style,
                         -impact / FRAME_RATE_HZ, (frames - 1 - impact) / FRAME_RATE_HZ,
                         ready_height_m[pl->grip], pl->ready_xy_m, spot);
    solve_unit(pl, variation, &shape, impact, bvh, right, report);
    tp_arm_mirror(pl->ready_q, left_q);
    for (int f = 0; f < frames; f++)
        put_arm(bvh->frames + (size_t)f * (size_t)bvh->channel_count, left, left_q);
    report->frame_count = frames;
    report->impact_frame = impact;
    report->preparation_height_m = shape.preparation_height_m;
    report->striking_speed_mps = shape.striking_speed_mps;
    return report->max_error_m < MAX_TIP_ERROR_M && report->impact_error_m < MAX_IMPACT_ERROR_M
               ? 0
               : -1;
}

/* -------------------------------------------------------------- main */

static const struct tp_bvh_precision precision = {5, 4, 3};

static void unit_file_name(char *out, size_t size, const struct player *pl,
                           enum tp_variation variation, enum tp_location location)
{
    snprintf(out, size, "%s-%s-%s-%s.bvh", pl->spec->name, tp_grip_name(pl->grip),
             tp_variation_name(variation), tp_location_name(location));
}

static int write_unit(FILE *index, const char *dir, const struct player *pl,
                      enum tp_variation variation, enum tp_location location, int verbose)
{
    struct tp_bvh bvh;
    struct unit_report report = {0};
    char name[128], path[4096], message[512];
    unit_file_name(name, sizeof name, pl, variation, location);
    snprintf(path, sizeof path, "%s/%s", dir, name);
    struct tp_error err;
    tp_error_clear(&err);
    int status = generate_unit(pl, variation, location, &bvh, &report);
    if (status != 0)
        fprintf(stderr,
                "%s: error: the tip path is out of reach (%.1f mm off, %.1f mm "
                "near the impact)\n",
                name, report.max_error_m * 1e3, report.impact_error_m * 1e3);
    else if ((status = tp_bvh_write(path, &bvh, &precision, &err)) != 0)
        fprintf(stderr, "%s\n", tp_error_format(&err, message, sizeof message));
    tp_bvh_free(&bvh);
    if (status != 0)
        return -1;
    fprintf(index,
            "%s\t%s\t%s\t%s\t%s\tright\t%.0f\t%d\t%d\t%.0f\t%.2f\t%.1f\tmf\t%.4f\t%.3f"
            "\t%.2f\t%.4f\n",
            name, tp_grip_name(pl->grip), tp_variation_name(variation),
            tp_location_name(location), pl->spec->name, FRAME_RATE_HZ, report.frame_count,
            report.impact_frame, unit_tempo_bpm(pl->spec, variation), pl->spec->height_m,
            pl->spec->mass_kg, report.preparation_height_m, report.striking_speed_mps,
            report.aimed_r, report.max_error_m);
    if (verbose)
        fprintf(stderr, "%-44s r %.2f range %5.1f mm  speed %4.1f m/s  ik %.3f mm\n", name,
                report.aimed_r, report.tip_range_m * 1e3, report.striking_speed_mps,
                report.max_error_m * 1e3);
    return 0;
}

static int write_performer(FILE *index, const char *dir, const struct performer_spec *spec,
                           int verbose)
{
    int status = 0;
    for (int g = 0; g < TP_GRIP_COUNT; g++) {
        struct player pl;
        if (player_make(&pl, spec, (enum tp_grip)g) != 0) {
            fprintf(stderr, "%s: error: the %s ready pose is out of reach\n", spec->name,
                    tp_grip_name((enum tp_grip)g));
            return -1;
        }
        for (int v = 0; v < TP_VARIATION_COUNT; v++)
            for (int l = 0; l < TP_LOCATION_COUNT; l++)
                if (write_unit(index, dir, &pl, (enum tp_variation)v, (enum tp_location)l,
                               verbose) != 0)
                    status = -1;
    }
    return status;
}

int main(int argc, char **argv)
{
    if (argc < 2 || argc > 3 || (argc == 3 && strcmp(argv[2], "-v") != 0)) {
        fprintf(stderr, "usage: %s DIR [-v]\n", argv[0]);
        return 2;
    }
    const char *dir = argv[1];
    char path[4096];
    snprintf(path, sizeof path, "%s/index.tsv", dir);
    FILE *index = fopen(path, "w");
    if (!index) {
        perror(path);
        return 1;
    }
    fputs("file\tgrip\tvariation\tlocation\tperformer\thand\tframe_rate_hz\tframes\t"
          "impact_frame\ttempo_bpm\theight_m\tmass_kg\tdynamic\tpreparation_height_m\t"
          "striking_speed_mps\taimed_r\tik_error_m\n",
          index);
    int status = 0;
    for (int p = 0; p < PERFORMER_COUNT; p++)
        if (write_performer(index, dir, &performers[p], argc == 3) != 0)
            status = -1;
    if (fclose(index) != 0)
        status = -1;
    return status == 0 ? 0 : 1;
}
