/* midi_read.c — tp_midi_read: a Standard MIDI File's chunks checked here,
 * its events read by libsmf (server/doc/score-format.md, "MIDI files").
 *
 * libsmf reports a malformed event through GLib's log, not as a value, and
 * drops the rest of that track; its first message is caught while it reads
 * and becomes the error, with the track chunk it is about.
 */
#include "midi_read.h"

#include <glib.h>
#include <smf.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define HEADER_BYTES 14 /* "MThd", its length, format, tracks, division */
#define CHUNK_HEADER_BYTES 8

int tp_midi_looks_like(const unsigned char *bytes, size_t size)
{
    return size >= 4 && memcmp(bytes, "MThd", 4) == 0;
}

static unsigned long be32(const unsigned char *p)
{
    return (unsigned long)p[0] << 24 | (unsigned long)p[1] << 16 | (unsigned long)p[2] << 8 |
           p[3];
}

static unsigned be16(const unsigned char *p)
{
    return (unsigned)p[0] << 8 | p[1];
}

/* ---- the chunks -------------------------------------------------------------- */

static int check_header(const unsigned char *b, size_t size, const char *path,
                        struct tp_error *err)
{
    if (!tp_midi_looks_like(b, size))
        return tp_error_set(err, path, 0, 0,
                            "not a Standard MIDI File: expected 'MThd' at byte 0");
    if (size < HEADER_BYTES)
        return tp_error_set(err, path, 0, 0,
                            "truncated header chunk: %zu bytes, a header needs %d", size,
                            HEADER_BYTES);
    unsigned long length = be32(b + 4);
    if (length < 6 || length > size - CHUNK_HEADER_BYTES)
        return tp_error_set(err, path, 0, 0,
                            "header chunk length %lu at byte 4: expected 6 (and at most "
                            "the %zu bytes the file has after it)",
                            length, size - CHUNK_HEADER_BYTES);
    unsigned format = be16(b + 8), tracks = be16(b + 10), division = be16(b + 12);
    if (format > 1)
        return tp_error_set(err, path, 0, 0,
                            "format %u at byte 8: expected 0 (one track) or 1 (tracks "
                            "played together)%s",
                            format,
                            format == 2 ? "; format 2 (independent sequences) is not "
                                          "supported"
                                        : "");
    if (tracks == 0)
        return tp_error_set(err, path, 0, 0, "the header at byte 10 announces no tracks");
    if (division == 0)
        return tp_error_set(
            err, path, 0, 0,
            "division 0 at byte 12: expected pulses per quarter note, 1..32767");
    if (division & 0x8000)
        return tp_error_set(err, path, 0, 0,
                            "SMPTE division at byte 12 (%d frames per second, %u pulses a "
                            "frame) is not supported: expected pulses per quarter note",
                            -(int)(signed char)(division >> 8), division & 0xff);
    return 0;
}

/* Walks the chunks after the header: every one whole, and as many track
 * chunks as the header announces. */
static int check_chunks(const unsigned char *b, size_t size, const char *path,
                        struct tp_error *err)
{
    unsigned announced = be16(b + 10);
    unsigned tracks = 0;
    size_t at = CHUNK_HEADER_BYTES + be32(b + 4);
    while (at < size) {
        if (size - at < CHUNK_HEADER_BYTES)
            return tp_error_set(err, path, 0, 0,
                                "truncated chunk header at byte %zu: %zu bytes left, a "
                                "chunk header needs %d",
                                at, size - at, CHUNK_HEADER_BYTES);
        unsigned long length = be32(b + at + 4);
        size_t left = size - at - CHUNK_HEADER_BYTES;
        if (length > left)
            return tp_error_set(err, path, 0, 0,
                                "chunk '%.4s' at byte %zu declares %lu bytes, but only %zu "
                                "follow its header (a truncated file or a wrong length)",
                                (const char *)(b + at), at, length, left);
        if (memcmp(b + at, "MTrk", 4) == 0)
            tracks++;
        at += CHUNK_HEADER_BYTES + length;
    }
    if (tracks < announced)
        return tp_error_set(err, path, 0, 0,
                            "the header announces %u tracks, but the file has %u track "
                            "chunks (truncated?)",
                            announced, tracks);
    return 0;
}

/* ---- libsmf's messages --------------------------------------------------------- */

struct smf_messages {
    char first[160];
};

static void catch_message(const gchar *domain, GLogLevelFlags level, const gchar *message,
                          gpointer data)
{
    (void)domain;
    struct smf_messages *m = data;
    if (!m->first[0] && (level & (G_LOG_LEVEL_CRITICAL | G_LOG_LEVEL_WARNING)))
        snprintf(m->first, sizeof m->first, "%s", message);
}

/* Loads with libsmf; *message is the first of its complaints ("" when none:
 * it truncates a track at a bad event and goes on, so any is an error). */
static smf_t *load_quietly(const unsigned char *b, size_t size, struct smf_messages *messages)
{
    messages->first[0] = '\0';
    GLogFunc previous = g_log_set_default_handler(catch_message, messages);
    smf_t *smf = smf_load_from_memory(b, (int)size);
    g_log_set_default_handler(previous, NULL);
    return smf;
}

/* The track chunk libsmf complains of: each loaded alone behind the file's
 * header. Sets err; returns -1. */
static int blame_track(const unsigned char *b, size_t size, const char *path,
                       const char *whole_message, struct tp_error *err)
{
    size_t at = CHUNK_HEADER_BYTES + be32(b + 4);
    int track = 0;
    while (at + CHUNK_HEADER_BYTES <= size) {
        size_t length = be32(b + at + 4);
        if (memcmp(b + at, "MTrk", 4) == 0) {
            track++;
            unsigned char *alone = malloc(HEADER_BYTES + CHUNK_HEADER_BYTES + length);
            if (!alone)
                break;
            memcpy(alone, b, HEADER_BYTES);
            memcpy(alone + 4, "\0\0\0\6\0\0\0\1", 8); /* format 0, one track */
            memcpy(alone + HEADER_BYTES, b + at, CHUNK_HEADER_BYTES + length);
            struct smf_messages m;
            smf_t *smf = load_quietly(alone, HEADER_BYTES + CHUNK_HEADER_BYTES + length, &m);
            free(alone);
            if (smf)
                smf_delete(smf);
            if (!smf || m.first[0])
                return tp_error_set(err, path, 0, 0, "track %d (the chunk at byte %zu): %s",
                                    track, at, m.first[0] ? m.first : "libsmf cannot read it");
        }
        at += CHUNK_HEADER_BYTES + length;
    }
    return tp_error_set(err, path, 0, 0, "in the events: %s", whole_message);
}

static smf_t *load_events(const unsigned char *b, size_t size, const char *path,
                          struct tp_error *err)
{
    struct smf_messages messages;
    smf_t *smf = load_quietly(b, size, &messages);
    if (smf && !messages.first[0])
        return smf;
    if (smf)
        smf_delete(smf);
    blame_track(b, size, path, messages.first[0] ? messages.first : "libsmf cannot read them",
                err);
    return NULL;
}

/* ---- the part ------------------------------------------------------------------ */

static int grow(void **items, int count, int *capacity, size_t item_size)
{
    if (count < *capacity)
        return 0;
    int wanted = *capacity ? *capacity * 2 : 64;
    void *more = realloc(*items, (size_t)wanted * item_size);
    if (!more)
        return -1;
    *items = more;
    *capacity = wanted;
    return 0;
}

struct part_builder {
    struct tp_midi_part *part;
    int note_capacity, tempo_capacity, meter_capacity;
    int open[16][128]; /* the index of the sounding note of a channel and key, or -1 */
};

static int add_tempo(struct part_builder *pb, long pulse, double bpm)
{
    struct tp_midi_part *p = pb->part;
    if (p->tempo_count > 0 && p->tempos[p->tempo_count - 1].pulse == pulse) {
        p->tempos[p->tempo_count - 1].bpm = bpm;
        return 0;
    }
    if (grow((void **)&p->tempos, p->tempo_count, &pb->tempo_capacity, sizeof *p->tempos))
        return -1;
    p->tempos[p->tempo_count++] = (struct tp_midi_tempo){pulse, bpm};
    return 0;
}

static int add_meter(struct part_builder *pb, long pulse, int numerator, int denominator)
{
    struct tp_midi_part *p = pb->part;
    if (p->meter_count > 0 && p->meters[p->meter_count - 1].pulse == pulse) {
        p->meters[p->meter_count - 1] = (struct tp_midi_meter){pulse, numerator, denominator};
        return 0;
    }
    if (grow((void **)&p->meters, p->meter_count, &pb->meter_capacity, sizeof *p->meters))
        return -1;
    p->meters[p->meter_count++] = (struct tp_midi_meter){pulse, numerator, denominator};
    return 0;
}

static int selected(const struct tp_midi_select *s, int track, int channel)
{
    if (s->track && s->track != track)
        return 0;
    return s->channel ? s->channel == channel : channel != TP_MIDI_DRUM_CHANNEL;
}

static void end_note(struct part_builder *pb, int channel, int key, long pulse)
{
    int *open = &pb->open[channel - 1][key];
    if (*open >= 0)
        pb->part->notes[*open].end_pulse = pulse;
    *open = -1;
}

static int add_note(struct part_builder *pb, const smf_event_t *e, int channel)
{
    struct tp_midi_part *p = pb->part;
    int key = e->midi_buffer[1] & 0x7f;
    end_note(pb, channel, key, e->time_pulses);
    if (grow((void **)&p->notes, p->note_count, &pb->note_capacity, sizeof *p->notes))
        return -1;
    pb->open[channel - 1][key] = p->note_count;
    p->notes[p->note_count++] = (struct tp_midi_note){
        e->time_pulses, e->time_pulses, key, e->midi_buffer[2], channel, e->track_number};
    return 0;
}

/* One event: a tempo or time signature (of any track), or a note of the
 * selection. */
static int take_event(struct part_builder *pb, const smf_event_t *e,
                      const struct tp_midi_select *select)
{
    const unsigned char *m = e->midi_buffer;
    int n = e->midi_buffer_length;
    if (n >= 6 && m[0] == 0xff && m[1] == 0x51 && m[2] == 3) {
        unsigned long us = (unsigned long)m[3] << 16 | (unsigned long)m[4] << 8 | m[5];
        return us ? add_tempo(pb, e->time_pulses, 60e6 / (double)us) : 0;
    }
    if (n >= 7 && m[0] == 0xff && m[1] == 0x58 && m[2] >= 2 && m[4] < 8)
        return add_meter(pb, e->time_pulses, m[3] ? m[3] : 4, 1 << m[4]);
    if (n < 3 || (m[0] & 0xf0) < 0x80 || (m[0] & 0xf0) > 0x90)
        return 0;
    int channel = (m[0] & 0x0f) + 1;
    if (!selected(select, e->track_number, channel))
        return 0;
    if ((m[0] & 0xf0) == 0x90 && m[2] > 0)
        return add_note(pb, e, channel);
    end_note(pb, channel, m[1] & 0x7f, e->time_pulses);
    return 0;
}

static int collect(smf_t *smf, const struct tp_midi_select *select, struct tp_midi_part *part)
{
    struct part_builder pb = {.part = part};
    memset(pb.open, 0xff, sizeof pb.open);
    if (add_tempo(&pb, 0, 120.0) || add_meter(&pb, 0, 4, 4))
        return -1;
    smf_event_t *e;
    while ((e = smf_get_next_event(smf)) != NULL)
        if (take_event(&pb, e, select))
            return -1;
    for (int i = 0; i < part->note_count; i++)
        if (part->notes[i].end_pulse == part->notes[i].pulse)
            part->notes[i].end_pulse = part->notes[i].pulse + part->ppqn;
    return 0;
}

static int by_time_then_key(const void *a, const void *b)
{
    const struct tp_midi_note *x = a, *y = b;
    if (x->pulse != y->pulse)
        return x->pulse < y->pulse ? -1 : 1;
    return x->key - y->key;
}

static int describe_selection(const struct tp_midi_select *s, char *buf, size_t size)
{
    char track[32] = "every track", channel[48] = "every channel but 10 (drums)";
    if (s->track)
        snprintf(track, sizeof track, "track %d", s->track);
    if (s->channel)
        snprintf(channel, sizeof channel, "channel %d", s->channel);
    return snprintf(buf, size, "%s, %s", track, channel);
}

int tp_midi_read(const unsigned char *bytes, size_t size, const char *path,
                 const struct tp_midi_select *select, struct tp_midi_part *part,
                 struct tp_error *err)
{
    memset(part, 0, sizeof *part);
    if (check_header(bytes, size, path, err) || check_chunks(bytes, size, path, err))
        return -1;
    if (select->track > (int)be16(bytes + 10))
        return tp_error_set(err, path, 0, 0, "no track %d: the file has %u", select->track,
                            be16(bytes + 10));
    smf_t *smf = load_events(bytes, size, path, err);
    if (!smf)
        return -1;
    part->format = smf->format;
    part->track_count = smf->number_of_tracks;
    part->ppqn = smf->ppqn;
    int status = collect(smf, select, part);
    smf_delete(smf);
    if (status) {
        tp_midi_part_free(part);
        return tp_error_set(err, path, 0, 0, "out of memory");
    }
    if (part->note_count == 0) {
        char what[96];
        describe_selection(select, what, sizeof what);
        tp_midi_part_free(part);
        return tp_error_set(err, path, 0, 0, "no notes in %s", what);
    }
    qsort(part->notes, (size_t)part->note_count, sizeof *part->notes, by_time_then_key);
    return 0;
}

void tp_midi_part_free(struct tp_midi_part *part)
{
    free(part->notes);
    free(part->tempos);
    free(part->meters);
    memset(part, 0, sizeof *part);
}

void tp_midi_bar_beat(const struct tp_midi_part *part, long pulse, int *bar, double *beat)
{
    int bars = 0;
    for (int i = 0; i < part->meter_count; i++) {
        const struct tp_midi_meter *m = &part->meters[i];
        long end = i + 1 < part->meter_count ? part->meters[i + 1].pulse : -1;
        double beat_pulses = part->ppqn * 4.0 / m->denominator;
        double bar_pulses = beat_pulses * m->numerator;
        if (end < 0 || pulse < end) {
            double into = (double)(pulse - m->pulse);
            long whole = (long)(into / bar_pulses);
            *bar = bars + (int)whole + 1;
            *beat = (into - (double)whole * bar_pulses) / beat_pulses + 1.0;
            return;
        }
        bars += (int)(((double)(end - m->pulse) + bar_pulses - 1.0) / bar_pulses);
    }
}
