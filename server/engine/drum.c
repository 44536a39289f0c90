/* drum.c — head and rim contacts, contact feature extraction; see drum.h.
 *
 * In: the body's mallet tips before and after each step. Out: contact
 * reports (onset, position, approach speed, peak force, duration, impulse).
 * Paper section 3.3 (collision detection and the impact features).
 *
 * The contact spring. A membrane of tension T (N/m) fixed on a circle of
 * radius a and loaded by a force F spread over a patch of radius b at
 * distance r0 from the centre deflects under the load by (the static Green's
 * function of the circular membrane, evaluated at the patch's edge)
 *     w = F ln((a^2 - r0^2) / (a b)) / (2 pi T),
 * so its stiffness there is k_membrane = 2 pi T / ln((a^2 - r0^2) / (a b)):
 * 2 pi T / ln(a / b) at the centre, stiffer towards the rim (which is why a
 * stroke near the rim is shorter and brighter). The felt ball is a spring
 * k_felt in series: k = 1 / (1/k_membrane + 1/k_felt).
 * Numbers: the ideal membrane needs T ~ 1.7 kN/m for a 0.33 m head with (1,1) at
 * 150 Hz in vacuo and calls it a lower bound, as air loading lowers the
 * frequencies; a 20-30 % lowering, typical of air-loaded kettledrum modes
 * (Rossing), doubles it: T = 3.5 kN/m. b = 15 mm, a little less than the
 * felt ball's radius (TP_MALLET_RADIUS_M, felt head 2.5-4.5 cm);
 * k_felt = 1e5 N/m (estimate: felt flattens by ~0.5 mm at 50 N). With a =
 * 0.33 m: k ~ 6.7 kN/m at the centre, 8.4 at one third in from the rim,
 * 14 at r/a = 0.9. The mass the spring carries is the mallet's effective
 * mass at the tip, I_fulcrum / L^2 ~ 17 g for the 50 g mallet of
 * skeleton.h, plus a share of the hand's through the fulcrum, so the
 * contact lasts about pi sqrt(m / k) ~ 5-7 ms: the 3-8 ms of Wagner 2006 and Dahl.
 * Damping c = 2 zeta sqrt(k m) with zeta = 0.15 (estimate: a felt mallet
 * rebounds with most of its speed). In ODE's terms, for a step h:
 *     ERP = h k / (h k + c),  CFM = 1 / (h k + c)   (the ODE manual).
 * The contact is frictionless (a felt ball on Mylar slides freely).
 *
 * The rim (counterhoop) is a stiff torus of tube radius 8 mm around the
 * head, 10 mm above it: it stops a tip that misses the head; it is not a head
 * contact and is not reported.
 *
 * A set of drums is a set of such heads and rims, each placed by
 * tp_drum_set_place (drum_set.h) and each with its own radius and spring; all
 * heads lie in the plane z = 0 (players set their drums' heights alike: an
 * estimate). A contact's position is in the frame of the head it is on: from
 * its centre, +x towards the player.
 */
#include "drum.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define RIM_RADIAL_GAP_M 0.01
#define RIM_HEIGHT_M 0.01
#define RIM_TUBE_M 0.008
#define RIM_STIFFNESS_NPM 1e5
#define RIM_DAMPING_NSPM 50.0

enum contact_phase { CONTACT_NONE, CONTACT_TOUCHING, CONTACT_LIFTED };

/* One head of the set: its contact spring (the config with its radius), where
 * it stands, and its tuning. */
struct head {
    struct tp_drum_config config;
    double centre_m[2];
    double towards_player[2]; /* the head's +x in the world's plane */
    int turned;               /* 0 when its +x is the world's (no rotation) */
    double pitch_hz;
};

struct hand_contact {
    enum contact_phase phase;
    int head; /* the head of this contact (valid while not CONTACT_NONE) */
    struct tp_contact_report report;
    int peak_reported;
    double previous_depth_m; /* at the previous collide, negative above the head */
    double depth_m;          /* at this collide */
    double tip_m[3], velocity_mps[3];
    dJointID head_joint;     /* this step's head contact, 0 when none */
    dJointFeedback feedback; /* outlives dWorldStep: read in tp_drum_after_step */
};

struct tp_drum {
    struct tp_drum_config config;
    struct head heads[TP_DRUM_SET_MAX];
    int head_count;
    dJointGroupID group;
    dWorldID world;
    double now_s;
    struct hand_contact hand[TP_HAND_COUNT];
};

void tp_drum_config_default(struct tp_drum_config *config)
{
    config->radius_m = 0.33;          /* the paper's 26-inch drum */
    config->tension_npm = 3500.0;     /* ideal lower bound 1.7 kN/m, air-loaded */
    config->contact_radius_m = 0.015; /* under the felt ball's 17 mm radius */
    config->felt_stiffness_npm = 1e5; /* estimate */
    config->damping_ratio = 0.15;     /* estimate */
    config->mallet_mass_kg = 0.0174;  /* I_fulcrum / L^2 of skeleton.h's mallet */
}

/* ln((a^2 - r0^2) / (a b)) never below this: a load at the very rim still
 * deflects the head over its patch. */
#define MIN_GREEN_LOG 0.3

double tp_drum_stiffness_npm(const struct tp_drum_config *config, double r_m)
{
    double a = config->radius_m;
    double green = log(fmax(a * a - r_m * r_m, 0.0) / (a * config->contact_radius_m));
    double membrane = 2.0 * M_PI * config->tension_npm / fmax(green, MIN_GREEN_LOG);
    return 1.0 / (1.0 / membrane + 1.0 / config->felt_stiffness_npm);
}

double tp_drum_damping_nspm(const struct tp_drum_config *config, double r_m)
{
    return 2.0 * config->damping_ratio *
           sqrt(tp_drum_stiffness_npm(config, r_m) * config->mallet_mass_kg);
}

struct tp_drum *tp_drum_new(const struct tp_drum_config *config)
{
    struct tp_drum *drum = calloc(1, sizeof *drum);
    if (!drum)
        return NULL;
    drum->config = *config;
    drum->head_count = 1;
    drum->heads[0] = (struct head){.config = *config, .pitch_hz = TP_DEFAULT_DRUM_PITCH_HZ};
    drum->heads[0].towards_player[0] = 1.0;
    drum->group = dJointGroupCreate(0);
    tp_drum_clear(drum);
    return drum;
}

void tp_drum_place_set(struct tp_drum *drum, const struct tp_drum_set *set, double axis_x_m)
{
    struct tp_drum_place place[TP_DRUM_SET_MAX];
    tp_drum_set_place(set, axis_x_m, place);
    drum->head_count = set->count;
    for (int i = 0; i < set->count; i++) {
        struct head *head = &drum->heads[i];
        head->config = drum->config;
        head->config.radius_m = set->drums[i].radius_m;
        head->centre_m[0] = place[i].x_m;
        head->centre_m[1] = place[i].y_m;
        head->towards_player[0] = place[i].towards_player[0];
        head->towards_player[1] = place[i].towards_player[1];
        head->turned =
            !(place[i].towards_player[0] == 1.0 && place[i].towards_player[1] == 0.0);
        head->pitch_hz = set->drums[i].pitch_hz;
    }
    for (int h = 0; h < TP_HAND_COUNT; h++)
        if (drum->hand[h].head >= set->count)
            drum->hand[h].phase = CONTACT_NONE;
}

int tp_drum_head_count(const struct tp_drum *drum)
{
    return drum->head_count;
}

void tp_drum_head_place(const struct tp_drum *drum, int head, double centre_m[2],
                        double *radius_m)
{
    centre_m[0] = drum->heads[head].centre_m[0];
    centre_m[1] = drum->heads[head].centre_m[1];
    *radius_m = drum->heads[head].config.radius_m;
}

double tp_drum_pitch_hz(const struct tp_drum *drum, int head)
{
    return drum->heads[head].pitch_hz;
}

void tp_drum_free(struct tp_drum *drum)
{
    if (!drum)
        return;
    dJointGroupDestroy(drum->group);
    free(drum);
}

static dJointID add_contact(struct tp_drum *drum, dBodyID stick, const double pos[3],
                            const double normal[3], double depth, double k, double c,
                            double step_s)
{
    dContact contact;
    memset(&contact, 0, sizeof contact);
    contact.surface.mode = dContactSoftERP | dContactSoftCFM;
    contact.surface.mu = 0.0;
    contact.surface.soft_erp = step_s * k / (step_s * k + c);
    contact.surface.soft_cfm = 1.0 / (step_s * k + c);
    for (int i = 0; i < 3; i++) {
        contact.geom.pos[i] = pos[i];
        contact.geom.normal[i] = normal[i];
    }
    contact.geom.depth = depth;
    dJointID j = dJointCreateContact(drum->world, drum->group, &contact);
    dJointAttach(j, stick, 0);
    return j;
}

/* The tip from the head's centre in the head's frame (+x towards the
 * player). */
static void head_local(const struct head *head, const double tip[3], double local[2])
{
    double dx = tip[0] - head->centre_m[0], dy = tip[1] - head->centre_m[1];
    if (!head->turned) {
        local[0] = dx;
        local[1] = dy;
        return;
    }
    const double *u = head->towards_player;
    local[0] = dx * u[0] + dy * u[1];
    local[1] = -dx * u[1] + dy * u[0];
}

/* The rim of a head: a torus of tube RIM_TUBE_M on the circle of radius
 * a + gap around its centre. */
static void collide_rim(struct tp_drum *drum, const struct head *head, dBodyID stick,
                        const double tip[3], double step_s)
{
    double dx = tip[0] - head->centre_m[0], dy = tip[1] - head->centre_m[1];
    double rho = hypot(dx, dy);
    if (rho < 1e-9)
        return;
    double ring = head->config.radius_m + RIM_RADIAL_GAP_M;
    double centre[3] = {head->centre_m[0] + dx / rho * ring,
                        head->centre_m[1] + dy / rho * ring, RIM_HEIGHT_M};
    double d[3] = {tip[0] - centre[0], tip[1] - centre[1], tip[2] - centre[2]};
    double distance = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    double depth = RIM_TUBE_M + TP_MALLET_RADIUS_M - distance;
    if (depth <= 0 || distance < 1e-9)
        return;
    double normal[3] = {d[0] / distance, d[1] / distance, d[2] / distance};
    double pos[3];
    for (int k = 0; k < 3; k++)
        pos[k] = centre[k] + normal[k] * RIM_TUBE_M;
    add_contact(drum, stick, pos, normal, depth, RIM_STIFFNESS_NPM, RIM_DAMPING_NSPM, step_s);
}

static void start_contact(struct hand_contact *hc, enum tp_hand hand, double now_s,
                          double step_s, const struct tp_drum *drum, int head)
{
    const struct head *on = &drum->heads[head];
    /* the tip crossed the head's surface between the previous state and this
     * one: interpolate the crossing linearly */
    double before = -hc->previous_depth_m, fraction = 1.0;
    if (before > 0 && hc->depth_m + before > 0)
        fraction = before / (hc->depth_m + before);
    struct tp_contact_report *r = &hc->report;
    memset(r, 0, sizeof *r);
    r->hand = hand;
    r->drum = head;
    r->onset_s = now_s - step_s * (1.0 - fraction);
    double local[2];
    head_local(on, hc->tip_m, local);
    r->x_m = local[0];
    r->y_m = local[1];
    r->r = hypot(r->x_m, r->y_m) / on->config.radius_m;
    r->theta_rad = atan2(r->y_m, r->x_m);
    r->velocity_mps = fmax(-hc->velocity_mps[2], 0.0);
    hc->head = head;
    hc->phase = CONTACT_TOUCHING;
    hc->peak_reported = 0;
}

/* The head whose disc the tip is over, with the tip's distance from its
 * centre, or -1 (heads do not overlap). */
static int head_under(const struct tp_drum *drum, const double tip[3], double *rho_m)
{
    for (int i = 0; i < drum->head_count; i++) {
        const struct head *head = &drum->heads[i];
        *rho_m = hypot(tip[0] - head->centre_m[0], tip[1] - head->centre_m[1]);
        if (*rho_m <= head->config.radius_m)
            return i;
    }
    return -1;
}

static void collide_hand(struct tp_drum *drum, const struct tp_body *body, enum tp_hand h,
                         double step_s)
{
    struct hand_contact *hc = &drum->hand[h];
    dBodyID stick = tp_body_stick(body, h);
    tp_body_tip(body, h, hc->tip_m, hc->velocity_mps);
    hc->previous_depth_m = hc->depth_m;
    hc->depth_m = TP_MALLET_RADIUS_M - hc->tip_m[2];
    hc->head_joint = 0;
    for (int i = 0; i < drum->head_count; i++)
        collide_rim(drum, &drum->heads[i], stick, hc->tip_m, step_s);
    double rho = 0.0;
    int head = head_under(drum, hc->tip_m, &rho);
    if (head < 0 || hc->depth_m <= 0) {
        if (hc->phase == CONTACT_LIFTED)
            hc->phase = CONTACT_NONE;
        return;
    }
    if (hc->phase == CONTACT_NONE)
        start_contact(hc, h, drum->now_s, step_s, drum, head);
    const struct tp_drum_config *spring = &drum->heads[head].config;
    double normal[3] = {0, 0, 1};
    double pos[3] = {hc->tip_m[0], hc->tip_m[1], 0.0};
    hc->head_joint =
        add_contact(drum, stick, pos, normal, hc->depth_m, tp_drum_stiffness_npm(spring, rho),
                    tp_drum_damping_nspm(spring, rho), step_s);
    dJointSetFeedback(hc->head_joint, &hc->feedback);
}

void tp_drum_collide(struct tp_drum *drum, const struct tp_body *body, double now_s,
                     double step_s, unsigned hand_mask)
{
    drum->world = tp_body_world(body);
    drum->now_s = now_s;
    for (int h = 0; h < TP_HAND_COUNT; h++)
        if (hand_mask & (1u << h))
            collide_hand(drum, body, (enum tp_hand)h, step_s);
}

static int end_contact(struct hand_contact *hc, double end_s, struct tp_contact_report *out,
                       int n)
{
    struct tp_contact_report *r = &hc->report;
    if (!hc->peak_reported && n < TP_DRUM_MAX_REPORTS) {
        out[n] = *r;
        out[n++].kind = TP_CONTACT_PEAK;
    }
    r->contact_ms = 1000.0 * fmax(end_s - r->onset_s, 0.0);
    if (n < TP_DRUM_MAX_REPORTS) {
        out[n] = *r;
        out[n++].kind = TP_CONTACT_END;
    }
    return n;
}

/* When the tip left the head: the crossing between the previous state (in)
 * and this one (out), or the start of a step in which the head pushed no
 * more (the membrane could not follow the rising tip). */
static double end_time(const struct hand_contact *hc, double now_s, double step_s)
{
    if (hc->head_joint)
        return now_s;
    double inside = hc->previous_depth_m, outside = -hc->depth_m;
    double fraction = inside + outside > 0 ? inside / (inside + outside) : 1.0;
    return now_s - step_s * (1.0 - fraction);
}

static int update_hand(struct hand_contact *hc, enum tp_hand hand, const struct tp_drum *drum,
                       double step_s, struct tp_contact_report *out, int n)
{
    double force = hc->head_joint ? fmax(hc->feedback.f1[2], 0.0) : 0.0;
    if (hc->phase == CONTACT_LIFTED && force > 0) {
        /* pressed into the head again without leaving it: a new contact */
        hc->previous_depth_m = 0;
        start_contact(hc, hand, drum->now_s, step_s, drum, hc->head);
    }
    if (hc->phase != CONTACT_TOUCHING)
        return n;
    struct tp_contact_report *r = &hc->report;
    r->impulse_ns += force * step_s;
    r->depth_m = fmax(r->depth_m, hc->depth_m);
    if (force > r->force_n) {
        r->force_n = force;
    } else if (!hc->peak_reported && r->force_n > 0 && n < TP_DRUM_MAX_REPORTS) {
        out[n] = *r;
        out[n++].kind = TP_CONTACT_PEAK;
        hc->peak_reported = 1;
    }
    if (!hc->head_joint || (force <= 0.0 && r->force_n > 0)) {
        n = end_contact(hc, end_time(hc, drum->now_s, step_s), out, n);
        hc->phase = hc->head_joint ? CONTACT_LIFTED : CONTACT_NONE;
    }
    return n;
}

int tp_drum_after_step(struct tp_drum *drum, double step_s,
                       struct tp_contact_report out[TP_DRUM_MAX_REPORTS])
{
    int n = 0;
    for (int h = 0; h < TP_HAND_COUNT; h++)
        n = update_hand(&drum->hand[h], (enum tp_hand)h, drum, step_s, out, n);
    dJointGroupEmpty(drum->group);
    for (int h = 0; h < TP_HAND_COUNT; h++)
        drum->hand[h].head_joint = 0;
    return n;
}

void tp_drum_clear(struct tp_drum *drum)
{
    dJointGroupEmpty(drum->group);
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        memset(&drum->hand[h], 0, sizeof drum->hand[h]);
        drum->hand[h].depth_m = -1.0;
    }
}

double tp_drum_penetration_m(const struct tp_drum *drum, enum tp_hand hand)
{
    double depth = drum->hand[hand].depth_m;
    return depth > 0 ? depth : 0.0;
}
