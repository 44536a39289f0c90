/* sampler~.c — [sampler~], the Pd wrapper of the sample player
 * (synth/tps_sampler.h). In: open, strike, pitch (Hz), note (MIDI), contact
 * messages. Out: one signal outlet. Samples load on Pd's main thread at
 * `open` (or at creation, or on a sample-rate change), never in the perform
 * routine.
 * Paper: section 4.1, the sound-replay feedback.
 */
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "m_pd.h"
#include "g_canvas.h"
#include "tp_pd.h"
#include "tps_sampler.h"

#if PD_FLOATSIZE != 32
#error "[sampler~] processes float blocks: build for single-precision Pd"
#endif

static t_class *sampler_class;

/* The sets the instances loaded, by path and rate: an instance created with
 * a set another one holds (the default set of a patch's five drums) shares
 * it instead of reading the files again; an `open` always reads them. An
 * entry is forgotten when its set's last owner gives it up. */
#define SHARED_SETS 16
static struct shared_set {
    char path[4096];
    double rate_hz;
    tps_sample_set *set; /* NULL: a free entry */
} shared_sets[SHARED_SETS];

typedef struct {
    t_object object;
    tps_sampler *sampler;
    t_canvas *canvas; /* relative paths are relative to the patch */
    char path[4096];  /* the loaded set, for reloading at another rate */
    double contact_ms;
} t_sampler;

/* The default set, relative to the directory the external was loaded from:
 * the source tree's data/samples, then an installed share/timpanist/samples. */
static int default_set_path(char *out, size_t size)
{
    static const char *candidates[] = {"../data/samples", "../../share/timpanist/samples",
                                       "../../../share/timpanist/samples", "samples"};
    const char *dir = class_gethelpdir(sampler_class);
    for (size_t i = 0; i < sizeof candidates / sizeof *candidates; i++) {
        snprintf(out, size, "%s/%s", dir, candidates[i]);
        if (access(out, R_OK) == 0)
            return 0;
    }
    return -1;
}

static struct shared_set *shared_entry(const char *path, double rate_hz)
{
    for (int i = 0; i < SHARED_SETS; i++)
        if (shared_sets[i].set && shared_sets[i].rate_hz == rate_hz &&
            strcmp(shared_sets[i].path, path) == 0)
            return &shared_sets[i];
    return NULL;
}

/* Remembers a newly loaded set (in a free entry, else in place of the first). */
static void share_set(const char *path, double rate_hz, tps_sample_set *set)
{
    struct shared_set *entry = shared_entry(path, rate_hz);
    for (int i = 0; !entry && i < SHARED_SETS; i++)
        if (!shared_sets[i].set)
            entry = &shared_sets[i];
    entry = entry ? entry : &shared_sets[0];
    snprintf(entry->path, sizeof entry->path, "%s", path);
    entry->rate_hz = rate_hz;
    entry->set = set;
}

/* The sampler is about to give up its set: forget it if it is the last owner. */
static void release_set(const tps_sampler *sampler)
{
    const tps_sample_set *set = tps_sampler_set(sampler);
    if (tps_sample_set_owners(set) != 1)
        return;
    for (int i = 0; i < SHARED_SETS; i++)
        if (shared_sets[i].set == set)
            shared_sets[i].set = NULL;
}

/* Loads the set at path (or shares the one another instance holds, unless
 * fresh) and gives it to the sampler. */
static void sampler_load(t_sampler *x, const char *path, int fresh)
{
    double rate_hz = tps_sampler_rate(x->sampler);
    struct shared_set *entry = fresh ? NULL : shared_entry(path, rate_hz);
    struct tp_error err;
    tps_sample_set *set =
        entry ? tps_sample_set_share(entry->set) : tps_sample_set_load(path, rate_hz, &err);
    if (!set) {
        char message[600];
        pd_error(x, "sampler~: %s", tp_error_format(&err, message, sizeof message));
        return;
    }
    if (!entry)
        share_set(path, rate_hz, set);
    release_set(x->sampler);
    tps_sampler_use_set(x->sampler, set);
    snprintf(x->path, sizeof x->path, "%s", path);
    struct tp_error first;
    int skipped = tps_sample_set_skipped(set, &first);
    if (skipped > 0 && !entry) {
        char message[600];
        pd_error(x, "sampler~: %d file(s) of %s skipped, the first: %s", skipped, path,
                 tp_error_format(&first, message, sizeof message));
    }
}

static void sampler_open_path(t_sampler *x, t_symbol *path, int fresh)
{
    char full[4096];
    if (path->s_name[0] == '/' || !x->canvas)
        snprintf(full, sizeof full, "%s", path->s_name);
    else
        snprintf(full, sizeof full, "%s/%s", canvas_getdir(x->canvas)->s_name, path->s_name);
    sampler_load(x, full, fresh);
}

static void sampler_open(t_sampler *x, t_symbol *s, int argc, t_atom *argv)
{
    (void)s;
    t_symbol *path;
    if (tp_pd_one_symbol(x, "sampler~", "open",
                         "one symbol, the PATH of a directory of samples or a sound file", argc,
                         argv, &path) == 0)
        sampler_open_path(x, path, 1);
}

static void sampler_strike(t_sampler *x, t_symbol *s, int argc, t_atom *argv)
{
    (void)s;
    struct tps_strike hit;
    if (tp_pd_read_strike(x, "sampler~", argc, argv, x->contact_ms, &hit) == 0)
        tps_sampler_strike(x->sampler, &hit);
}

/* `pitch HZ`: the pitch heard, Hz (0: the set's middle pitch as recorded). */
static void sampler_pitch(t_sampler *x, t_symbol *s, int argc, t_atom *argv)
{
    (void)s;
    struct tp_error err;
    t_float pitch_hz = 0;
    if (tp_pd_one_float(x, "sampler~", "pitch",
                        "a float, the pitch in Hz (20..4000; 0: the set's middle pitch as "
                        "recorded)",
                        argc, argv, &pitch_hz) == 0)
        tp_pd_report(x, "sampler~ pitch", tps_sampler_set_pitch(x->sampler, pitch_hz, &err),
                     &err);
}

/* `note MIDI`: the pitch as a MIDI note (69 = A4 = 440 Hz), 0..127. */
static void sampler_note(t_sampler *x, t_symbol *s, int argc, t_atom *argv)
{
    (void)s;
    struct tp_error err;
    t_float note = 0;
    if (tp_pd_one_float(x, "sampler~", "note", "a float, a MIDI note (0..127)", argc, argv,
                        &note) != 0)
        return;
    int clamped = 0;
    double midi = tps_clamp(note, 0.0, 127.0, 69.0, &clamped);
    if (clamped)
        pd_error(x, "sampler~: note %g out of range: expected 0..127, using %g", note, midi);
    tp_pd_report(x, "sampler~ note",
                 tps_sampler_set_pitch(x->sampler, tps_midi_note_hz(midi), &err), &err);
}

static t_int *sampler_perform(t_int *w)
{
    t_sampler *x = (t_sampler *)w[1];
    tps_sampler_process(x->sampler, (t_sample *)w[2], (int)w[3]);
    return w + 4;
}

/* At another rate the set is loaded again, resampled to it. */
static void sampler_dsp(t_sampler *x, t_signal **sp)
{
    double rate_hz = tp_pd_rate(x, "sampler~", sp[0]->s_sr);
    if (tps_sampler_rate(x->sampler) != rate_hz) {
        tps_sampler *resampled = tps_sampler_create(rate_hz);
        if (resampled) {
            tps_sampler_set_pitch(resampled, tps_sampler_pitch(x->sampler), NULL);
            release_set(x->sampler);
            tps_sampler_destroy(x->sampler);
            x->sampler = resampled;
            if (x->path[0])
                sampler_load(x, x->path, 0);
        } else
            pd_error(x, "sampler~: out of memory at %g Hz", rate_hz);
    }
    dsp_add(sampler_perform, 3, x, sp[0]->s_vec, (t_int)sp[0]->s_n);
}

/* [sampler~ PATH]: PATH optional; without it the default set plays. */
static void *sampler_new(t_symbol *path)
{
    t_sampler *x = (t_sampler *)pd_new(sampler_class);
    x->sampler = tps_sampler_create(sys_getsr() > 0 ? sys_getsr() : TPS_DEFAULT_RATE_HZ);
    if (!x->sampler) {
        pd_free(&x->object.ob_pd);
        return NULL;
    }
    x->canvas = canvas_getcurrent();
    char default_path[4096];
    if (path && path->s_name[0])
        sampler_open_path(x, path, 0);
    else if (default_set_path(default_path, sizeof default_path) == 0)
        sampler_load(x, default_path, 0);
    else
        pd_error(x,
                 "sampler~: no default sample set next to %s (../data/samples or "
                 "../../share/timpanist/samples): send 'open PATH'",
                 class_gethelpdir(sampler_class));
    outlet_new(&x->object, &s_signal);
    return x;
}

static void sampler_free(t_sampler *x)
{
    release_set(x->sampler);
    tps_sampler_destroy(x->sampler);
}

static void sampler_contact(t_sampler *x, t_symbol *s, int argc, t_atom *argv)
{
    (void)s;
    t_float ms = 0;
    if (tp_pd_one_float(x, "sampler~", "contact", TP_PD_CONTACT_EXPECTED, argc, argv, &ms) == 0)
        x->contact_ms = tp_pd_contact(x, "sampler~", ms);
}

void sampler_tilde_setup(void)
{
    sampler_class = class_new(gensym("sampler~"), TP_PD_NEW(sampler_new),
                              (t_method)sampler_free, sizeof(t_sampler), 0, A_DEFSYM, 0);
    class_addmethod(sampler_class, (t_method)sampler_dsp, gensym("dsp"), A_CANT, 0);
    class_addmethod(sampler_class, (t_method)sampler_strike, gensym("strike"), A_GIMME, 0);
    class_addmethod(sampler_class, (t_method)sampler_open, gensym("open"), A_GIMME, 0);
    class_addmethod(sampler_class, (t_method)sampler_pitch, gensym("pitch"), A_GIMME, 0);
    class_addmethod(sampler_class, (t_method)sampler_note, gensym("note"), A_GIMME, 0);
    class_addmethod(sampler_class, (t_method)sampler_contact, gensym("contact"), A_GIMME, 0);
}
