/* Fixtures shared by the unit tests: the shipped gesture database, loaded
 * once, and a playing pose of both arms. */
#ifndef TP_TEST_FIXTURES_HPP
#define TP_TEST_FIXTURES_HPP

#include <catch2/catch.hpp>

#include <string>
#include <vector>

extern "C" {
#include "gesture_db.h"
#include "score.h"
#include "skeleton.h"
}

/* data/gestures/, loaded on first use (the tests run from the top of the tree). */
inline const tp_gesture_db &shipped_database()
{
    static tp_gesture_db db;
    static bool loaded = false;
    if (!loaded) {
        tp_error err;
        REQUIRE(tp_gesture_db_load("data/gestures", &db, &err) == 0);
        loaded = true;
    }
    return db;
}

/* The shipped database's performer names, for the score parser. */
inline tp_performer_names shipped_performers()
{
    static std::vector<const char *> names;
    const tp_gesture_db &db = shipped_database();
    if (names.empty()) {
        names.resize(db.performer_count);
        tp_gesture_db_performer_names(&db, names.data());
    }
    return {names.data(), db.performer_count};
}

/* A score parsed from text against the shipped performers (status 0 or -1,
 * err the error), freed at the end of its scope. */
struct score_from_text {
    tp_score score{};
    tp_error err{};
    int status;
    score_from_text(const std::string &text, const char *filename)
    {
        tp_performer_names performers = shipped_performers();
        status = tp_score_parse(text.c_str(), filename, &performers, &score, &err);
    }
    ~score_from_text()
    {
        tp_score_free(&score);
    }
    score_from_text(const score_from_text &) = delete;
    score_from_text &operator=(const score_from_text &) = delete;
    std::string error() const
    {
        char buf[600];
        return tp_error_format(&err, buf, sizeof buf);
    }
};

/* A playing pose: the right arm's angles found by inverse kinematics with the
 * tip 10 cm above the beating spot, the left arm its mirror image. */
inline void playing_pose(const tp_skeleton &sk, double q[TP_HAND_COUNT][TP_ARM_DOF])
{
    double right[TP_ARM_DOF] = {-0.9, 0.3, 0.0, 1.0, -0.3, 0.1, 0.0, 0.0, 0.0};
    const double mobility[TP_ARM_DOF] = {0.3, 0.3, 0.3, 1, 1, 1, 0.5, 0.3, 0.3};
    const double target[3] = {0.2, 0.1, 0.1};
    tp_arm_ik_tip(&sk, TP_RIGHT, target, mobility, right, 0.01, right, 60);
    for (int d = 0; d < TP_ARM_DOF; d++)
        q[TP_RIGHT][d] = right[d];
    tp_arm_mirror(right, q[TP_LEFT]);
}

#endif
