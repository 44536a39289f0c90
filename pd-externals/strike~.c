/* strike~.c — [strike~], the Pd wrapper of the signal-based drum
 * (synth/tps_signal.h). In: strike, pitch, decay, brightness, contact
 * messages. Out: one signal outlet.
 * Paper: section 4.1, the signal-based sound feedback.
 */
#include "m_pd.h"
#include "tp_pd.h"
#include "tps_signal.h"

#if PD_FLOATSIZE != 32
#error "[strike~] processes float blocks: build for single-precision Pd"
#endif

static t_class *strike_class;

typedef struct {
    t_object object;
    tps_signal *drum;
    double pitch_hz, decay_s, brightness, contact_ms;
} t_strike;

/* Re-applies the parameters (already reported when set) to a new drum. */
static void strike_apply(t_strike *x)
{
    tps_signal_set_pitch(x->drum, x->pitch_hz, NULL);
    tps_signal_set_decay(x->drum, x->decay_s, NULL);
    tps_signal_set_brightness(x->drum, x->brightness, NULL);
}

#define STRIKE_SETTER(method, setter, field, message)                         \
    static void method(t_strike *x, t_floatarg value)                         \
    {                                                                         \
        struct tps_error err;                                                 \
        x->field = value;                                                     \
        tp_pd_report(x, "strike~ " message, setter(x->drum, value, &err), &err); \
    }
STRIKE_SETTER(strike_pitch, tps_signal_set_pitch, pitch_hz, "pitch")
STRIKE_SETTER(strike_decay, tps_signal_set_decay, decay_s, "decay")
STRIKE_SETTER(strike_brightness, tps_signal_set_brightness, brightness, "brightness")

static void strike_contact(t_strike *x, t_floatarg ms)
{
    x->contact_ms = tp_pd_contact(x, "strike~", ms);
}

static void strike_strike(t_strike *x, t_symbol *s, int argc, t_atom *argv)
{
    (void)s;
    struct tps_strike hit;
    if (tp_pd_read_strike(x, "strike~", argc, argv, x->contact_ms, &hit) == 0)
        tps_signal_strike(x->drum, &hit);
}

static t_int *strike_perform(t_int *w)
{
    t_strike *x = (t_strike *)w[1];
    tps_signal_process(x->drum, (t_sample *)w[2], (int)w[3]);
    return w + 4;
}

static void strike_dsp(t_strike *x, t_signal **sp)
{
    tps_signal *resampled = tps_signal_sample_rate(x->drum) != sp[0]->s_sr
                                ? tps_signal_create(sp[0]->s_sr)
                                : NULL;
    if (resampled) {
        tps_signal_destroy(x->drum);
        x->drum = resampled;
        strike_apply(x);
    }
    dsp_add(strike_perform, 3, x, sp[0]->s_vec, (t_int)sp[0]->s_n);
}

/* [strike~ PITCH DECAY BRIGHTNESS] (Hz, s, 0..1), each optional. */
static void *strike_new(t_floatarg pitch_hz, t_floatarg decay_s, t_floatarg brightness)
{
    t_strike *x = (t_strike *)pd_new(strike_class);
    x->drum = tps_signal_create(sys_getsr() > 0 ? sys_getsr() : 48000);
    if (!x->drum) {
        pd_free(&x->object.ob_pd);
        return NULL;
    }
    strike_pitch(x, pitch_hz != 0 ? pitch_hz : TPS_SIGNAL_DEFAULT_PITCH_HZ);
    strike_decay(x, decay_s != 0 ? decay_s : TPS_SIGNAL_DEFAULT_DECAY_S);
    strike_brightness(x, brightness != 0 ? brightness : TPS_SIGNAL_DEFAULT_BRIGHTNESS);
    outlet_new(&x->object, &s_signal);
    return x;
}

static void strike_free(t_strike *x)
{
    tps_signal_destroy(x->drum);
}

void strike_tilde_setup(void)
{
    strike_class = class_new(gensym("strike~"), TP_PD_NEW(strike_new), (t_method)strike_free,
                             sizeof(t_strike), 0, A_DEFFLOAT, A_DEFFLOAT, A_DEFFLOAT, 0);
    class_addmethod(strike_class, (t_method)strike_dsp, gensym("dsp"), A_CANT, 0);
    class_addmethod(strike_class, (t_method)strike_strike, gensym("strike"), A_GIMME, 0);
    class_addmethod(strike_class, (t_method)strike_pitch, gensym("pitch"), A_FLOAT, 0);
    class_addmethod(strike_class, (t_method)strike_decay, gensym("decay"), A_FLOAT, 0);
    class_addmethod(strike_class, (t_method)strike_brightness, gensym("brightness"), A_FLOAT, 0);
    class_addmethod(strike_class, (t_method)strike_contact, gensym("contact"), A_FLOAT, 0);
}
