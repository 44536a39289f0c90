/* The gesture database: the shipped synthetic units and the loader's errors. */
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <algorithm>
#include <fstream>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

extern "C" {
#include "bvh.h"
}

extern "C" {
#include "gesture_db.h"
#include "skeleton.h"
#include "stroke_model.h"
}

static const char *const shipped_dir = "data/gestures";

TEST_CASE("the shipped database loads and covers every grip, variation, location and performer")
{
    tp_gesture_db db;
    tp_error err;
    tp_error_clear(&err);
    int status = tp_gesture_db_load(shipped_dir, &db, &err);
    char message[512];
    INFO(tp_error_format(&err, message, sizeof message));
    REQUIRE(status == 0);
    CHECK(db.performer_count == 3);
    CHECK(db.unit_count == 108);
    for (int p = 0; p < db.performer_count; p++)
        for (int g = 0; g < TP_GRIP_COUNT; g++)
            for (int v = 0; v < TP_VARIATION_COUNT; v++)
                for (int l = 0; l < TP_LOCATION_COUNT; l++)
                    CHECK(tp_gesture_db_find(&db, (tp_grip)g, (tp_variation)v, (tp_location)l,
                                             p) != nullptr);
    tp_gesture_db_free(&db);
}

namespace
{

struct shipped_db {
    tp_gesture_db db;
    shipped_db()
    {
        tp_error err;
        if (tp_gesture_db_load(shipped_dir, &db, &err) != 0) {
            char message[512];
            FAIL(tp_error_format(&err, message, sizeof message));
        }
    }
    ~shipped_db()
    {
        tp_gesture_db_free(&db);
    }
    tp_skeleton skeleton(const tp_gesture_unit &unit) const
    {
        tp_skeleton sk;
        const tp_performer &p = db.performers[unit.performer];
        tp_skeleton_build(&sk, p.height_m, p.mass_kg, unit.grip);
        return sk;
    }
};

/* The tip (centre of the felt ball) of a unit's right arm at a frame. */
void unit_tip(const tp_skeleton &sk, const tp_gesture_unit &unit, int frame, double tip[3])
{
    tp_arm_pose pose;
    tp_arm_fk(&sk, TP_RIGHT, unit.angles_rad + (size_t)frame * TP_ARM_DOF, &pose);
    for (int k = 0; k < 3; k++)
        tip[k] = pose.tip_m[k];
}

double tip_height(const tp_skeleton &sk, const tp_gesture_unit &unit, int frame)
{
    double tip[3];
    unit_tip(sk, unit, frame, tip);
    return tip[2];
}

double tip_range_m(const tp_skeleton &sk, const tp_gesture_unit &unit)
{
    double low = 1e9, high = -1e9;
    for (int f = 0; f < unit.frame_count; f++) {
        double z = tip_height(sk, unit, f);
        low = std::min(low, z);
        high = std::max(high, z);
    }
    return high - low;
}

double tip_top_m(const tp_skeleton &sk, const tp_gesture_unit &unit)
{
    double high = -1e9;
    for (int f = 0; f < unit.impact_frame; f++)
        high = std::max(high, tip_height(sk, unit, f));
    return high;
}

/* The tip's downward speed as the felt ball reaches the head's plane: over
 * the last frame interval that ends above the head (the frames after it are
 * inside the aimed 2 cm below the head, where the path brakes). */
double contact_speed_mps(const tp_skeleton &sk, const tp_gesture_unit &unit)
{
    for (int f = unit.impact_frame - 1; f > 1; f--) {
        double below = tip_height(sk, unit, f) - TP_MALLET_RADIUS_M;
        double above = tip_height(sk, unit, f - 1) - TP_MALLET_RADIUS_M;
        if (above > 0 && below <= 0)
            return (tip_height(sk, unit, f - 2) - tip_height(sk, unit, f - 1)) *
                   unit.frame_rate_hz;
    }
    return 0;
}

double joint_range_rad(const tp_gesture_unit &unit, int dof)
{
    double low = 1e9, high = -1e9;
    for (int f = 0; f < unit.frame_count; f++) {
        double q = unit.angles_rad[(size_t)f * TP_ARM_DOF + dof];
        low = std::min(low, q);
        high = std::max(high, q);
    }
    return high - low;
}

} // namespace

TEST_CASE("every unit's tip is at its lowest at the impact frame, aimed 1-3 cm below the head")
{
    shipped_db s;
    for (int u = 0; u < s.db.unit_count; u++) {
        const tp_gesture_unit &unit = s.db.units[u];
        INFO(unit.file);
        REQUIRE(unit.impact_frame > 0);
        REQUIRE(unit.impact_frame < unit.frame_count - 1);
        tp_skeleton sk = s.skeleton(unit);
        double impact_z = tip_height(sk, unit, unit.impact_frame);
        double ball_bottom_m = impact_z - TP_MALLET_RADIUS_M;
        CHECK(ball_bottom_m <= -0.01);
        CHECK(ball_bottom_m >= -0.03);
        for (int f = 0; f < unit.frame_count; f++)
            if (f != unit.impact_frame)
                CHECK(tip_height(sk, unit, f) > impact_z - 1e-4);
    }
}

TEST_CASE(
    "every performer's units strike their location's exact radius inside the joint limits")
{
    shipped_db s;
    double worst_r = 0, closest_limit_rad = INFINITY;
    for (int u = 0; u < s.db.unit_count; u++) {
        const tp_gesture_unit &unit = s.db.units[u];
        INFO(unit.file);
        tp_skeleton sk = s.skeleton(unit);
        double tip[3];
        unit_tip(sk, unit, unit.impact_frame, tip);
        double r = std::hypot(tip[0], tip[1]) / TP_STROKE_HEAD_RADIUS_M;
        /* the lowest point, 2-3 cm under the head on the stick's arc, lies up
         * to 7 mm from the spot; the planner aims each stroke onto it
         * (test_planner.cpp) */
        CHECK(r == Approx(tp_location_radius(unit.location)).margin(0.025));
        worst_r = std::max(worst_r, std::fabs(r - tp_location_radius(unit.location)));
        double room_rad = INFINITY;
        for (int f = 0; f < unit.frame_count; f++)
            for (int j = 0; j < TP_ARM_DOF; j++) {
                double q = unit.angles_rad[(size_t)f * TP_ARM_DOF + j];
                room_rad = std::min(room_rad, std::min(q - sk.dof_min[j], sk.dof_max[j] - q));
            }
        CHECK(room_rad >= 0.0);
        closest_limit_rad = std::min(closest_limit_rad, room_rad);
    }
    std::printf("shipped units: impact r/a within %.4f of the location; joints at least "
                "%.2f deg inside their limits\n",
                worst_r, closest_limit_rad * 180 / M_PI);
}

TEST_CASE("no unit's joint turns faster than 45 rad/s")
{
    shipped_db s;
    double fastest_rps = 0, hardest_rps2 = 0;
    for (int u = 0; u < s.db.unit_count; u++) {
        const tp_gesture_unit &unit = s.db.units[u];
        const double *a = unit.angles_rad;
        const double h = 1.0 / unit.frame_rate_hz;
        for (int f = 1; f + 1 < unit.frame_count; f++)
            for (int j = 0; j < TP_ARM_DOF; j++) {
                double before = a[(size_t)(f - 1) * TP_ARM_DOF + j];
                double at = a[(size_t)f * TP_ARM_DOF + j];
                double after = a[(size_t)(f + 1) * TP_ARM_DOF + j];
                fastest_rps = std::max(fastest_rps, std::fabs(after - before) / (2 * h));
                hardest_rps2 =
                    std::max(hardest_rps2, std::fabs(after - 2 * at + before) / (h * h));
            }
    }
    std::printf("shipped units: fastest joint %.0f rad/s, largest joint acceleration "
                "%.0f rad/s^2\n",
                fastest_rps, hardest_rps2);
    CHECK(fastest_rps <= 45.0);
}

TEST_CASE("every unit starts about one beat before its impact and ends half a beat after")
{
    shipped_db s;
    for (int u = 0; u < s.db.unit_count; u++) {
        const tp_gesture_unit &unit = s.db.units[u];
        INFO(unit.file);
        double beat_s = 60.0 / unit.tempo_bpm;
        CHECK(unit.frame_rate_hz >= 120);
        CHECK(unit.impact_frame / unit.frame_rate_hz == Approx(beat_s).epsilon(0.02));
        CHECK((unit.frame_count - 1 - unit.impact_frame) / unit.frame_rate_hz ==
              Approx(0.5 * beat_s).epsilon(0.02));
    }
}

TEST_CASE("the tip meets the head at the striking speed of the stroke model")
{
    shipped_db s;
    for (int u = 0; u < s.db.unit_count; u++) {
        const tp_gesture_unit &unit = s.db.units[u];
        INFO(unit.file);
        tp_skeleton sk = s.skeleton(unit);
        double expected = tp_stroke_striking_speed_mps(unit.variation, TP_MF);
        CHECK(contact_speed_mps(sk, unit) == Approx(expected).epsilon(0.08));
    }
    CHECK(tp_stroke_striking_speed_mps(TP_LEGATO, TP_MF) ==
          Approx(tp_dynamic_speed_mps(TP_MF)));
    CHECK(tp_stroke_striking_speed_mps(TP_ACCENT, TP_MF) ==
          Approx(2.0 * tp_stroke_striking_speed_mps(TP_LEGATO, TP_MF)).epsilon(0.1));
}

TEST_CASE(
    "French legato tip range is at least 1.8x German and near the measured 434 and 179 mm")
{
    shipped_db s;
    for (int p = 0; p < s.db.performer_count; p++)
        for (int l = 0; l < TP_LOCATION_COUNT; l++) {
            const tp_gesture_unit *french =
                tp_gesture_db_find(&s.db, TP_FRENCH, TP_LEGATO, (tp_location)l, p);
            const tp_gesture_unit *german =
                tp_gesture_db_find(&s.db, TP_GERMAN, TP_LEGATO, (tp_location)l, p);
            REQUIRE(french);
            REQUIRE(german);
            INFO(french->file << " " << german->file);
            double french_m = tip_range_m(s.skeleton(*french), *french);
            double german_m = tip_range_m(s.skeleton(*german), *german);
            CHECK(french_m >= 1.8 * german_m);
            CHECK(french_m >= 0.6 * 0.434);
            CHECK(french_m <= 1.5 * 0.434);
            CHECK(german_m >= 0.6 * 0.179);
            CHECK(german_m <= 1.5 * 0.179);
        }
}

TEST_CASE("accents are prepared higher than legato strokes")
{
    shipped_db s;
    for (int u = 0; u < s.db.unit_count; u++) {
        const tp_gesture_unit &legato = s.db.units[u];
        if (legato.variation != TP_LEGATO)
            continue;
        for (tp_variation v : {TP_ACCENT, TP_VERTICAL_ACCENT}) {
            const tp_gesture_unit *accent =
                tp_gesture_db_find(&s.db, legato.grip, v, legato.location, legato.performer);
            REQUIRE(accent);
            INFO(accent->file);
            tp_skeleton sk = s.skeleton(legato);
            CHECK(tip_top_m(sk, *accent) > tip_top_m(sk, legato) + 0.03);
        }
    }
}

TEST_CASE("staccato lifts off faster than legato and tenuto stays near the head")
{
    shipped_db s;
    for (int u = 0; u < s.db.unit_count; u++) {
        const tp_gesture_unit &legato = s.db.units[u];
        if (legato.variation != TP_LEGATO)
            continue;
        const tp_gesture_unit *staccato = tp_gesture_db_find(&s.db, legato.grip, TP_STACCATO,
                                                             legato.location, legato.performer);
        const tp_gesture_unit *tenuto = tp_gesture_db_find(&s.db, legato.grip, TP_TENUTO,
                                                           legato.location, legato.performer);
        REQUIRE(staccato);
        REQUIRE(tenuto);
        INFO(legato.file);
        tp_skeleton sk = s.skeleton(legato);
        int after = (int)std::lround(0.08 * legato.frame_rate_hz);
        CHECK(tip_height(sk, *staccato, staccato->impact_frame + after) >
              tip_height(sk, legato, legato.impact_frame + after) + 0.02);
        for (int f = tenuto->impact_frame; f < tenuto->impact_frame + 2 * after; f++)
            CHECK(tip_height(sk, *tenuto, f) - TP_MALLET_RADIUS_M < 0.03);
    }
}

TEST_CASE(
    "at the usual beating spot the German stroke keeps the shoulder stiller than the French")
{
    shipped_db s;
    const double deg = M_PI / 180.0;
    for (int u = 0; u < s.db.unit_count; u++) {
        const tp_gesture_unit &german = s.db.units[u];
        if (german.grip != TP_GERMAN || german.variation != TP_LEGATO ||
            german.location != TP_ONE_THIRD)
            continue;
        const tp_gesture_unit *french =
            tp_gesture_db_find(&s.db, TP_FRENCH, TP_LEGATO, german.location, german.performer);
        REQUIRE(french);
        INFO(german.file);
        double german_shoulder = 0, french_shoulder = 0;
        for (int dof = TP_SHOULDER_Y; dof <= TP_SHOULDER_X; dof++) {
            /* Bouenard ENACTIVE 2008: German shoulder ranges 8, 3, 12 deg on
             * his axes; on the model's (Y, Z, X) the palm kept down past the
             * forearm's 80 deg of pronation (AAOS) takes the shoulder's
             * swing and rotation a little further */
            CHECK(joint_range_rad(german, dof) < 13 * deg);
            german_shoulder += joint_range_rad(german, dof);
            french_shoulder += joint_range_rad(*french, dof);
        }
        CHECK(french_shoulder > german_shoulder);
    }
}

namespace
{

/* How a pose looks, deg: the upper arm's lean from hanging straight down
 * (forward +, back -), the angle between the forearm's line and the
 * mallet's, the thumb's angle from pointing up, the palm's from facing down. */
struct posture {
    double upper_arm_lean_deg, stick_to_forearm_deg, thumb_from_up_deg, palm_from_down_deg;
};

double angle_deg(const double a[3], const double b[3])
{
    double dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    double norms = std::sqrt((a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) *
                             (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]));
    return std::acos(std::max(-1.0, std::min(1.0, dot / norms))) * 180 / M_PI;
}

posture posture_of(const tp_skeleton &sk, const double q[TP_ARM_DOF])
{
    tp_arm_pose pose;
    tp_arm_fk(&sk, TP_RIGHT, q, &pose);
    posture out;
    double upper[3], forearm[3], stick[3];
    for (int k = 0; k < 3; k++) {
        upper[k] = pose.elbow_m[k] - pose.shoulder_m[k];
        forearm[k] = pose.wrist_m[k] - pose.elbow_m[k];
        stick[k] = pose.tip_m[k] - pose.fulcrum_m[k];
    }
    /* the player faces -x */
    out.upper_arm_lean_deg = std::atan2(-upper[0], -upper[2]) * 180 / M_PI;
    out.stick_to_forearm_deg = angle_deg(forearm, stick);
    const double *hand = pose.rotation[TP_HAND];
    /* the right hand's thumb is its frame's -y, the palm its -z */
    const double thumb[3] = {-hand[1], -hand[4], -hand[7]}, up[3] = {0, 0, 1};
    const double palm[3] = {-hand[2], -hand[5], -hand[8]}, down[3] = {0, 0, -1};
    out.thumb_from_up_deg = angle_deg(thumb, up);
    out.palm_from_down_deg = angle_deg(palm, down);
    return out;
}

} // namespace

TEST_CASE("the French grip holds the upper arm near vertical with the stick near the "
          "forearm's line and the thumb up; the German holds the palm down")
{
    shipped_db s;
    for (int u = 0; u < s.db.unit_count; u++) {
        const tp_gesture_unit &unit = s.db.units[u];
        if (unit.location != TP_ONE_THIRD)
            continue;
        INFO(unit.file);
        tp_skeleton sk = s.skeleton(unit);
        posture ready = posture_of(sk, unit.angles_rad);
        posture impact =
            posture_of(sk, unit.angles_rad + (size_t)unit.impact_frame * TP_ARM_DOF);
        double most_back = 0, most_forward = 0;
        for (int f = 0; f < unit.frame_count; f++) {
            double lean =
                posture_of(sk, unit.angles_rad + (size_t)f * TP_ARM_DOF).upper_arm_lean_deg;
            most_back = std::min(most_back, lean);
            most_forward = std::max(most_forward, lean);
        }
        if (unit.grip == TP_FRENCH) {
            CHECK(std::fabs(ready.upper_arm_lean_deg) <= 20);
            CHECK(std::fabs(impact.upper_arm_lean_deg) <= 20);
            CHECK(most_back >= -30);
            CHECK(most_forward <= 30);
            CHECK(ready.stick_to_forearm_deg <= 30);
            CHECK(impact.stick_to_forearm_deg <= 30);
            CHECK(ready.thumb_from_up_deg <= 30);
            CHECK(impact.thumb_from_up_deg <= 30);
        } else {
            /* the palm down, the forearm's inside facing the head at impact
             * (Bouenard ENACTIVE 2008), the wrist flexed into the stroke */
            CHECK(std::fabs(ready.upper_arm_lean_deg) <= 20);
            CHECK(ready.palm_from_down_deg <= 30);
            CHECK(impact.palm_from_down_deg <= 40);
        }
        if (unit.variation == TP_LEGATO)
            std::printf("%s: upper arm %.0f deg at ready, %.0f at impact, %.0f..%.0f; stick to "
                        "forearm %.0f and %.0f deg; thumb from up %.0f and %.0f deg; palm from "
                        "down %.0f and %.0f deg\n",
                        unit.file, ready.upper_arm_lean_deg, impact.upper_arm_lean_deg,
                        most_back, most_forward, ready.stick_to_forearm_deg,
                        impact.stick_to_forearm_deg, ready.thumb_from_up_deg,
                        impact.thumb_from_up_deg, ready.palm_from_down_deg,
                        impact.palm_from_down_deg);
    }
}

TEST_CASE("the shipped units carry each joint's rotations in the model's order")
{
    tp_bvh bvh;
    tp_error err;
    REQUIRE(tp_bvh_read((std::string(shipped_dir) + "/carl-french-accent-rim.bvh").c_str(),
                        &bvh, &err) == 0);
    for (const char *side : {"Right", "Left"})
        for (int j = 0; j < TP_ARM_JOINT_COUNT; j++) {
            const struct tp_arm_joint_info *info = tp_arm_joint_info((tp_arm_joint)j);
            int joint = tp_bvh_find_joint(&bvh, (std::string(side) + info->name).c_str());
            REQUIRE(joint >= 0);
            INFO(side << info->name);
            REQUIRE(bvh.joints[joint].channel_count == info->dof_count);
            for (int i = 0; i < info->dof_count; i++)
                CHECK(bvh.joints[joint].channel[i] ==
                      TP_BVH_XROTATION + tp_arm_dof_axis((tp_arm_dof)(info->first_dof + i)));
        }
    int shoulder = tp_bvh_find_joint(&bvh, "RightShoulder");
    CHECK(std::string(tp_bvh_channel_name(bvh.joints[shoulder].channel[0])) == "Yrotation");
    CHECK(std::string(tp_bvh_channel_name(bvh.joints[shoulder].channel[1])) == "Zrotation");
    CHECK(std::string(tp_bvh_channel_name(bvh.joints[shoulder].channel[2])) == "Xrotation");
    tp_bvh_free(&bvh);
}

TEST_CASE("every unit of a performer and grip starts and ends at the same ready pose")
{
    shipped_db s;
    for (int u = 0; u < s.db.unit_count; u++) {
        const tp_gesture_unit &unit = s.db.units[u];
        const tp_gesture_unit *ready =
            tp_gesture_db_find(&s.db, unit.grip, TP_LEGATO, TP_ONE_THIRD, unit.performer);
        REQUIRE(ready);
        INFO(unit.file);
        const double *last = unit.angles_rad + (size_t)(unit.frame_count - 1) * TP_ARM_DOF;
        for (int i = 0; i < TP_ARM_DOF; i++) {
            CHECK(unit.angles_rad[i] == Approx(ready->angles_rad[i]).margin(1e-4));
            CHECK(last[i] == Approx(ready->angles_rad[i]).margin(0.01));
        }
    }
}

TEST_CASE("the preparation height shrinks with tempo and grows with the dynamic")
{
    for (int g = 0; g < TP_GRIP_COUNT; g++) {
        tp_grip grip = (tp_grip)g;
        double slow = tp_stroke_preparation_height_m(grip, TP_LEGATO, TP_MF, 50);
        double medium = tp_stroke_preparation_height_m(grip, TP_LEGATO, TP_MF, 90);
        double fast = tp_stroke_preparation_height_m(grip, TP_LEGATO, TP_MF, 120);
        CHECK(slow > medium);
        CHECK(medium > fast);
        CHECK(tp_stroke_preparation_height_m(grip, TP_LEGATO, TP_PP, 90) < medium);
        CHECK(tp_stroke_preparation_height_m(grip, TP_LEGATO, TP_FF, 90) > medium);
        CHECK(tp_stroke_preparation_height_m(grip, TP_ACCENT, TP_MF, 90) > medium);
    }
    /* server/doc/sources.md: bead travel about 0.35-0.4 m at 50 bpm (the mean of the grips) */
    double slow_mean = 0.5 * (tp_stroke_preparation_height_m(TP_FRENCH, TP_LEGATO, TP_MF, 50) +
                              tp_stroke_preparation_height_m(TP_GERMAN, TP_LEGATO, TP_MF, 50));
    CHECK(slow_mean > 0.3);
    CHECK(slow_mean < 0.45);
}

TEST_CASE("the designed tip path is continuous in height and velocity")
{
    for (int v = 0; v < TP_VARIATION_COUNT; v++)
        for (int g = 0; g < TP_GRIP_COUNT; g++) {
            tp_stroke_shape shape;
            tp_stroke_style style = {1.0, 0.1};
            const double ready_xy[2] = {0.22, 0.04}, spot_xy[2] = {0.0, 0.0};
            tp_stroke_shape_make(&shape, (tp_grip)g, (tp_variation)v, TP_MF, 90, &style, -0.667,
                                 0.333, 0.08, ready_xy, spot_xy);
            INFO(tp_variation_name((tp_variation)v) << " " << tp_grip_name((tp_grip)g));
            const double dt = 1e-6;
            double max_jump_m = 0, max_rate_jump = 0, h0, r0;
            tp_stroke_height(&shape, shape.start_s, &h0, &r0);
            CHECK(h0 == Approx(0.08));
            CHECK(r0 == Approx(0.0).margin(1e-9));
            for (double t = shape.start_s + dt; t <= shape.end_s; t += dt) {
                double h, r;
                tp_stroke_height(&shape, t, &h, &r);
                max_jump_m = std::max(max_jump_m, std::fabs(h - h0));
                max_rate_jump = std::max(max_rate_jump, std::fabs(r - r0));
                h0 = h;
                r0 = r;
            }
            /* 17 m/s and 0.5 m/s^2 per microsecond bound a smooth path here */
            CHECK(max_jump_m < 17.0 * dt);
            CHECK(max_rate_jump < 2e6 * dt);
            CHECK(h0 == Approx(0.08));
            double h, r;
            tp_stroke_height(&shape, 0.0, &h, &r);
            CHECK(h == Approx(-shape.aim_depth_m));
            CHECK(shape.aim_depth_m >= TP_STROKE_AIM_DEPTH_M);
            CHECK(-shape.contact_s >= TP_STROKE_CONTACT_LEAD_S - 1e-12);
            tp_stroke_height(&shape, shape.contact_s, &h, &r);
            CHECK(h == Approx(0.0).margin(1e-9));
            CHECK(-r == Approx(shape.striking_speed_mps));
        }
}

namespace
{

const char *const unit_bvh = "boris-german-legato-one_third.bvh";
const char *const header =
    "file\tgrip\tvariation\tlocation\tperformer\thand\tframe_rate_hz\tframes\t"
    "impact_frame\ttempo_bpm\theight_m\tmass_kg\n";
const char *const good_row = "boris-german-legato-one_third.bvh\tgerman\tlegato\tone_third\t"
                             "boris\tright\t240\t241\t160\t90\t1.76\t74.0\n";

std::string slurp(const std::string &path)
{
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

/* A scratch database directory with an index and some files. */
struct scratch_db {
    std::string dir;
    std::vector<std::string> files;
    scratch_db()
    {
        char pattern[] = "/tmp/tp-gesture-db-XXXXXX";
        const char *made = mkdtemp(pattern);
        dir = made ? made : "/tmp";
    }
    ~scratch_db()
    {
        for (const auto &f : files)
            std::remove((dir + "/" + f).c_str());
        rmdir(dir.c_str());
    }
    void write(const std::string &name, const std::string &text)
    {
        std::ofstream(dir + "/" + name, std::ios::binary) << text;
        files.push_back(name);
    }
    void copy_shipped(const std::string &name, const std::string &as)
    {
        write(as, slurp(std::string(shipped_dir) + "/" + name));
    }
    int load(tp_gesture_db *db, tp_error *err)
    {
        return tp_gesture_db_load(dir.c_str(), db, err);
    }
};

/* Loads the scratch database expecting failure; returns the formatted error. */
std::string load_error(scratch_db &scratch, int *line = nullptr)
{
    tp_gesture_db db;
    tp_error err;
    tp_error_clear(&err);
    int status = scratch.load(&db, &err);
    if (status == 0)
        tp_gesture_db_free(&db);
    REQUIRE(status == -1);
    if (line)
        *line = err.line;
    char message[512];
    return tp_error_format(&err, message, sizeof message);
}

std::string replaced(std::string text, const std::string &from, const std::string &to)
{
    size_t at = text.find(from);
    REQUIRE(at != std::string::npos);
    return text.replace(at, from.size(), to);
}

} // namespace

TEST_CASE("a database of one copied unit loads with the unit's angles")
{
    scratch_db scratch;
    scratch.copy_shipped(unit_bvh, unit_bvh);
    scratch.write("index.tsv", std::string("# a comment line\n") + header + good_row);
    tp_gesture_db db;
    tp_error err;
    REQUIRE(scratch.load(&db, &err) == 0);
    CHECK(db.unit_count == 1);
    CHECK(tp_gesture_db_performer(&db, "boris") == 0);
    CHECK(tp_gesture_db_performer(&db, "nobody") == -1);
    const char *names[1];
    tp_gesture_db_performer_names(&db, names);
    CHECK(std::string(names[0]) == "boris");
    CHECK(db.units[0].impact_frame == 160);
    tp_gesture_db_free(&db);
}

TEST_CASE("a left-hand capture is mirrored into the right-arm convention")
{
    /* The shipped left arm holds the mirrored ready pose: read as a left-hand
     * stroke it must give the right arm's ready pose in every frame. */
    scratch_db scratch;
    scratch.copy_shipped(unit_bvh, unit_bvh);
    scratch.write("index.tsv", header + replaced(good_row, "\tright\t", "\tleft\t"));
    tp_gesture_db db;
    tp_error err;
    REQUIRE(scratch.load(&db, &err) == 0);
    shipped_db s;
    const tp_gesture_unit *right =
        tp_gesture_db_find(&s.db, TP_GERMAN, TP_LEGATO, TP_ONE_THIRD, 1);
    REQUIRE(right);
    for (int f = 0; f < db.units[0].frame_count; f += 40)
        for (int i = 0; i < TP_ARM_DOF; i++)
            CHECK(db.units[0].angles_rad[f * TP_ARM_DOF + i] ==
                  Approx(right->angles_rad[i]).margin(1e-4));
    tp_gesture_db_free(&db);
}

/* The stick tip of the right arm by the generic BVH forward kinematics. */
static void bvh_right_tip(const tp_bvh &bvh, int frame, double tip[3])
{
    std::vector<double> position(3 * bvh.joint_count), rotation(9 * bvh.joint_count);
    tp_bvh_forward_kinematics(&bvh, frame, (double(*)[3])position.data(),
                              (double(*)[9])rotation.data());
    for (int j = 0; j < bvh.joint_count; j++)
        if (bvh.joints[j].end_site &&
            std::string(bvh.joints[bvh.joints[j].parent].name) == "RightStick")
            for (int k = 0; k < 3; k++)
                tip[k] = position[3 * j + k];
}

TEST_CASE("a capture with another channel order and no forearm joint gives the same tips")
{
    /* RightShoulder's values read as X, Y, Z rotations instead of Y, Z, X
     * (the loader must decompose the rotation into the model's Y, Z, X), and
     * the forearm roll carried by the elbow (Yrotation Xrotation, no
     * RightForearm joint). */
    std::string text = slurp(std::string(shipped_dir) + "/" + unit_bvh);
    text = replaced(text, "CHANNELS 3 Yrotation Zrotation Xrotation\n    JOINT RightElbow",
                    "CHANNELS 3 Xrotation Yrotation Zrotation\n    JOINT RightElbow");
    text = replaced(text,
                    "CHANNELS 1 Yrotation\n      JOINT RightForearm\n      {\n"
                    "        OFFSET -0.13592 0.00000 0.00000\n        CHANNELS 1 Xrotation\n"
                    "        JOINT RightWrist\n        {\n          OFFSET -0.13592",
                    "CHANNELS 2 Yrotation Xrotation\n        JOINT RightWrist\n        {\n"
                    "          OFFSET -0.27184");
    text = replaced(text, "    }\n  }\n  JOINT LeftShoulder", "  }\n  JOINT LeftShoulder");
    scratch_db scratch;
    scratch.write(unit_bvh, text);
    scratch.write("index.tsv", std::string(header) + good_row);
    tp_gesture_db db;
    tp_error err;
    REQUIRE(scratch.load(&db, &err) == 0);
    tp_bvh bvh;
    REQUIRE(tp_bvh_read((scratch.dir + "/" + unit_bvh).c_str(), &bvh, &err) == 0);
    CHECK(tp_bvh_find_joint(&bvh, "RightForearm") == -1);
    tp_skeleton sk;
    tp_skeleton_build(&sk, 1.76, 74.0, TP_GERMAN);
    for (int f = 0; f < bvh.frame_count; f += 20) {
        double expected[3];
        bvh_right_tip(bvh, f, expected);
        tp_arm_pose pose;
        tp_arm_fk(&sk, TP_RIGHT, db.units[0].angles_rad + f * TP_ARM_DOF, &pose);
        for (int k = 0; k < 3; k++)
            CHECK(pose.tip_m[k] == Approx(expected[k]).margin(1e-4));
    }
    tp_bvh_free(&bvh);
    tp_gesture_db_free(&db);
}

TEST_CASE("an index without a needed column is an error on its header line")
{
    scratch_db scratch;
    scratch.copy_shipped(unit_bvh, unit_bvh);
    scratch.write("index.tsv", replaced(header, "\ttempo_bpm", "\ttempo") + good_row);
    int line = 0;
    std::string message = load_error(scratch, &line);
    CHECK(line == 1);
    CHECK(message.find("index.tsv:1: error: the header lacks the column 'tempo_bpm'") !=
          std::string::npos);
}

TEST_CASE("an unknown grip, variation, location or hand is an error at its field")
{
    scratch_db scratch;
    scratch.copy_shipped(unit_bvh, unit_bvh);
    const char *const cases[4][2] = {{"\tgerman\t", "\tamerican\t"},
                                     {"\tlegato\t", "\tlegatissimo\t"},
                                     {"\tone_third\t", "\tedge\t"},
                                     {"\tright\t", "\tboth\t"}};
    const char *const words[4] = {"grip 'american'", "variation 'legatissimo'",
                                  "location 'edge'", "hand 'both'"};
    for (int c = 0; c < 4; c++) {
        scratch.write("index.tsv", header + replaced(good_row, cases[c][0], cases[c][1]));
        int line = 0;
        std::string message = load_error(scratch, &line);
        INFO(message);
        CHECK(line == 2);
        CHECK(message.find(std::string("unknown ") + words[c]) != std::string::npos);
    }
}

TEST_CASE("a non-number or an impact outside the unit is an error on its row")
{
    scratch_db scratch;
    scratch.copy_shipped(unit_bvh, unit_bvh);
    scratch.write("index.tsv", header + replaced(good_row, "\t90\t", "\tfast\t"));
    std::string message = load_error(scratch);
    CHECK(message.find("index.tsv:2:") != std::string::npos);
    CHECK(message.find("tempo_bpm: expected a non-negative number, found 'fast'") !=
          std::string::npos);
    scratch.write("index.tsv", header + replaced(good_row, "\t160\t", "\t241\t"));
    message = load_error(scratch);
    CHECK(message.find("impact_frame 241: expected a frame inside") != std::string::npos);
}

TEST_CASE("a row with too few fields is an error on its line")
{
    scratch_db scratch;
    scratch.write("index.tsv", std::string(header) + "only\tthree\tfields\n");
    int line = 0;
    std::string message = load_error(scratch, &line);
    CHECK(line == 2);
    CHECK(message.find("lacking") != std::string::npos);
}

TEST_CASE("a missing BVH file is an error on the index line that names it")
{
    scratch_db scratch;
    scratch.write("index.tsv", std::string(header) + good_row);
    int line = 0;
    std::string message = load_error(scratch, &line);
    CHECK(line == 2);
    CHECK(message.find("cannot open boris-german-legato-one_third.bvh") != std::string::npos);
}

TEST_CASE("a BVH lacking a needed joint is an error on the index line")
{
    scratch_db scratch;
    std::string text = slurp(std::string(shipped_dir) + "/" + unit_bvh);
    scratch.write(unit_bvh, replaced(text, "JOINT RightWrist", "JOINT RightHand"));
    scratch.write("index.tsv", std::string(header) + good_row);
    int line = 0;
    std::string message = load_error(scratch, &line);
    CHECK(line == 2);
    CHECK(message.find("lacks the joint RightWrist") != std::string::npos);
}

TEST_CASE("a malformed BVH is an error at its own line, naming the index row")
{
    scratch_db scratch;
    std::string text = slurp(std::string(shipped_dir) + "/" + unit_bvh);
    scratch.write(unit_bvh, replaced(text, "OFFSET -0.02000", "OFFSET minus"));
    scratch.write("index.tsv", std::string(header) + good_row);
    std::string message = load_error(scratch);
    CHECK(message.find(unit_bvh + std::string(":8:")) != std::string::npos);
    CHECK(message.find("(index.tsv line 2)") != std::string::npos);
}

TEST_CASE("frames or frame rate that disagree with the BVH are errors")
{
    scratch_db scratch;
    scratch.copy_shipped(unit_bvh, unit_bvh);
    scratch.write("index.tsv", header + replaced(good_row, "\t241\t", "\t240\t"));
    CHECK(load_error(scratch).find("frames 240: the BVH file has 241") != std::string::npos);
    scratch.write("index.tsv", header + replaced(good_row, "\t240\t", "\t120\t"));
    CHECK(load_error(scratch).find("frame_rate_hz 120") != std::string::npos);
}

TEST_CASE("a unit listed twice and a performer with two builds are errors")
{
    scratch_db scratch;
    scratch.copy_shipped(unit_bvh, unit_bvh);
    scratch.write("index.tsv", std::string(header) + good_row + good_row);
    int line = 0;
    CHECK(load_error(scratch, &line).find("already listed") != std::string::npos);
    CHECK(line == 3);
    scratch.write("index.tsv",
                  std::string(header) + good_row +
                      replaced(replaced(good_row, "legato", "tenuto"), "1.76", "1.80"));
    CHECK(load_error(scratch).find("height and mass differ") != std::string::npos);
}

TEST_CASE("an empty index or a missing directory is an error")
{
    scratch_db scratch;
    scratch.write("index.tsv", "");
    CHECK(load_error(scratch).find("no header row") != std::string::npos);
    scratch.write("index.tsv", header);
    CHECK(load_error(scratch).find("no units listed") != std::string::npos);
    tp_gesture_db db;
    tp_error err;
    CHECK(tp_gesture_db_load("/nonexistent/gestures", &db, &err) == -1);
    CHECK(std::string(err.file) == "/nonexistent/gestures/index.tsv");
}

TEST_CASE("a FIFO in the database directory is refused at once, not waited on")
{
    scratch_db scratch;
    REQUIRE(mkfifo((scratch.dir + "/" + unit_bvh).c_str(), 0644) == 0);
    scratch.files.push_back(unit_bvh);
    scratch.write("index.tsv", std::string(header) + good_row);
    CHECK(load_error(scratch).find("refused: not a regular file") != std::string::npos);
    scratch_db fifo_index;
    REQUIRE(mkfifo((fifo_index.dir + "/index.tsv").c_str(), 0644) == 0);
    fifo_index.files.push_back("index.tsv");
    CHECK(load_error(fifo_index).find("index.tsv: error: refused: not a regular file") !=
          std::string::npos);
}

TEST_CASE("a symbolic link in the database directory is not followed")
{
    scratch_db scratch;
    scratch.copy_shipped(unit_bvh, "real.bvh");
    REQUIRE(symlink("real.bvh", (scratch.dir + "/" + unit_bvh).c_str()) == 0);
    scratch.files.push_back(unit_bvh);
    scratch.write("index.tsv", std::string(header) + good_row);
    CHECK(load_error(scratch).find("refused: a symbolic link") != std::string::npos);
}

TEST_CASE("a file path leaving the database directory is refused")
{
    scratch_db scratch;
    scratch.write("index.tsv", header + replaced(good_row, unit_bvh, "../secret.bvh"));
    CHECK(load_error(scratch).find("expected a relative path inside") != std::string::npos);
}

/* Horizontal travel of the tip while it descends the last `height_m` to the
 * head before the impact, m. */
static double descent_drift_m(const tp_skeleton &sk, const tp_gesture_unit &unit,
                              double height_m)
{
    double at_head[3], above[3];
    int f = unit.impact_frame;
    while (f > 0 && tip_height(sk, unit, f) - TP_MALLET_RADIUS_M < 0)
        f--;
    unit_tip(sk, unit, f, at_head);
    while (f > 0 && tip_height(sk, unit, f) - TP_MALLET_RADIUS_M < height_m)
        f--;
    unit_tip(sk, unit, f, above);
    return std::hypot(above[0] - at_head[0], above[1] - at_head[1]);
}

TEST_CASE("the vertical accent descends more steeply than the accent")
{
    shipped_db s;
    for (int u = 0; u < s.db.unit_count; u++) {
        const tp_gesture_unit &accent = s.db.units[u];
        if (accent.variation != TP_ACCENT)
            continue;
        const tp_gesture_unit *vertical = tp_gesture_db_find(
            &s.db, accent.grip, TP_VERTICAL_ACCENT, accent.location, accent.performer);
        REQUIRE(vertical);
        INFO(vertical->file);
        tp_skeleton sk = s.skeleton(accent);
        CHECK(descent_drift_m(sk, *vertical, 0.1) < 0.5 * descent_drift_m(sk, accent, 0.1));
    }
}
