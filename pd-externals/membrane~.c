/* membrane~.c — [membrane~], the Pd wrapper of the modal membrane
 * (synth/tps_membrane.h). In: strike, radius, tension, density, mass, modes,
 * resonance, model, contact, clear messages. Out: one signal outlet.
 * Paper: section 4.1, the physics-based (modal) sound feedback.
 */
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

#define MEMBRANE_SETTER(method, setter, message)                              \
    static void method(t_membrane *x, t_floatarg value)                       \
    {                                                                         \
        struct tps_error err;                                                 \
        tp_pd_report(x, "membrane~ " message, setter(x->membrane, value, &err), &err); \
    }
MEMBRANE_SETTER(membrane_radius, tps_membrane_set_radius, "radius")
MEMBRANE_SETTER(membrane_tension, tps_membrane_set_tension, "tension")
MEMBRANE_SETTER(membrane_density, tps_membrane_set_density, "density")
MEMBRANE_SETTER(membrane_mass, tps_membrane_set_mass, "mass")
MEMBRANE_SETTER(membrane_modes, tps_membrane_set_modes, "modes")
MEMBRANE_SETTER(membrane_resonance, tps_membrane_set_resonance, "resonance")

static void membrane_model(t_membrane *x, t_symbol *name)
{
    enum tps_membrane_model model;
    struct tps_error err;
    if (tps_membrane_model_from_name(name->s_name, &model) != 0)
        pd_error(x, "membrane~: unknown model '%s': expected ideal or timpani", name->s_name);
    else
        tp_pd_report(x, "membrane~ model", tps_membrane_set_model(x->membrane, model, &err), &err);
}

static void membrane_strike(t_membrane *x, t_symbol *s, int argc, t_atom *argv)
{
    (void)s;
    struct tps_strike hit;
    if (tp_pd_read_strike(x, "membrane~", argc, argv, x->contact_ms, &hit) == 0)
        tps_membrane_strike(x->membrane, &hit);
}

static void membrane_contact(t_membrane *x, t_floatarg ms)
{
    x->contact_ms = tp_pd_contact(x, "membrane~", ms);
}

static void membrane_clear(t_membrane *x)
{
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
    if (tps_membrane_sample_rate(x->membrane) != sp[0]->s_sr) {
        tps_membrane *resampled = tps_membrane_create_like(x->membrane, sp[0]->s_sr);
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
    x->membrane = tps_membrane_create(sys_getsr() > 0 ? sys_getsr() : 48000);
    if (!x->membrane) {
        pd_free(&x->object.ob_pd);
        return NULL;
    }
    void (*setters[])(t_membrane *, t_floatarg) = {membrane_radius, membrane_tension,
                                                   membrane_density, membrane_modes,
                                                   membrane_resonance};
    int floats = 0;
    for (int i = 0; i < argc; i++) {
        if (argv[i].a_type == A_SYMBOL)
            membrane_model(x, atom_getsymbol(&argv[i]));
        else if (argv[i].a_type == A_FLOAT && floats < 5)
            setters[floats++](x, atom_getfloat(&argv[i]));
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
    class_addmethod(membrane_class, (t_method)membrane_radius, gensym("radius"), A_FLOAT, 0);
    class_addmethod(membrane_class, (t_method)membrane_tension, gensym("tension"), A_FLOAT, 0);
    class_addmethod(membrane_class, (t_method)membrane_density, gensym("density"), A_FLOAT, 0);
    class_addmethod(membrane_class, (t_method)membrane_mass, gensym("mass"), A_FLOAT, 0);
    class_addmethod(membrane_class, (t_method)membrane_modes, gensym("modes"), A_FLOAT, 0);
    class_addmethod(membrane_class, (t_method)membrane_resonance, gensym("resonance"), A_FLOAT, 0);
    class_addmethod(membrane_class, (t_method)membrane_model, gensym("model"), A_SYMBOL, 0);
    class_addmethod(membrane_class, (t_method)membrane_contact, gensym("contact"), A_FLOAT, 0);
    class_addmethod(membrane_class, (t_method)membrane_clear, gensym("clear"), 0);
}
