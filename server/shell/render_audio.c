/* render_audio.c — the contacts through the chosen sound feedback (the same
 * synthesis code as the Pd externals, pd-externals/synth/), written with
 * libsndfile under a temporary name at the levels the units play them (the
 * level law, pd-externals/synth/tps_common.h) times --gain: never rescaled.
 * A mix beyond full scale is written as it is (clipped in PCM, kept in
 * float) with a warning that says by how much and what would fit it. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "render.h"
#include "tps_render.h"

/* The warning for a mix that passes 0 dBFS; nothing for one that does not. */
static void warn_beyond_full_scale(const struct tp_render_options *opt,
                                   const struct tps_render_report *report)
{
    if (report->peak <= 1.0)
        return;
    double over_db = 20.0 * log10(report->peak);
    int is_float = strcmp(opt->audio_format, "float") == 0;
    fprintf(stderr,
            "timpanistd render: warning: %s peaks at %+.1f dBFS, above full scale: %ld "
            "samples %s; --gain %.1f would fit it%s\n",
            opt->audio, over_db, report->beyond_full_scale,
            is_float ? "beyond it are kept in the float file (they clip when played or "
                       "converted)"
                     : "are clipped",
            floor((opt->gain_db - over_db) * 10.0) / 10.0,
            is_float ? "" : ", or --audio-format float keeps them");
}

/* An impact as the renderer's audio takes it. A score with a `drums` line
 * plays each impact on its drum's voice, at its head's size and tuning and
 * placed by its centre (stereo when there are several drums); without one,
 * the drum fields stay 0 and the sound's own size and tuning play it, mono,
 * as before sets existed (tps_render.h). */
static struct tps_render_event audio_event(const struct tp_impact *c,
                                           const struct tp_drum_set *set)
{
    struct tps_render_event e = {.time_s = c->time_s,
                                 .r = c->r,
                                 .theta_rad = c->theta_rad,
                                 .velocity_mps = c->velocity_mps,
                                 .force_n = c->force_n,
                                 .contact_ms = c->contact_ms};
    if (set && c->drum >= 1 && c->drum <= set->count) {
        e.drum = c->drum;
        e.pitch_hz = c->pitch_hz;
        e.radius_m = set->drums[c->drum - 1].radius_m;
        e.x_m = c->drum_x_m;
        e.y_m = c->drum_y_m;
    }
    return e;
}

int tp_render_write_audio(const struct tp_render_options *opt, const struct tp_contact_log *log,
                          const struct tp_score *score)
{
    struct tps_render_options options;
    tps_render_options_default(&options);
    tps_sound_from_name(opt->sound, &options.sound);
    tps_audio_format_from_name(opt->audio_format, &options.format);
    options.gain_db = opt->gain_db;
    snprintf(options.samples_path, sizeof options.samples_path, "%s/samples", opt->data_dir);
    struct tps_render_event *events = calloc(log->count + 1, sizeof *events);
    if (!events) {
        fprintf(stderr, "timpanistd render: out of memory for --audio\n");
        return 1;
    }
    for (int i = 0; i < log->count; i++)
        events[i] = audio_event(&log->rows[i], score->set_line ? &score->set : NULL);
    char partial[4200];
    tp_render_track_output(opt->audio, partial, sizeof partial);
    struct tp_error err;
    struct tps_render_report report;
    int status = tps_render_file(partial, events, log->count, &options, &report, &err);
    free(events);
    if (status == 0) {
        warn_beyond_full_scale(opt, &report);
        return 0;
    }
    if (strcmp(err.file, partial) == 0)
        snprintf(err.file, sizeof err.file, "%s", opt->audio);
    tp_render_print_error(&err);
    return 1;
}
