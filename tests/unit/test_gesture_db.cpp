/* The gesture database: the shipped synthetic units and the loader's errors. */
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <string>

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
    CHECK(db.unit_count == 90);
    for (int p = 0; p < db.performer_count; p++)
        for (int g = 0; g < TP_GRIP_COUNT; g++)
            for (int v = 0; v < TP_VARIATION_COUNT; v++)
                for (int l = 0; l < TP_LOCATION_COUNT; l++)
                    CHECK(tp_gesture_db_find(&db, (tp_grip)g, (tp_variation)v,
                                             (tp_location)l, p) != nullptr);
    tp_gesture_db_free(&db);
}
