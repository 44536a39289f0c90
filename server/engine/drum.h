/* drum.h — the timpani head and the kettle's rim as contact surfaces, and the
 * features of every stick-head contact (the paper's section 3.3: collisions
 * between the sticks and the drum membrane give the impact's position,
 * velocity and force).
 *
 * In: the body's world and mallet tips (body.h), once before and once after
 * every step. Out: contact reports: at the moment the peak force is known
 * (onset time, hand, position, approach speed, peak force) and at the end of
 * the contact (duration, impulse).
 *
 * The head is the disc of radius a in the plane z = 0 centred on the origin
 * (skeleton.h's world frame); the rim is a torus around it, slightly above.
 * A set of drums (drum_set.h) is a set of such heads and rims in an arc
 * around the player, each with its own radius; the contacts say which head
 * they are on.
 */
#ifndef TP_DRUM_H
#define TP_DRUM_H

#include "body.h"
#include "drum_set.h"

#ifdef __cplusplus
extern "C" {
#endif

struct tp_drum_config {
    double radius_m;           /* head radius a (default 0.33) */
    double tension_npm;        /* membrane tension T, N/m */
    double contact_radius_m;   /* radius b of the felt's contact patch */
    double felt_stiffness_npm; /* the felt ball's own stiffness, in series */
    double damping_ratio;      /* of the contact spring with the mallet's mass */
    double mallet_mass_kg;     /* the mass the contact spring carries, kg */
};

/* Fills the defaults (see drum.c for the numbers and their sources). */
void tp_drum_config_default(struct tp_drum_config *config);

/* The contact spring's stiffness (N/m) and damping (N s/m) for a stroke at
 * r_m from the head's centre. */
double tp_drum_stiffness_npm(const struct tp_drum_config *config, double r_m);
double tp_drum_damping_nspm(const struct tp_drum_config *config, double r_m);

enum tp_contact_report_kind { TP_CONTACT_PEAK, TP_CONTACT_END };

struct tp_contact_report {
    enum tp_contact_report_kind kind;
    enum tp_hand hand;
    int drum;            /* the head, 0-based place in the set (0 for the one drum) */
    double onset_s;      /* when the tip met the head (interpolated in the step) */
    double x_m, y_m;     /* where, from the head's centre, +x towards the player */
    double r;            /* distance / radius */
    double theta_rad;    /* atan2(y, x) */
    double velocity_mps; /* the tip's approach speed along the normal at onset */
    double force_n;      /* peak normal force */
    double contact_ms;   /* duration (TP_CONTACT_END) */
    double impulse_ns;   /* integral of the normal force (TP_CONTACT_END) */
    double depth_m;      /* deepest penetration of the tip into the head */
};

#define TP_DRUM_MAX_REPORTS 8

struct tp_drum;

/* One head (config's radius) at the origin, tuned to the default pitch. */
struct tp_drum *tp_drum_new(const struct tp_drum_config *config);
void tp_drum_free(struct tp_drum *drum);

/* Makes the heads those of a set, placed around the player's turning axis at (axis_x_m,
 * 0) by tp_drum_set_place; each has the config's spring with its own radius,
 * and its first tuning. Between steps; allocates nothing. */
void tp_drum_place_set(struct tp_drum *drum, const struct tp_drum_set *set, double axis_x_m);

/* The heads: how many, where one stands and its radius, its tuning. */
int tp_drum_head_count(const struct tp_drum *drum);
void tp_drum_head_place(const struct tp_drum *drum, int head, double centre_m[2],
                        double *radius_m);
double tp_drum_pitch_hz(const struct tp_drum *drum, int head);

/* Before a step at time now_s (the state's time): contact joints for every
 * tip touching a head or a rim. hand_mask: bit h set for each hand to
 * collide (a free mallet is one body: pass 1 << TP_RIGHT). */
void tp_drum_collide(struct tp_drum *drum, const struct tp_body *body, double now_s,
                     double step_s, unsigned hand_mask);

/* After that step: reads the contact forces, updates the contacts, writes up
 * to TP_DRUM_MAX_REPORTS reports into out and returns their number. */
int tp_drum_after_step(struct tp_drum *drum, double step_s,
                       struct tp_contact_report out[TP_DRUM_MAX_REPORTS]);

/* Forgets all contacts (after the body was reset). */
void tp_drum_clear(struct tp_drum *drum);

/* The current penetration of a tip into the head, m (0 when not touching). */
double tp_drum_penetration_m(const struct tp_drum *drum, enum tp_hand hand);

#ifdef __cplusplus
}
#endif

#endif
