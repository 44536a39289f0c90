/* membrane~.c — [membrane~], the Pd wrapper of the modal membrane
 * (synth/tps_membrane.h). In: strike, radius, tension, density, mass, modes,
 * resonance, pitch, model, contact, clear messages. Out: one signal outlet.
 * Paper: section 4.1, the physics-based (modal) sound feedback.
 */
#include <string.h>

#include "m_pd.h"
#include "tp_pd.h"
#include "tps_membrane.h"

#if PD_FLOATSIZE != 32
#error "[membrane~] processes float blocks: build for single-precision Pd"
#endif

static t_class *membrane_class;

typedef struct {
    t_object object;
    tps_membrane *membrane;
    double contact_ms;
} t_membrane;

/* The float parameters: message, library setter, what a value must be. */
struct membrane_parameter {
    const char *message;
    int (*setter)(tps_membrane *membrane, double value, struct tp_error *err);
    const char *expected;
};

static const struct membrane_parameter membrane_parameters[] = {
    {"radius", tps_membrane_set_radius, "a float, the head's radius in m (0.01..5)"},
    {"tension", tps_membrane_set_tension, "a float, the tension in N/m (1..1e+06)"},
    {"density", tps_membrane_set_density,
     "a float, the surface density in kg/m^2 (0.001..100)"},
    {"modes", tps_membrane_set_modes, "a float, the number of modes (1..4096)"},
    {"resonance", tps_membrane_set_resonance,
     "a float, the T60 of the principal mode in s (0.01..120)"},
    {"mass", tps_membrane_set_mass, "a float, the head's mass in kg"},
    {"pitch", tps_membrane_set_pitch,
     "a float, the pitch heard in Hz (20..4000): (1,1) timpani, (0,1) ideal"},
};

static void membrane_set(t_membrane *x, const struct membrane_parameter *parameter,
                         t_floatarg value)
{
    char name[64];
    struct tp_error err;
    snprintf(name, sizeof name, "membrane~ %s", parameter->message);
    tp_pd_report(x, name, parameter->setter(x->membrane, value, &err), &err);
}

/* radius, tension, density, modes, resonance, mass, pitch: one float each. */
static void membrane_parameter(t_membrane *x, t_symbol *s, int argc, t_atom *argv)
{
    size_t count = sizeof membrane_parameters / sizeof *membrane_parameters;
    for (size_t i = 0; i < count; i++) {
        const struct membrane_parameter *parameter = &membrane_parameters[i];
        t_float value = 0;
        if (strcmp(s->s_name, parameter->message) == 0 &&
            tp_pd_one_float(x, "membrane~", parameter->message, parameter->expected, argc, argv,
                            &value) == 0)
            membrane_set(x, parameter, value);
    }
}

static void membrane_model_named(t_membrane *x, t_symbol *name)
{
    enum tps_membrane_model model;
    struct tp_error err;
    if (tps_membrane_model_from_name(name->s_name, &model) != 0)
        pd_error(x, "membrane~: unknown model '%s': expected ideal or timpani", name->s_name);
    else
        tp_pd_report(x, "membrane~ model", tps_membrane_set_model(x->membrane, model, &err),
                     &err);
}

static void membrane_model(t_membrane *x, t_symbol *s, int argc, t_atom *argv)
{
    (void)s;
    t_symbol *name;
    if (tp_pd_one_symbol(x, "membrane~", "model", "ideal or timpani", argc, argv, &name) == 0)
        membrane_model_named(x, name);
}

static void membrane_strike(t_membrane *x, t_symbol *s, int argc, t_atom *argv)
{
    (void)s;
    struct tps_strike hit;
    if (tp_pd_read_strike(x, "membrane~", argc, argv, x->contact_ms, &hit) == 0)
        tps_membrane_strike(x->membrane, &hit);
}

static void membrane_contact(t_membrane *x, t_symbol *s, int argc, t_atom *argv)
{
    (void)s;
    t_float ms = 0;
    if (tp_pd_one_float(x, "membrane~", "contact", TP_PD_CONTACT_EXPECTED, argc, argv, &ms) ==
        0)
        x->contact_ms = tp_pd_contact(x, "membrane~", ms);
}

static void membrane_clear(t_membrane *x, t_symbol *s, int argc, t_atom *argv)
{
    (void)s;
    (void)argv;
    if (tp_pd_no_arguments(x, "membrane~", "clear", argc) == 0)
        tps_membrane_clear(x->membrane);
}

static t_int *membrane_perform(t_int *w)
{
    t_membrane *x = (t_membrane *)w[1];
    tps_membrane_process(x->membrane, (t_sample *)w[2], (int)w[3]);
    return w + 4;
}

/* A new rate means new coefficients: rebuild at the rate, same parameters. */
static void membrane_dsp(t_membrane *x, t_signal **sp)
{
    double rate_hz = tp_pd_rate(x, "membrane~", sp[0]->s_sr);
    if (tps_membrane_sample_rate(x->membrane) != rate_hz) {
        tps_membrane *resampled = tps_membrane_create_like(x->membrane, rate_hz);
        if (resampled) {
            tps_membrane_destroy(x->membrane);
            x->membrane = resampled;
        } else
            pd_error(x, "membrane~: out of memory at %g Hz", sp[0]->s_sr);
    }
    dsp_add(membrane_perform, 3, x, sp[0]->s_vec, (t_int)sp[0]->s_n);
}

/* [membrane~ RADIUS TENSION DENSITY MODES RESONANCE], floats in this order
 * (any may be left out), and a model name anywhere. */
static void *membrane_new(t_symbol *s, int argc, t_atom *argv)
{
    (void)s;
    t_membrane *x = (t_membrane *)pd_new(membrane_class);
    x->membrane = tps_membrane_create(sys_getsr() > 0 ? sys_getsr() : TPS_DEFAULT_RATE_HZ);
    if (!x->membrane) {
        pd_free(&x->object.ob_pd);
        return NULL;
    }
    int floats = 0;
    for (int i = 0; i < argc; i++) {
        if (argv[i].a_type == A_SYMBOL)
            membrane_model_named(x, atom_getsymbol(&argv[i]));
        else if (argv[i].a_type == A_FLOAT && floats < 5)
            membrane_set(x, &membrane_parameters[floats++], atom_getfloat(&argv[i]));
        else
            pd_error(x,
                     "membrane~: creation argument %d ignored: expected at most 5 floats "
                     "(RADIUS TENSION DENSITY MODES RESONANCE) and a model",
                     i + 1);
    }
    outlet_new(&x->object, &s_signal);
    return x;
}

static void membrane_free(t_membrane *x)
{
    tps_membrane_destroy(x->membrane);
}

void membrane_tilde_setup(void)
{
    membrane_class = class_new(gensym("membrane~"), TP_PD_NEW(membrane_new),
                               (t_method)membrane_free, sizeof(t_membrane), 0, A_GIMME, 0);
    class_addmethod(membrane_class, (t_method)membrane_dsp, gensym("dsp"), A_CANT, 0);
    class_addmethod(membrane_class, (t_method)membrane_strike, gensym("strike"), A_GIMME, 0);
    for (size_t i = 0; i < sizeof membrane_parameters / sizeof *membrane_parameters; i++)
        class_addmethod(membrane_class, (t_method)membrane_parameter,
                        gensym(membrane_parameters[i].message), A_GIMME, 0);
    class_addmethod(membrane_class, (t_method)membrane_model, gensym("model"), A_GIMME, 0);
    class_addmethod(membrane_class, (t_method)membrane_contact, gensym("contact"), A_GIMME, 0);
    class_addmethod(membrane_class, (t_method)membrane_clear, gensym("clear"), A_GIMME, 0);
}
