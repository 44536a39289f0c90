/* Impacts for the renderer's tests (tps_render.h): on the one drum of a
 * score without a set, or on a drum of a set. */
#ifndef TEST_SYNTH_EVENTS_HPP
#define TEST_SYNTH_EVENTS_HPP

extern "C" {
#include "tps_render.h"
}

namespace synth_test
{

/* An impact with no drum named: the feedback's own drum and tuning. */
inline tps_render_event impact_at(double time_s, double r, double theta_rad,
                                  double velocity_mps, double force_n, double contact_ms = 0.0)
{
    tps_render_event e = {};
    e.time_s = time_s;
    e.r = r;
    e.theta_rad = theta_rad;
    e.velocity_mps = velocity_mps;
    e.force_n = force_n;
    e.contact_ms = contact_ms;
    return e;
}

/* The impact e on drum `drum` of a set: its tuning, head radius and place. */
inline tps_render_event on_drum(tps_render_event e, int drum, double pitch_hz, double radius_m,
                                double x_m, double y_m)
{
    e.drum = drum;
    e.pitch_hz = pitch_hz;
    e.radius_m = radius_m;
    e.x_m = x_m;
    e.y_m = y_m;
    return e;
}

} // namespace synth_test

#endif
