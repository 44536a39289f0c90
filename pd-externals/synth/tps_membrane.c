/* tps_membrane.c — modal synthesis of a circular membrane (see
 * tps_membrane.h). Paper: section 4.1, the physics-based sound feedback.
 *
 * Loss model (stated): the lossy wave equation u_tt = c^2 lap u - 2 s0 u_t
 * + 2 s1 lap u_t (Bilbao, "Numerical Sound Synthesis", Wiley 2009) gives
 * mode k the decay rate alpha_k = s0 + s1' f_k^2. The principal mode's rate
 * alpha_p = 3 ln 10 / resonance is split 3/4 frequency-independent, 1/4
 * frequency-dependent, so alpha_k = alpha_p (3/4 + 1/4 (f_k / f_p)^2):
 * higher modes die sooner. In the timpani model the (0,n) modes radiate as
 * monopoles and lose 9 alpha_p more (Fletcher & Rossing 1998: the (0,1) mode radiates efficiently
 * and dies fast; the factor is an estimate).
 */
#include "tps_membrane.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "tps_bessel.h"

#define LANE_PADDING 16   /* modes are padded to a multiple of this */
#define FLUSH_FRAMES 64   /* tiny states are flushed to zero this often */
#define UNROLL_FRAMES 8   /* samples computed per pass over the modes */
#define TINY_STATE 1e-20f /* far below audibility, far above denormals */
/* The level law (tps_common.h). A strike's modes get the amplitudes
 * a_k = g J_m(j_mn r) cos(m theta) * contact spectrum, with g such that the
 * estimate of their sum's peak sqrt(L1 L2), between the modes all in phase
 * (L1 = sum |a_k|) and their energy (L2 = sqrt(sum a_k^2)), is the law's
 * peak for the stroke over PEAK_PER_ESTIMATE: what the default drum gives
 * the calibration stroke (4 m/s at r = 0.667, theta 0) per unit of the
 * estimate (measured; tests/unit/test_synth_levels.cpp checks the
 * calibration stroke's level within 0.25 dB). At the beating spot the
 * estimate holds within 0.6 dB from 1 to 20 m/s, so a harder stroke is
 * brighter, not louder. The estimate is taken as at least that of a stroke
 * with the same contact on the beating spot's circle (its mean over theta),
 * so that strokes nearer the rim, which move the head less, sound softer
 * and thinner, and strokes nearer the centre, whose m = 0 modes all start
 * together, are no louder than at the beating spot. */
#define PEAK_PER_ESTIMATE 0.765
#define BEATING_SPOT_R 0.667
/* The first zeros of J_1 and J_0 (Abramowitz & Stegun, table 9.5). */
#define J11 3.831705970207512
#define J01 2.404825557695773

struct tps_membrane {
    double rate_hz;
    double radius_m, tension_npm, density_kgpm2, resonance_s;
    enum tps_membrane_model model;
    int mode_count, lanes;
    struct tps_membrane_mode *modes;
    struct tps_bessel_zero *zeros; /* the lowest zero_count zeros, kept for reuse */
    int zero_count;
    struct tps_bessel_table shapes; /* J_m on 0..the largest zero, every order */
    double *cos_m;                  /* cos(m theta) of a strike, m = 0..its orders */
    float *re, *im;                 /* each mode's phasor state; the output is sum(im) */
    float *c, *s;                   /* r cos w, r sin w */
    double *drive;                  /* a strike's mode amplitudes before scaling */
    double *spot_shape;             /* |mode shape| at the spot, mean over theta */
    double *spot_shape2;            /* mode shape^2 at the spot, mean over theta */
    int strikes_since_process;      /* applied since the last process call */
    int overflow_pending;           /* 1: `overflow` waits for the next process */
    struct tps_strike overflow;     /* the strikes beyond the budget, merged */
    double strongest_overflow_n;    /* the force of the strongest of them */
};

static float *lane_array(int lanes)
{
    size_t bytes = sizeof(float) * (size_t)lanes;
    float *array = aligned_alloc(64, (bytes + 63) / 64 * 64);
    if (array)
        memset(array, 0, bytes);
    return array;
}

static void free_modes(tps_membrane *mb)
{
    free(mb->modes);
    free(mb->re);
    free(mb->im);
    free(mb->c);
    free(mb->s);
    free(mb->drive);
    free(mb->spot_shape);
    free(mb->spot_shape2);
}

/* Frequency of mode (m, n) over that of (1,1). Timpani: Rossing's 65 cm
 * kettledrum for (2,1)..(4,1), 1.50, 1.98, 2.44; (5,1) about 2.9 (Rossing 2000);
 * higher (m,1) continue by the table's mean step 0.46 (estimate); the other
 * modes keep their ideal ratios (estimate: air loading matters most for the
 * low (m,1) modes). */
static double ratio_to_principal(enum tps_membrane_model model, int m, int n, double j)
{
    static const double timpani_m1[] = {1.0, 1.50, 1.98, 2.44, 2.90};
    if (model == TPS_MEMBRANE_TIMPANI && n == 1 && m >= 1)
        return m <= 5 ? timpani_m1[m - 1] : 2.90 + 0.46 * (m - 5);
    return j / J11;
}

/* f_11 of the ideal membrane: j_11 / (2 pi a) sqrt(T / S). */
static double ideal_f11_hz(const tps_membrane *mb)
{
    return J11 / (2.0 * M_PI * mb->radius_m) * sqrt(mb->tension_npm / mb->density_kgpm2);
}

/* The Bessel zero of the principal mode: j_11 (the timpani model keeps the
 * (1,1) mode at the ideal membrane's frequency and places the others by
 * their ratios to it) or j_01 (ideal). */
static double principal_zero(enum tps_membrane_model model)
{
    return model == TPS_MEMBRANE_IDEAL ? J01 : J11;
}

double tps_membrane_pitch_hz(const tps_membrane *mb)
{
    double f11 = ideal_f11_hz(mb);
    return mb->model == TPS_MEMBRANE_IDEAL ? f11 * (J01 / J11) : f11;
}

static void update_coefficients(tps_membrane *mb)
{
    double f11 = ideal_f11_hz(mb);
    double f_principal = tps_membrane_pitch_hz(mb);
    double alpha_principal = 3.0 * log(10.0) / mb->resonance_s;
    for (int k = 0; k < mb->mode_count; k++) {
        struct tps_membrane_mode *mode = &mb->modes[k];
        mode->freq_hz =
            f11 * ratio_to_principal(mb->model, mode->m, mode->n, mode->bessel_zero);
        double relative = mode->freq_hz / f_principal;
        double alpha = alpha_principal * (0.75 + 0.25 * relative * relative);
        if (mb->model == TPS_MEMBRANE_TIMPANI && mode->m == 0)
            alpha += 9.0 * alpha_principal;
        mode->t60_s = 3.0 * log(10.0) / alpha;
        double w = 2.0 * M_PI * mode->freq_hz / mb->rate_hz;
        double radius = exp(-alpha / mb->rate_hz);
        int audible = mode->freq_hz < 0.49 * mb->rate_hz;
        mb->c[k] = audible ? (float)(radius * cos(w)) : 0.0f;
        mb->s[k] = audible ? (float)(radius * sin(w)) : 0.0f;
        if (!audible)
            mb->re[k] = mb->im[k] = 0.0f;
    }
}

static int compare_modes(const void *a, const void *b)
{
    const struct tps_membrane_mode *p = a, *q = b;
    if (p->freq_hz != q->freq_hz)
        return p->freq_hz < q->freq_hz ? -1 : 1;
    if (p->m != q->m)
        return p->m - q->m;
    return p->n - q->n;
}

/* The pool of Bessel zeros holds at least `count` (computed once, reused
 * by every later change of mode count or model that fits in it). */
static int ensure_zeros(tps_membrane *mb, int count)
{
    if (count <= mb->zero_count)
        return 0;
    struct tps_bessel_zero *zeros = malloc(sizeof *zeros * (size_t)count);
    if (!zeros || tps_bessel_zeros_sorted(count, zeros) != 0) {
        free(zeros);
        return -1;
    }
    int max_order = 0;
    for (int i = 0; i < count; i++)
        max_order = zeros[i].m > max_order ? zeros[i].m : max_order;
    struct tps_bessel_table shapes;
    double *cos_m = malloc(sizeof *cos_m * (size_t)(max_order + 1));
    if (!cos_m || tps_bessel_table_build(&shapes, max_order, zeros[count - 1].j) != 0) {
        free(zeros);
        free(cos_m);
        return -1;
    }
    free(mb->zeros);
    free(mb->cos_m);
    tps_bessel_table_free(&mb->shapes);
    mb->zeros = zeros;
    mb->zero_count = count;
    mb->shapes = shapes;
    mb->cos_m = cos_m;
    return 0;
}

/* How many of the lowest ideal modes hold the `count` lowest of `model`:
 * the timpani model reorders them, so it draws from a larger pool. */
static int pool_size(enum tps_membrane_model model, int count)
{
    return model == TPS_MEMBRANE_IDEAL ? count : count + count / 2 + 16;
}

/* The `count` lowest modes of `model`, sorted by frequency, in *out (the
 * zero pool must hold pool_size(model, count)). */
static int lowest_modes(const tps_membrane *mb, enum tps_membrane_model model, int count,
                        struct tps_membrane_mode **out)
{
    int pool = pool_size(model, count);
    struct tps_membrane_mode *modes = malloc(sizeof *modes * (size_t)pool);
    if (!modes)
        return -1;
    for (int i = 0; i < pool; i++) {
        const struct tps_bessel_zero *z = &mb->zeros[i];
        modes[i] = (struct tps_membrane_mode){z->m, z->n, z->j, 0, 0};
        modes[i].freq_hz = ratio_to_principal(model, z->m, z->n, z->j);
    }
    qsort(modes, (size_t)pool, sizeof *modes, compare_modes);
    *out = modes;
    return 0;
}

/* The old state of mode (m, n) moves to its new index, through a table
 * indexed by (m, n) of the old modes. */
static void carry_state(const tps_membrane *old, tps_membrane *mb)
{
    int max_m = 0, max_n = 0;
    for (int i = 0; i < old->mode_count; i++) {
        max_m = old->modes[i].m > max_m ? old->modes[i].m : max_m;
        max_n = old->modes[i].n > max_n ? old->modes[i].n : max_n;
    }
    int *index = malloc(sizeof *index * (size_t)(max_m + 1) * (size_t)(max_n + 1));
    if (!index)
        return; /* the new modes start silent */
    for (int i = 0; i < (max_m + 1) * (max_n + 1); i++)
        index[i] = -1;
    for (int i = 0; i < old->mode_count; i++)
        index[old->modes[i].m * (max_n + 1) + old->modes[i].n] = i;
    for (int k = 0; k < mb->mode_count; k++) {
        int m = mb->modes[k].m, n = mb->modes[k].n;
        int i = m <= max_m && n <= max_n ? index[m * (max_n + 1) + n] : -1;
        if (i >= 0) {
            mb->re[k] = old->re[i];
            mb->im[k] = old->im[i];
        }
    }
    free(index);
}

/* Each mode's |J_m(j_mn r) cos(m theta)| and its square at the beating
 * spot, averaged over theta (|cos| 2/pi and cos^2 1/2 for m >= 1). */
static void spot_shapes(const tps_membrane *mb, const struct tps_membrane_mode *modes,
                        int count, double *shape, double *shape2)
{
    for (int k = 0; k < count; k++) {
        double j =
            tps_bessel_table_j(&mb->shapes, modes[k].m, modes[k].bessel_zero * BEATING_SPOT_R);
        shape[k] = fabs(j) * (modes[k].m == 0 ? 1.0 : 2.0 / M_PI);
        shape2[k] = j * j * (modes[k].m == 0 ? 1.0 : 0.5);
    }
}

static int rebuild_modes(tps_membrane *mb, enum tps_membrane_model model, int count)
{
    if (ensure_zeros(mb, pool_size(model, count)) != 0)
        return -1;
    tps_membrane next = *mb;
    next.model = model;
    next.mode_count = count;
    next.lanes = (count + LANE_PADDING - 1) / LANE_PADDING * LANE_PADDING;
    next.re = lane_array(next.lanes);
    next.im = lane_array(next.lanes);
    next.c = lane_array(next.lanes);
    next.s = lane_array(next.lanes);
    next.drive = malloc(sizeof *next.drive * (size_t)count);
    next.spot_shape = malloc(sizeof *next.spot_shape * (size_t)count);
    next.spot_shape2 = malloc(sizeof *next.spot_shape2 * (size_t)count);
    if (!next.re || !next.im || !next.c || !next.s || !next.drive || !next.spot_shape ||
        !next.spot_shape2 || lowest_modes(mb, model, count, &next.modes)) {
        next.modes = NULL;
        free_modes(&next);
        return -1;
    }
    spot_shapes(mb, next.modes, count, next.spot_shape, next.spot_shape2);
    carry_state(mb, &next);
    free_modes(mb);
    *mb = next;
    update_coefficients(mb);
    return 0;
}

tps_membrane *tps_membrane_create(double sample_rate_hz)
{
    tps_membrane *mb = calloc(1, sizeof *mb);
    if (!mb)
        return NULL;
    mb->rate_hz = tps_rate_clamp(sample_rate_hz, NULL);
    mb->radius_m = TPS_MEMBRANE_DEFAULT_RADIUS_M;
    mb->tension_npm = TPS_MEMBRANE_DEFAULT_TENSION_NPM;
    mb->density_kgpm2 = TPS_MEMBRANE_DEFAULT_DENSITY_KGPM2;
    mb->resonance_s = TPS_MEMBRANE_DEFAULT_RESONANCE_S;
    if (rebuild_modes(mb, TPS_MEMBRANE_TIMPANI, TPS_MEMBRANE_DEFAULT_MODES) != 0) {
        tps_membrane_destroy(mb);
        return NULL;
    }
    return mb;
}

tps_membrane *tps_membrane_create_like(const tps_membrane *like, double sample_rate_hz)
{
    tps_membrane *mb = tps_membrane_create(sample_rate_hz);
    if (!mb)
        return NULL;
    mb->radius_m = like->radius_m;
    mb->tension_npm = like->tension_npm;
    mb->density_kgpm2 = like->density_kgpm2;
    mb->resonance_s = like->resonance_s;
    if (rebuild_modes(mb, like->model, like->mode_count) != 0) {
        tps_membrane_destroy(mb);
        return NULL;
    }
    return mb;
}

void tps_membrane_destroy(tps_membrane *membrane)
{
    if (!membrane)
        return;
    free_modes(membrane);
    free(membrane->zeros);
    free(membrane->cos_m);
    tps_bessel_table_free(&membrane->shapes);
    free(membrane);
}

/* Stores the clamped value; -1 with an error naming the range if clamped. */
static int clamped_parameter(double value, double lo, double hi, double *target,
                             const char *what, struct tp_error *err)
{
    int clamped = 0;
    *target = tps_clamp(value, lo, hi, *target, &clamped);
    if (!clamped)
        return 0;
    return tp_error_set(err, "", 0, 0, "%s %g out of range: expected %g..%g, using %g", what,
                        value, lo, hi, *target);
}

int tps_membrane_set_radius(tps_membrane *mb, double radius_m, struct tp_error *err)
{
    int status = clamped_parameter(radius_m, 0.01, 5.0, &mb->radius_m, "radius (m)", err);
    update_coefficients(mb);
    return status;
}

int tps_membrane_set_tension(tps_membrane *mb, double tension_npm, struct tp_error *err)
{
    int status =
        clamped_parameter(tension_npm, 1.0, 1e6, &mb->tension_npm, "tension (N/m)", err);
    update_coefficients(mb);
    return status;
}

int tps_membrane_set_density(tps_membrane *mb, double density_kgpm2, struct tp_error *err)
{
    int status = clamped_parameter(density_kgpm2, 0.001, 100.0, &mb->density_kgpm2,
                                   "density (kg/m^2)", err);
    update_coefficients(mb);
    return status;
}

int tps_membrane_set_mass(tps_membrane *mb, double mass_kg, struct tp_error *err)
{
    double area_m2 = M_PI * mb->radius_m * mb->radius_m;
    double mass = mb->density_kgpm2 * area_m2;
    int status =
        clamped_parameter(mass_kg, 0.001 * area_m2, 100.0 * area_m2, &mass, "mass (kg)", err);
    mb->density_kgpm2 = mass / area_m2;
    update_coefficients(mb);
    return status;
}

int tps_membrane_set_modes(tps_membrane *mb, double modes, struct tp_error *err)
{
    double count = mb->mode_count;
    int status = clamped_parameter(modes, 1, TPS_MEMBRANE_MAX_MODES, &count, "modes", err);
    if (rebuild_modes(mb, mb->model, (int)lrint(count)) != 0)
        return tp_error_set(err, "", 0, 0, "out of memory for %d modes, keeping %d",
                            (int)lrint(count), mb->mode_count);
    return status;
}

int tps_membrane_set_pitch(tps_membrane *mb, double pitch_hz, struct tp_error *err)
{
    double hz = tps_membrane_pitch_hz(mb);
    int status =
        clamped_parameter(pitch_hz, TPS_MIN_PITCH_HZ, TPS_MAX_PITCH_HZ, &hz, "pitch (Hz)", err);
    if (!isfinite(pitch_hz))
        return status; /* the tension stays as it is */
    double wave_speed_mps = 2.0 * M_PI * mb->radius_m * hz / principal_zero(mb->model);
    double tension_npm = mb->density_kgpm2 * wave_speed_mps * wave_speed_mps;
    int clamped = 0;
    mb->tension_npm = tps_clamp(tension_npm, 1.0, 1e6, mb->tension_npm, &clamped);
    update_coefficients(mb);
    if (clamped)
        return tp_error_set(err, "", 0, 0,
                            "pitch %g Hz needs a tension of %g N/m on this head: expected "
                            "1..1e+06, using %g (%g Hz)",
                            hz, tension_npm, mb->tension_npm, tps_membrane_pitch_hz(mb));
    return status;
}

int tps_membrane_set_resonance(tps_membrane *mb, double t60_s, struct tp_error *err)
{
    int status =
        clamped_parameter(t60_s, 0.01, 120.0, &mb->resonance_s, "resonance (s, T60)", err);
    update_coefficients(mb);
    return status;
}

int tps_membrane_set_model(tps_membrane *mb, enum tps_membrane_model model,
                           struct tp_error *err)
{
    if (model != TPS_MEMBRANE_IDEAL && model != TPS_MEMBRANE_TIMPANI)
        return tp_error_set(err, "", 0, 0, "unknown model %d: expected ideal or timpani",
                            (int)model);
    if (model == mb->model)
        return 0;
    if (rebuild_modes(mb, model, mb->mode_count) != 0)
        return tp_error_set(err, "", 0, 0, "out of memory, keeping the old model");
    return 0;
}

int tps_membrane_model_from_name(const char *name, enum tps_membrane_model *model)
{
    if (name && strcmp(name, "ideal") == 0)
        *model = TPS_MEMBRANE_IDEAL;
    else if (name && strcmp(name, "timpani") == 0)
        *model = TPS_MEMBRANE_TIMPANI;
    else
        return -1;
    return 0;
}

/* The unscaled mode amplitudes of a strike into mb->drive (0 above
 * Nyquist); returns the estimate of their peak the level law is applied to
 * (see PEAK_PER_ESTIMATE), at least the beating spot's. */
static double strike_drive(tps_membrane *mb, const struct tps_strike *hit)
{
    /* cos(m theta) by the recurrence cos((m+1) t) = 2 cos t cos(m t) - cos((m-1) t) */
    double cos_theta = cos(hit->theta_rad);
    mb->cos_m[0] = 1.0;
    for (int m = 1; m <= mb->shapes.max_order; m++)
        mb->cos_m[m] =
            m == 1 ? cos_theta : 2.0 * cos_theta * mb->cos_m[m - 1] - mb->cos_m[m - 2];
    double sum = 0.0, energy = 0.0, spot_sum = 0.0, spot_energy = 0.0;
    for (int k = 0; k < mb->mode_count; k++) {
        const struct tps_membrane_mode *mode = &mb->modes[k];
        mb->drive[k] = 0.0;
        if (mb->c[k] == 0.0f && mb->s[k] == 0.0f)
            continue; /* above Nyquist */
        double spectrum = tps_contact_spectrum(mode->freq_hz, hit->contact_ms);
        double shape = tps_bessel_table_j(&mb->shapes, mode->m, mode->bessel_zero * hit->r) *
                       mb->cos_m[mode->m];
        mb->drive[k] = shape * spectrum;
        sum += fabs(mb->drive[k]);
        energy += mb->drive[k] * mb->drive[k];
        spot_sum += mb->spot_shape[k] * fabs(spectrum);
        spot_energy += mb->spot_shape2[k] * spectrum * spectrum;
    }
    double estimate = sqrt(sum * sqrt(energy)), spot = sqrt(spot_sum * sqrt(spot_energy));
    return estimate > spot ? estimate : spot;
}

/* Adds a sanitised strike's response to every mode below Nyquist; a mode
 * pushed past TPS_MEMBRANE_MODE_CEILING is scaled back onto it. */
static void apply_strike(tps_membrane *mb, const struct tps_strike *hit)
{
    double estimate = strike_drive(mb, hit);
    if (!(estimate > 0.0))
        return;
    double scale =
        tps_stroke_peak(hit->velocity_mps, hit->force_n) / (PEAK_PER_ESTIMATE * estimate);
    const float ceiling = (float)TPS_MEMBRANE_MODE_CEILING;
    for (int k = 0; k < mb->mode_count; k++) {
        if (mb->drive[k] == 0.0)
            continue;
        /* z = A starts the mode as A r^n sin(w n) in im: zero at the onset */
        mb->re[k] += (float)(scale * mb->drive[k]);
        float level = hypotf(mb->re[k], mb->im[k]);
        if (level > ceiling) {
            mb->re[k] *= ceiling / level;
            mb->im[k] *= ceiling / level;
        }
    }
}

/* A strike beyond the budget: its force joins the overflow strike, which
 * takes the position and contact of the strongest strike merged into it
 * (the rest is sanitised when it is applied). Constant cost. */
static void merge_overflow(tps_membrane *mb, const struct tps_strike *strike)
{
    double force_n = tps_clamp(strike->force_n, 0.0, TPS_MAX_FORCE_N, 0.0, NULL);
    double merged_n = mb->overflow_pending ? mb->overflow.force_n : 0.0;
    if (!mb->overflow_pending || force_n > mb->strongest_overflow_n) {
        mb->overflow = *strike;
        mb->strongest_overflow_n = force_n;
    }
    mb->overflow.force_n = merged_n + force_n;
    mb->overflow_pending = 1;
}

void tps_membrane_strike(tps_membrane *mb, const struct tps_strike *strike)
{
    if (mb->strikes_since_process < TPS_MEMBRANE_STRIKES_PER_BLOCK) {
        struct tps_strike hit;
        tps_strike_sanitise(strike, &hit);
        apply_strike(mb, &hit);
        mb->strikes_since_process++;
    } else
        merge_overflow(mb, strike);
}

/* Runtime choice of the widest SIMD the CPU has (GCC function clones). */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define SIMD_CLONES                                                                            \
    __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define SIMD_CLONES
#endif

/* UNROLL_FRAMES samples of every mode, their sums added into out[]. The loop
 * runs across modes, so each SIMD lane holds one mode; the samples are
 * unrolled inside it and each mode's state is loaded and stored once. */
SIMD_CLONES
static void phasor_pass(int lanes, float *restrict re, float *restrict im,
                        const float *restrict c, const float *restrict s, float *restrict out)
{
    float sum[UNROLL_FRAMES] = {0};
    for (int k = 0; k < lanes; k++) {
        float x = re[k], y = im[k], ck = c[k], sk = s[k];
#pragma GCC unroll 8
        for (int t = 0; t < UNROLL_FRAMES; t++) {
            float next_x = ck * x - sk * y;
            y = sk * x + ck * y;
            x = next_x;
            sum[t] += y;
        }
        re[k] = x;
        im[k] = y;
    }
    for (int t = 0; t < UNROLL_FRAMES; t++)
        out[t] = sum[t];
}

/* One sample of every mode (for block lengths not a multiple of 8). */
static float phasor_step(int lanes, float *restrict re, float *restrict im,
                         const float *restrict c, const float *restrict s)
{
    float sum = 0.0f;
    for (int k = 0; k < lanes; k++) {
        float next_x = c[k] * re[k] - s[k] * im[k];
        im[k] = s[k] * re[k] + c[k] * im[k];
        re[k] = next_x;
        sum += im[k];
    }
    return sum;
}

/* States that decayed below TINY_STATE become exact zeros (no denormals). */
static void flush_tiny(int lanes, float *restrict re, float *restrict im)
{
    for (int k = 0; k < lanes; k++) {
        float magnitude = fabsf(re[k]) + fabsf(im[k]);
        re[k] = magnitude < TINY_STATE ? 0.0f : re[k];
        im[k] = magnitude < TINY_STATE ? 0.0f : im[k];
    }
}

void tps_membrane_process(tps_membrane *mb, float *out, int frames)
{
    if (mb->overflow_pending) {
        struct tps_strike merged;
        tps_strike_sanitise(&mb->overflow, &merged);
        apply_strike(mb, &merged);
        mb->overflow_pending = 0;
    }
    mb->strikes_since_process = 0;
    int done = 0;
    while (done < frames) {
        int chunk = frames - done < FLUSH_FRAMES ? frames - done : FLUSH_FRAMES;
        int t = 0;
        for (; t + UNROLL_FRAMES <= chunk; t += UNROLL_FRAMES)
            phasor_pass(mb->lanes, mb->re, mb->im, mb->c, mb->s, out + done + t);
        for (; t < chunk; t++)
            out[done + t] = phasor_step(mb->lanes, mb->re, mb->im, mb->c, mb->s);
        flush_tiny(mb->lanes, mb->re, mb->im);
        done += chunk;
    }
}

void tps_membrane_clear(tps_membrane *mb)
{
    mb->overflow_pending = 0;
    memset(mb->re, 0, sizeof(float) * (size_t)mb->lanes);
    memset(mb->im, 0, sizeof(float) * (size_t)mb->lanes);
}

int tps_membrane_mode_count(const tps_membrane *mb)
{
    return mb->mode_count;
}

int tps_membrane_mode(const tps_membrane *mb, int k, struct tps_membrane_mode *out)
{
    if (k < 0 || k >= mb->mode_count)
        return -1;
    *out = mb->modes[k];
    return 0;
}

double tps_membrane_sample_rate(const tps_membrane *mb)
{
    return mb->rate_hz;
}

double tps_membrane_mode_level(const tps_membrane *mb, int k)
{
    if (k < 0 || k >= mb->mode_count)
        return 0.0;
    return hypot(mb->re[k], mb->im[k]);
}
