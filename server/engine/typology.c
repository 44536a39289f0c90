/* typology.c — see typology.h. */
#include "typology.h"

#include <math.h>
#include <string.h>

static const char *const hand_names[TP_HAND_COUNT] = {"left", "right"};
static const char *const grip_names[TP_GRIP_COUNT] = {"german", "french"};
static const char *const variation_names[TP_VARIATION_COUNT] = {
    "legato", "tenuto", "accent", "vertical_accent", "staccato", "roll"};
static const char *const location_names[TP_LOCATION_COUNT] = {"centre", "one_third", "rim"};
static const char *const dynamic_names[TP_DYNAMIC_COUNT] = {"pp", "p", "mp", "mf", "f", "ff"};

static const char *name_of(const char *const *names, int count, int value)
{
    return value >= 0 && value < count ? names[value] : "?";
}

static int index_of(const char *const *names, int count, const char *word)
{
    for (int i = 0; i < count; i++)
        if (strcmp(names[i], word) == 0)
            return i;
    return -1;
}

const char *tp_hand_name(enum tp_hand hand)
{
    return name_of(hand_names, TP_HAND_COUNT, hand);
}
const char *tp_grip_name(enum tp_grip grip)
{
    return name_of(grip_names, TP_GRIP_COUNT, grip);
}
const char *tp_variation_name(enum tp_variation v)
{
    return name_of(variation_names, TP_VARIATION_COUNT, v);
}
const char *tp_location_name(enum tp_location location)
{
    return name_of(location_names, TP_LOCATION_COUNT, location);
}
const char *tp_dynamic_name(enum tp_dynamic dynamic)
{
    return name_of(dynamic_names, TP_DYNAMIC_COUNT, dynamic);
}

int tp_hand_parse(const char *word, enum tp_hand *out)
{
    if (strcmp(word, "L") == 0 || strcmp(word, "left") == 0)
        *out = TP_LEFT;
    else if (strcmp(word, "R") == 0 || strcmp(word, "right") == 0)
        *out = TP_RIGHT;
    else
        return -1;
    return 0;
}

#define PARSE_BY_TABLE(fn, type, table, count)                                                 \
    int fn(const char *word, type *out)                                                        \
    {                                                                                          \
        int i = index_of(table, count, word);                                                  \
        if (i < 0)                                                                             \
            return -1;                                                                         \
        *out = (type)i;                                                                        \
        return 0;                                                                              \
    }

PARSE_BY_TABLE(tp_grip_parse, enum tp_grip, grip_names, TP_GRIP_COUNT)
PARSE_BY_TABLE(tp_variation_parse, enum tp_variation, variation_names, TP_VARIATION_COUNT)
PARSE_BY_TABLE(tp_dynamic_parse, enum tp_dynamic, dynamic_names, TP_DYNAMIC_COUNT)

int tp_location_parse(const char *word, enum tp_location *out)
{
    if (strcmp(word, "center") == 0) {
        *out = TP_CENTRE;
        return 0;
    }
    int i = index_of(location_names, TP_LOCATION_COUNT, word);
    if (i < 0)
        return -1;
    *out = (enum tp_location)i;
    return 0;
}

double tp_location_radius(enum tp_location location)
{
    switch (location) {
    case TP_CENTRE: return 0.0;
    case TP_ONE_THIRD: return 0.667;
    case TP_RIM: return 0.9;
    default: return 0.667;
    }
}

double tp_dynamic_speed_mps(enum tp_dynamic dynamic)
{
    /* Striking-speed estimates (Dahl 2000, 2004): pp 1-2, mf 3-5, ff 7-10 m/s,
     * spaced about evenly in ratio (1.38 to 1.47 times the softer one's). */
    static const double speed[TP_DYNAMIC_COUNT] = {1.5, 2.1, 2.9, 4.0, 5.8, 8.5};
    return dynamic >= 0 && dynamic < TP_DYNAMIC_COUNT ? speed[dynamic] : 4.0;
}

double tp_dynamic_speed_step_mps(enum tp_dynamic dynamic, double step)
{
    double from = tp_dynamic_speed_mps(dynamic);
    if (!(step > 0) || dynamic < 0 || dynamic + 1 >= TP_DYNAMIC_COUNT)
        return from;
    double to = tp_dynamic_speed_mps((enum tp_dynamic)(dynamic + 1));
    return from * pow(to / from, step < 1 ? step : 1);
}
