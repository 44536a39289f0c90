/* tp_pd.h — what the three Pd wrappers share: reading `strike R THETA
 * VELOCITY FORCE` from a message (extra arguments ignored, so the tail of a
 * daemon /impact message fits as it is; DESIGN.md, "Pd objects") and
 * reporting library errors with pd_error. Header-only, included by
 * membrane~.c, strike~.c and sampler~.c. Paper: section 3.3 (mapping).
 */
#ifndef TP_PD_H
#define TP_PD_H

#include "m_pd.h"
#include "tps_common.h"

/* A constructor as class_new takes it (through void (*)(void), which GCC
 * lets match any function type without -Wcast-function-type). */
#define TP_PD_NEW(constructor) ((t_newmethod)(void (*)(void))(constructor))

/* Fills *hit from the arguments; contact_ms is the object's `contact`
 * setting (0: from the velocity). Missing or non-float arguments are an
 * error (returns -1 after pd_error), extras are ignored. */
static inline int tp_pd_read_strike(void *object, const char *name, int argc, t_atom *argv,
                                    double contact_ms, struct tps_strike *hit)
{
    double values[4];
    for (int i = 0; i < 4; i++) {
        if (i >= argc || argv[i].a_type != A_FLOAT) {
            pd_error(object, "%s: strike expects R THETA VELOCITY FORCE "
                             "(r/a 0..1, rad, m/s, N)", name);
            return -1;
        }
        values[i] = atom_getfloat(&argv[i]);
    }
    *hit = (struct tps_strike){values[0], values[1], values[2], values[3], contact_ms};
    struct tps_strike clean;
    if (tps_strike_sanitise(hit, &clean))
        pd_error(object, "%s: strike %g %g %g %g out of range: using %g %g %g %g", name,
                 values[0], values[1], values[2], values[3], clean.r, clean.theta_rad,
                 clean.velocity_mps, clean.force_n);
    *hit = clean;
    return 0;
}

/* pd_error for a setter that returned -1. */
static inline void tp_pd_report(void *object, const char *name, int status,
                                const struct tps_error *err)
{
    if (status != 0)
        pd_error(object, "%s: %s", name, err->msg);
}

/* The `contact MS` setting: 0 (from the velocity) or 0.1..50 ms. */
static inline double tp_pd_contact(void *object, const char *name, t_floatarg ms)
{
    if (ms == 0)
        return 0.0;
    int clamped = 0;
    double value = tps_clamp(ms, 0.1, 50.0, 0.0, &clamped);
    if (clamped)
        pd_error(object, "%s: contact %g ms: expected 0 (from the velocity) or 0.1..50, "
                         "using %g", name, ms, value);
    return value;
}

#endif
