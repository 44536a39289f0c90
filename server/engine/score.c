/* score.c — the gesture score parser (see score.h; the paper's Figure 2:
 * a score edited at the gesture level, one line per beat gesture).
 *
 * In: the UTF-8 text of a *.score file (server/doc/score-format.md)
 * and the performer names of the gesture database. Out: the notes in file
 * order with onset, duration and tempo in seconds and bpm, or the first
 * malformed line as FILE:LINE:COL with what was expected.
 *
 * Timing (the contract): t_0 = start, t_{k+1} = t_k + 60 beats_k / tempo_k,
 * tempo_k the tempo in force at t_k; inside `ramp B N` that starts from
 * tempo A, an event beginning j beats after the ramp's first event has tempo
 * A + (B - A) min(j / N, 1).
 */
#include "score.h"
#include "sticking.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SCORE_MAX_EVENTS 100000
#define SCORE_MAX_FILE_BYTES (64L * 1024 * 1024)
#define DEFAULT_START_S 1.0
#define DEFAULT_TEMPO_BPM 90.0
#define MAX_NOTE_BEATS 64.0
#define MAX_RAMP_BEATS 1024.0
/* A statement has at most 7 words (a roll with dynamic, beats, pitch and
 * `to`, or `drums` and five drums); one more is kept so that an extra field can be
 * reported where it starts. */
#define MAX_WORDS 8
#define QUOTE_BYTES 40

struct word {
    char *text; /* NUL-terminated, inside the parser's copy of the text */
    int col;    /* 1-based column of its first character */
    int chars;  /* its length in characters */
};

struct statement {
    struct word words[MAX_WORDS];
    int count;   /* words kept (at most MAX_WORDS) */
    int end_col; /* the column just past the last word of the line */
};

struct tempo_ramp {
    int active;
    double from_bpm, to_bpm;
    double length_beats;
    double elapsed_beats; /* beats from the ramp's first event to the next event */
};

/* A roll written `to` the note after it: its strokes are the last entries of
 * the notes, and the next note, struck, is its last stroke. */
struct roll_tie {
    int active;
    int line, col;              /* where the roll's `to` is */
    struct tp_score_note roll;  /* the roll as written (onset, length, hand, dynamics) */
    enum tp_dynamic dynamic_to; /* its last dynamic (the first for no hairpin) */
    int count;                  /* its strokes */
};

struct parser {
    const char *filename;
    const struct tp_performer_names *performers;
    struct tp_error *err;
    struct tp_score *score;
    int capacity;
    int line;
    int first_event_line; /* 0 until the first note or rest */
    int start_line;       /* 0 until a `start` line */
    double start_s;
    double next_onset_s;
    double tempo_bpm; /* the tempo when no ramp runs */
    struct tempo_ramp ramp;
    enum tp_grip grip;
    enum tp_dynamic dynamic;
    int performer;
    int event_count;
    int setup_line;                   /* 0 until a `setup` line */
    int first_tune_line;              /* 0 until a `tune` line */
    int hand_drum[TP_HAND_COUNT];     /* the drum of each hand's previous note */
    int last_drum;                    /* the drum of the previous note */
    double tuned_hz[TP_DRUM_SET_MAX]; /* each drum's tuning after the lines read */
    int last_tuning[TP_DRUM_SET_MAX]; /* its latest `tune` (index), -1 for none */
    int tuning_capacity;
    int first_pending_tuning; /* the tunings from here on start at the next event */
    int note_number;          /* the next note's index */
    double rate_hz;           /* the rolls' strokes per second, 0: from the drum's pitch */
    struct roll_tie tie;
};

/* ---- text: UTF-8, columns, words ---------------------------------------- */

/* Length of the valid UTF-8 sequence at s (1..4), or 0 when it is invalid
 * (bad lead byte, truncated, overlong, surrogate or beyond U+10FFFF). */
static int utf8_sequence_length(const unsigned char *s)
{
    unsigned char b = s[0];
    if (b < 0x80)
        return 1;
    int n = b >= 0xF0 ? 4 : b >= 0xE0 ? 3 : b >= 0xC2 ? 2 : 0;
    if (n == 0 || b > 0xF4)
        return 0;
    for (int i = 1; i < n; i++)
        if ((s[i] & 0xC0) != 0x80)
            return 0;
    if ((b == 0xE0 && s[1] < 0xA0) || (b == 0xED && s[1] > 0x9F) ||
        (b == 0xF0 && s[1] < 0x90) || (b == 0xF4 && s[1] > 0x8F))
        return 0;
    return n;
}

/* Characters (not bytes) in s[0..bytes), for columns. */
static int count_chars(const char *s, size_t bytes)
{
    int chars = 0;
    for (size_t i = 0; i < bytes; i++)
        if (((unsigned char)s[i] & 0xC0) != 0x80)
            chars++;
    return chars;
}

static int is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

/* A word for a message: at most QUOTE_BYTES bytes, cut at a character
 * boundary, control characters shown as '?'. */
static const char *quote(const char *word, char *buf, size_t size)
{
    size_t n = 0, i = 0;
    while (word[i] && n + 4 < size && i < QUOTE_BYTES) {
        int len = utf8_sequence_length((const unsigned char *)word + i);
        if (len == 0)
            break;
        for (int k = 0; k < len; k++)
            buf[n++] = (unsigned char)word[i + k] < 0x20 ? '?' : word[i + k];
        i += (size_t)len;
    }
    if (word[i])
        for (int k = 0; k < 3; k++)
            buf[n++] = '.';
    buf[n] = '\0';
    return buf;
}

static int fail(struct parser *p, int col, const char *fmt, const char *arg)
{
    char quoted[QUOTE_BYTES + 8];
    return tp_error_set(p->err, p->filename, p->line, col, fmt,
                        arg ? quote(arg, quoted, sizeof quoted) : "");
}

/* A number out of its range: form has one %g for the limit and %%s for the word. */
static int fail_limit(struct parser *p, const struct word *w, const char *form, double limit)
{
    char fmt[120];
    snprintf(fmt, sizeof fmt, form, limit);
    return fail(p, w->col, fmt, w->text);
}

/* An error at col with a message of any form. */
static int fail_at(struct parser *p, int col, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static int fail_at(struct parser *p, int col, const char *fmt, ...)
{
    char msg[sizeof p->err->msg];
    va_list args;
    va_start(args, fmt);
    vsnprintf(msg, sizeof msg, fmt, args);
    va_end(args);
    return tp_error_set(p->err, p->filename, p->line, col, "%s", msg);
}

/* Whether the '#' at hash is a sharp in a note name rather than a comment:
 * a capital A to G that begins a word, a `SIZE:PITCH` tuning or the second
 * pitch of `F2+C3`, then the '#', then the octave digit (`C#3`, `32:C#2`). */
static int is_sharp(const char *line, const char *hash)
{
    if (hash - line < 1 || hash[-1] < 'A' || hash[-1] > 'G' || !isdigit((unsigned char)hash[1]))
        return 0;
    if (hash - line < 2)
        return 1;
    char before = hash[-2];
    return is_blank(before) || before == ':' || before == '+';
}

/* Splits one line (NUL-terminated, comment included) into words, in place.
 * Stops after MAX_WORDS words: no statement needs to look further. */
static void split_words(char *line, struct statement *st)
{
    char *hash = strchr(line, '#');
    while (hash && is_sharp(line, hash))
        hash = strchr(hash + 1, '#');
    if (hash)
        *hash = '\0';
    st->count = 0;
    st->end_col = 1;
    char *s = line, *counted_up_to = line; /* columns are known up to here */
    while (*s && st->count < MAX_WORDS) {
        while (is_blank(*s))
            s++;
        if (!*s)
            break;
        char *begin = s;
        while (*s && !is_blank(*s))
            s++;
        int col = st->end_col + count_chars(counted_up_to, (size_t)(begin - counted_up_to));
        int chars = count_chars(begin, (size_t)(s - begin));
        st->words[st->count++] = (struct word){begin, col, chars};
        st->end_col = col + chars;
        counted_up_to = s;
        if (*s)
            *s++ = '\0';
    }
}

/* ---- fields ---------------------------------------------------------------- */

/* Strict decimal number: [+-] digits [. digits] [e [+-] digits], the whole
 * word, finite. Hexadecimal, inf and nan are refused. */
static int parse_number(struct parser *p, const struct word *w, double *out)
{
    const char *s = w->text;
    int digits = 0;
    if (*s == '+' || *s == '-')
        s++;
    for (; *s >= '0' && *s <= '9'; s++)
        digits++;
    if (*s == '.')
        for (s++; *s >= '0' && *s <= '9'; s++)
            digits++;
    if (digits > 0 && (*s == 'e' || *s == 'E')) {
        s++;
        if (*s == '+' || *s == '-')
            s++;
        if (!(*s >= '0' && *s <= '9'))
            digits = 0;
        while (*s >= '0' && *s <= '9')
            s++;
    }
    if (digits == 0 || *s)
        return fail(p, w->col, "bad number '%s': expected a decimal number", w->text);
    *out = strtod(w->text, NULL);
    if (!isfinite(*out))
        return fail(p, w->col, "bad number '%s': too large", w->text);
    return 0;
}

static int looks_numeric(const char *s)
{
    return (*s >= '0' && *s <= '9') || *s == '.' || *s == '+' || *s == '-';
}

/* The word after the last one present, for "missing ..." messages. */
static int need_word(struct parser *p, const struct statement *st, int index, const char *what)
{
    if (index < st->count)
        return 0;
    return fail(p, st->end_col, "missing %s", what);
}

static int no_more_words(struct parser *p, const struct statement *st, int allowed,
                         const char *form)
{
    if (st->count <= allowed)
        return 0;
    char msg[120];
    snprintf(msg, sizeof msg, "extra field '%%s': expected %s", form);
    return fail(p, st->words[allowed].col, msg, st->words[allowed].text);
}

static int parse_beats(struct parser *p, const struct word *w, double max_beats, double *out)
{
    if (parse_number(p, w, out) < 0)
        return -1;
    if (*out <= 0.0)
        return fail(p, w->col, "beats must be positive, got %s", w->text);
    if (*out > max_beats)
        return fail_limit(p, w, "beats must be at most %g, got %%s", max_beats);
    return 0;
}

static int parse_tempo(struct parser *p, const struct word *w, double *out)
{
    if (parse_number(p, w, out) < 0)
        return -1;
    if (*out <= 0.0)
        return fail(p, w->col, "tempo must be positive, got %s", w->text);
    if (*out > TP_TEMPO_MAX_BPM)
        return fail_limit(p, w, "tempo must be at most %g bpm, got %%s", TP_TEMPO_MAX_BPM);
    if (*out < TP_TEMPO_MIN_BPM)
        return fail_limit(p, w, "tempo must be at least %g bpm, got %%s", TP_TEMPO_MIN_BPM);
    return 0;
}

/* ---- timing ---------------------------------------------------------------- */

static double tempo_now_bpm(const struct parser *p)
{
    const struct tempo_ramp *r = &p->ramp;
    if (!r->active)
        return p->tempo_bpm;
    double fraction = fmin(r->elapsed_beats / r->length_beats, 1.0);
    return r->from_bpm + (r->to_bpm - r->from_bpm) * fraction;
}

/* The `tune` lines read since the previous event move the pedal from now_s
 * on, or from when the drum's previous retuning is done. */
static void start_pending_tunings(struct parser *p, double now_s)
{
    struct tp_score *s = p->score;
    for (int i = p->first_pending_tuning; i < s->tuning_count; i++) {
        struct tp_score_tuning *t = &s->tunings[i];
        t->start_s = now_s;
        for (int j = 0; j < p->first_pending_tuning; j++)
            if (s->tunings[j].drum == t->drum)
                t->start_s = fmax(t->start_s, s->tunings[j].ready_s);
        t->ready_s = t->start_s + tp_pedal_time_s(t->from_hz, t->pitch_hz);
    }
    p->first_pending_tuning = s->tuning_count;
}

/* Starts an event of `beats` beats: returns its onset, duration and tempo,
 * and moves the clock (and a running ramp) to the next event. */
static int begin_event(struct parser *p, int col, double beats, double *onset_s,
                       double *duration_s, double *tempo_bpm)
{
    if (p->event_count >= SCORE_MAX_EVENTS)
        return tp_error_set(p->err, p->filename, p->line, col,
                            "too many events: a score holds at most %d notes and rests",
                            SCORE_MAX_EVENTS);
    if (p->event_count++ == 0)
        p->first_event_line = p->line;
    *tempo_bpm = tempo_now_bpm(p);
    *onset_s = p->next_onset_s;
    start_pending_tunings(p, *onset_s);
    *duration_s = 60.0 * beats / *tempo_bpm;
    p->next_onset_s += *duration_s;
    if (p->ramp.active) {
        p->ramp.elapsed_beats += beats;
        if (p->ramp.elapsed_beats >= p->ramp.length_beats) {
            p->ramp.active = 0;
            p->tempo_bpm = p->ramp.to_bpm;
        }
    }
    return 0;
}

/* ---- statements ------------------------------------------------------------ */

static int do_start(struct parser *p, const struct statement *st)
{
    double start_s;
    if (p->first_event_line)
        return tp_error_set(p->err, p->filename, p->line, st->words[0].col,
                            "start after the first event (line %d): start must come "
                            "before every note and rest",
                            p->first_event_line);
    if (p->start_line)
        return tp_error_set(p->err, p->filename, p->line, st->words[0].col,
                            "start given twice (first on line %d)", p->start_line);
    if (need_word(p, st, 1, "start time (SECONDS)") < 0 ||
        no_more_words(p, st, 2, "start SECONDS") < 0 ||
        parse_number(p, &st->words[1], &start_s) < 0)
        return -1;
    if (start_s < 0.0)
        return fail(p, st->words[1].col, "start must not be negative, got %s",
                    st->words[1].text);
    p->start_s = p->next_onset_s = start_s;
    p->start_line = p->line;
    return 0;
}

static int do_tempo(struct parser *p, const struct statement *st)
{
    double tempo_bpm;
    if (need_word(p, st, 1, "tempo (BPM)") < 0 || no_more_words(p, st, 2, "tempo BPM") < 0 ||
        parse_tempo(p, &st->words[1], &tempo_bpm) < 0)
        return -1;
    p->tempo_bpm = tempo_bpm;
    p->ramp.active = 0;
    return 0;
}

static int do_ramp(struct parser *p, const struct statement *st)
{
    double to_bpm, beats;
    if (need_word(p, st, 1, "ramp target tempo (BPM)") < 0 ||
        need_word(p, st, 2, "ramp length (BEATS)") < 0 ||
        no_more_words(p, st, 3, "ramp BPM BEATS") < 0 ||
        parse_tempo(p, &st->words[1], &to_bpm) < 0 ||
        parse_number(p, &st->words[2], &beats) < 0)
        return -1;
    if (beats == 0.0)
        return fail(p, st->words[2].col,
                    "a ramp of zero beats ('%s'): BEATS must be "
                    "positive",
                    st->words[2].text);
    if (beats < 0.0 || beats > MAX_RAMP_BEATS)
        return fail_limit(p, &st->words[2], "ramp beats must be between 0 and %g, got %%s",
                          MAX_RAMP_BEATS);
    p->ramp = (struct tempo_ramp){1, tempo_now_bpm(p), to_bpm, beats, 0.0};
    return 0;
}

static int do_grip(struct parser *p, const struct statement *st)
{
    if (need_word(p, st, 1, "grip (french or german)") < 0 ||
        no_more_words(p, st, 2, "grip french|german") < 0)
        return -1;
    if (tp_grip_parse(st->words[1].text, &p->grip) < 0)
        return fail(p, st->words[1].col, "unknown grip '%s': expected french or german",
                    st->words[1].text);
    return 0;
}

static int do_dynamic(struct parser *p, const struct statement *st)
{
    if (need_word(p, st, 1, "dynamic (pp, p, mp, mf, f or ff)") < 0 ||
        no_more_words(p, st, 2, "dynamic pp|p|mp|mf|f|ff") < 0)
        return -1;
    if (tp_dynamic_parse(st->words[1].text, &p->dynamic) < 0)
        return fail(p, st->words[1].col,
                    "unknown dynamic '%s': expected pp, p, mp, mf, f or ff", st->words[1].text);
    return 0;
}

static int unknown_performer(struct parser *p, const struct word *w)
{
    const struct tp_performer_names *names = p->performers;
    char list[120] = "";
    size_t used = 0;
    for (int i = 0; names && i < names->count && used + 1 < sizeof list; i++) {
        int n =
            snprintf(list + used, sizeof list - used, "%s%s", i ? ", " : "", names->names[i]);
        used += n > 0 ? (size_t)n : 0;
    }
    char quoted[QUOTE_BYTES + 8];
    if (!names || names->count == 0)
        return tp_error_set(p->err, p->filename, p->line, w->col,
                            "unknown performer '%s': the gesture database names none",
                            quote(w->text, quoted, sizeof quoted));
    return tp_error_set(p->err, p->filename, p->line, w->col,
                        "unknown performer '%s': expected one of %s",
                        quote(w->text, quoted, sizeof quoted), list);
}

static int do_performer(struct parser *p, const struct statement *st)
{
    if (need_word(p, st, 1, "performer name") < 0 ||
        no_more_words(p, st, 2, "performer NAME") < 0)
        return -1;
    const struct tp_performer_names *names = p->performers;
    for (int i = 0; names && i < names->count; i++)
        if (strcmp(names->names[i], st->words[1].text) == 0) {
            p->performer = i;
            return 0;
        }
    return unknown_performer(p, &st->words[1]);
}

static int check_no_tie(struct parser *p);

static int do_rest(struct parser *p, const struct statement *st)
{
    double beats = 1.0, onset_s, duration_s, tempo_bpm;
    if (check_no_tie(p) < 0 || no_more_words(p, st, 2, "rest [BEATS]") < 0 ||
        (st->count == 2 && parse_beats(p, &st->words[1], MAX_NOTE_BEATS, &beats) < 0))
        return -1;
    if (begin_event(p, st->words[0].col, beats, &onset_s, &duration_s, &tempo_bpm) < 0)
        return -1;
    p->score->rest_count++;
    return 0;
}

/* ---- the set of drums and their tunings ------------------------------------ */

/* items (count of them, room for *capacity) with room for one more: the
 * same, or moved and *capacity doubled; NULL with an error when out of
 * memory (items is then unchanged). */
static void *make_room(struct parser *p, void *items, int count, int *capacity, size_t size)
{
    if (count < *capacity)
        return items;
    int grown_capacity = *capacity ? 2 * *capacity : 64;
    void *grown = realloc(items, (size_t)grown_capacity * size);
    if (!grown) {
        tp_error_set(p->err, p->filename, p->line, 1, "out of memory");
        return NULL;
    }
    *capacity = grown_capacity;
    return grown;
}

#define PITCH_FORM "a note name with octave (C4, F#2, Bb3) or a frequency (110Hz)"

/* "Bb2..F3 (116.5..174.6 Hz)": the range of a drum of size_in inches. */
static const char *range_text(double size_in, char *buf, size_t size)
{
    double low_hz, high_hz;
    char low[16], high[16];
    tp_drum_range_hz(size_in, &low_hz, &high_hz);
    snprintf(buf, size, "%s..%s (%.1f..%.1f Hz)", tp_pitch_name(low_hz, low, sizeof low),
             tp_pitch_name(high_hz, high, sizeof high), low_hz, high_hz);
    return buf;
}

static int parse_pitch(struct parser *p, const char *text, int col, double *hz)
{
    if (tp_pitch_parse(text, hz) == 0)
        return 0;
    return fail(p, col, "unknown pitch '%s': expected " PITCH_FORM, text);
}

/* A pitch that a drum of size_in inches can be tuned to. */
static int check_in_range(struct parser *p, const char *text, int col, double size_in,
                          double hz)
{
    if (tp_drum_in_range(size_in, hz))
        return 0;
    char range[64], quoted[QUOTE_BYTES + 8];
    return fail_at(p, col, "pitch %s (%.1f Hz) is outside the %g-inch drum's range %s",
                   quote(text, quoted, sizeof quoted), hz, size_in,
                   range_text(size_in, range, sizeof range));
}

/* One SIZE:PITCH of a `drums` line. */
static int parse_set_drum(struct parser *p, const struct word *w, struct tp_set_drum *drum)
{
    char *colon = strchr(w->text, ':');
    if (!colon)
        return fail(p, w->col, "bad drum '%s': expected SIZE:PITCH, e.g. 29:F2", w->text);
    *colon = '\0';
    struct word size = {w->text, w->col, count_chars(w->text, strlen(w->text))};
    int pitch_col = w->col + size.chars + 1;
    if (size.chars == 0)
        return fail(p, w->col, "missing drum size before ':%s': expected SIZE:PITCH",
                    colon + 1);
    if (parse_number(p, &size, &drum->size_in) < 0)
        return -1;
    if (drum->size_in < TP_DRUM_SIZE_MIN_IN || drum->size_in > TP_DRUM_SIZE_MAX_IN)
        return fail_at(p, w->col, "drum size %g inches is outside %g..%g", drum->size_in,
                       TP_DRUM_SIZE_MIN_IN, TP_DRUM_SIZE_MAX_IN);
    if (colon[1] == '\0')
        return fail_at(p, pitch_col, "missing the pitch of the %g-inch drum after ':'",
                       drum->size_in);
    if (parse_pitch(p, colon + 1, pitch_col, &drum->pitch_hz) < 0 ||
        check_in_range(p, colon + 1, pitch_col, drum->size_in, drum->pitch_hz) < 0)
        return -1;
    drum->radius_m = tp_drum_radius_m(drum->size_in);
    return 0;
}

static int do_drums(struct parser *p, const struct statement *st)
{
    int col = st->words[0].col;
    if (p->first_event_line)
        return fail_at(p, col,
                       "drums after the first event (line %d): the set must be given "
                       "before every note and rest",
                       p->first_event_line);
    if (p->score->set_line)
        return fail_at(p, col, "drums given twice (first on line %d)", p->score->set_line);
    if (p->first_tune_line)
        return fail_at(p, col, "drums after a tune (line %d): the set must come first",
                       p->first_tune_line);
    if (need_word(p, st, 1, "drums (SIZE:PITCH ..., e.g. drums 32:D2 29:F2 26:A2 23:D3)") < 0)
        return -1;
    if (st->count > TP_DRUM_SET_MAX + 1)
        return fail_at(p, st->words[TP_DRUM_SET_MAX + 1].col,
                       "more than %d drums: a set has 1 to %d", TP_DRUM_SET_MAX,
                       TP_DRUM_SET_MAX);
    struct tp_drum_set *set = &p->score->set;
    set->count = st->count - 1;
    for (int i = 0; i < set->count; i++) {
        if (parse_set_drum(p, &st->words[i + 1], &set->drums[i]) < 0)
            return -1;
        p->tuned_hz[i] = set->drums[i].pitch_hz;
    }
    p->score->set_line = p->line;
    return 0;
}

static int do_setup(struct parser *p, const struct statement *st)
{
    if (p->first_event_line)
        return fail_at(p, st->words[0].col,
                       "setup after the first event (line %d): the set must be placed "
                       "before every note and rest",
                       p->first_event_line);
    if (need_word(p, st, 1, "setup (american or german)") < 0 ||
        no_more_words(p, st, 2, "setup american|german") < 0)
        return -1;
    const char *name = st->words[1].text;
    if (strcmp(name, "american") == 0)
        p->score->set.setup = TP_SETUP_AMERICAN;
    else if (strcmp(name, "german") == 0)
        p->score->set.setup = TP_SETUP_GERMAN;
    else
        return fail(p, st->words[1].col, "unknown setup '%s': expected american or german",
                    name);
    p->setup_line = p->line;
    return 0;
}

/* "32, 29, 26, 23": the sizes of the set. */
static const char *sizes_text(const struct tp_drum_set *set, char *buf, size_t size)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < set->count && used + 1 < size; i++) {
        int n = snprintf(buf + used, size - used, "%s%g", i ? ", " : "", set->drums[i].size_in);
        used += n > 0 ? (size_t)n : 0;
    }
    return buf;
}

/* A drum named by its place in the set (1..count) or by its size. text is
 * the number, shown as `shown` (with its '@' when it had one) in errors at
 * col. */
static int parse_drum_ref(struct parser *p, char *text, int col, const char *shown, int *drum)
{
    const struct tp_drum_set *set = &p->score->set;
    char sizes[64], quoted[QUOTE_BYTES + 8];
    struct word w = {text, col, count_chars(text, strlen(text))};
    double value;
    if (parse_number(p, &w, &value) < 0)
        return fail_at(p, col, "unknown drum '%s': expected its place (1..%d) or its size (%s)",
                       quote(shown, quoted, sizeof quoted), set->count,
                       sizes_text(set, sizes, sizeof sizes));
    if (value == floor(value) && value >= 1 && value <= set->count) {
        *drum = (int)value - 1;
        return 0;
    }
    int found = 0;
    for (int i = set->count - 1; i >= 0; i--)
        if (set->drums[i].size_in == value) {
            *drum = i;
            found++;
        }
    if (found == 1)
        return 0;
    if (found > 1)
        return fail_at(p, col, "%d drums are %g inches: name the drum by its place (1..%d)",
                       found, value, set->count);
    return fail_at(
        p, col, "no drum '%s' in the set: expected its place (1..%d) or its size (%s)",
        quote(shown, quoted, sizeof quoted), set->count, sizes_text(set, sizes, sizeof sizes));
}

static int store_tuning(struct parser *p, const struct tp_score_tuning *tuning)
{
    struct tp_score *s = p->score;
    for (int i = p->first_pending_tuning; i < s->tuning_count; i++)
        if (s->tunings[i].drum == tuning->drum) {
            /* two tunes of one drum before an event: one move of the pedal */
            double from_hz = s->tunings[i].from_hz;
            s->tunings[i] = *tuning;
            s->tunings[i].from_hz = from_hz;
            return 0;
        }
    struct tp_score_tuning *tunings =
        make_room(p, s->tunings, s->tuning_count, &p->tuning_capacity, sizeof *s->tunings);
    if (!tunings)
        return -1;
    s->tunings = tunings;
    s->tunings[s->tuning_count++] = *tuning;
    return 0;
}

static int do_tune(struct parser *p, const struct statement *st)
{
    const struct word *w = st->words;
    struct tp_score_tuning tuning = {.line = p->line, .col = w[0].col};
    if (need_word(p, st, 1, "the drum to tune (its place or size)") < 0 ||
        need_word(p, st, 2, "the pitch to tune it to") < 0 ||
        no_more_words(p, st, 3, "tune DRUM PITCH") < 0 ||
        parse_drum_ref(p, w[1].text, w[1].col, w[1].text, &tuning.drum) < 0 ||
        parse_pitch(p, w[2].text, w[2].col, &tuning.pitch_hz) < 0 ||
        check_in_range(p, w[2].text, w[2].col, p->score->set.drums[tuning.drum].size_in,
                       tuning.pitch_hz) < 0)
        return -1;
    tuning.from_hz = p->tuned_hz[tuning.drum];
    if (store_tuning(p, &tuning) < 0)
        return -1;
    p->tuned_hz[tuning.drum] = tuning.pitch_hz;
    p->last_tuning[tuning.drum] = p->score->tuning_count - 1;
    if (!p->first_tune_line)
        p->first_tune_line = p->line;
    return 0;
}

/* "D2, F2, A2, D3": the drums' tunings now. */
static const char *tunings_text(const struct parser *p, char *buf, size_t size)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < p->score->set.count && used + 1 < size; i++) {
        char name[16];
        int n = snprintf(buf + used, size - used, "%s%s", i ? ", " : "",
                         tp_pitch_name(p->tuned_hz[i], name, sizeof name));
        used += n > 0 ? (size_t)n : 0;
    }
    return buf;
}

/* The drum tuned to hz, the hand's previous drum first; -1 with an error
 * when none is. */
static int drum_of_pitch(struct parser *p, const struct word *w, double hz, int hand_drum,
                         int *drum)
{
    const struct tp_drum_set *set = &p->score->set;
    *drum = -1;
    for (int i = 0; i < set->count; i++)
        if (tp_pitch_same(p->tuned_hz[i], hz) && (*drum < 0 || i == hand_drum))
            *drum = i;
    if (*drum >= 0)
        return 0;
    int in_range = 0;
    for (int i = 0; i < set->count; i++)
        in_range |= tp_drum_in_range(set->drums[i].size_in, hz);
    char quoted[QUOTE_BYTES + 8], list[96];
    quote(w->text, quoted, sizeof quoted);
    if (!in_range)
        return fail_at(p, w->col,
                       "pitch %s (%.1f Hz) is outside every drum's range (drums of %s inches)",
                       quoted, hz, sizes_text(set, list, sizeof list));
    return fail_at(p, w->col,
                   "no drum is tuned to %s (%.1f Hz) here: the drums are tuned to %s (a "
                   "tune line retunes one)",
                   quoted, hz, tunings_text(p, list, sizeof list));
}

/* The note's [PITCH | @DRUM] word, or NULL for the hand's previous drum. */
static int choose_drum(struct parser *p, const struct word *w, struct tp_score_note *note)
{
    int hand_drum =
        note->sticking == TP_STICK_WRITTEN ? p->hand_drum[note->hand] : p->last_drum;
    if (!w) {
        note->drum = hand_drum;
        return 0;
    }
    if (w->text[0] == '@')
        return parse_drum_ref(p, w->text + 1, w->col, w->text, &note->drum);
    double hz;
    if (parse_pitch(p, w->text, w->col, &hz) < 0)
        return -1;
    return drum_of_pitch(p, w, hz, hand_drum, &note->drum);
}

/* A drum sounds only once its pedal has moved. */
static int check_tuned(struct parser *p, int col, const struct tp_score_note *note)
{
    int t = p->last_tuning[note->drum];
    if (t < 0)
        return 0;
    const struct tp_score_tuning *tuning = &p->score->tunings[t];
    if (note->onset_s >= tuning->ready_s - 1e-9)
        return 0;
    char to[16];
    return fail_at(p, col,
                   "drum %d is retuned to %s by the tune on line %d: the pedal moves from "
                   "%.3f s for %.2f s, so the drum can sound from %.3f s on, not at %.3f s",
                   note->drum + 1, tp_pitch_name(tuning->pitch_hz, to, sizeof to), tuning->line,
                   tuning->start_s, tuning->ready_s - tuning->start_s, tuning->ready_s,
                   note->onset_s);
}

#define NOTE_FORM "HAND VARIATION LOCATION [DYNAMIC] [BEATS] [PITCH | @DRUM]"
#define VARIATIONS_TEXT "legato, tenuto, accent, vertical_accent, staccato or roll"

/* ---- rolls ------------------------------------------------------------------- */

double tp_roll_rate_hz(double pitch_hz)
{
    /* 7 strokes/s at D2 (a 32-inch drum's range), 10.5 at D3 (a 23-inch's),
     * geometric in pitch between and beyond, within 6..12 (estimate:
     * 6-8 strokes/s on a 32-inch drum, 9-12 on a 23-inch). */
    double hz = pitch_hz > 0 ? pitch_hz : TP_DEFAULT_DRUM_PITCH_HZ;
    double rate = 7.0 * pow(hz / 73.416, log(1.5) / log(2.0));
    return rate < 6.0 ? 6.0 : rate > 12.0 ? 12.0 : rate;
}

static int do_rate(struct parser *p, const struct statement *st)
{
    if (need_word(p, st, 1, "strokes per second") < 0 ||
        no_more_words(p, st, 2, "rate N (strokes per second)") < 0)
        return -1;
    const struct word *w = &st->words[1];
    if (parse_number(p, w, &p->rate_hz) < 0)
        return -1;
    if (p->rate_hz < TP_ROLL_RATE_MIN_HZ)
        return fail_limit(p, w, "a roll's rate must be at least %g strokes per second, got %%s",
                          TP_ROLL_RATE_MIN_HZ);
    if (p->rate_hz > TP_ROLL_RATE_MAX_HZ)
        return fail_limit(p, w, "a roll's rate must be at most %g strokes per second, got %%s",
                          TP_ROLL_RATE_MAX_HZ);
    return 0;
}

/* A hairpin, FROM<TO (crescendo) or FROM>TO (diminuendo): 1 with both
 * dynamics, 0 when the word is none, -1 with an error when it is malformed. */
static int parse_hairpin(struct parser *p, const struct word *w, enum tp_dynamic *from,
                         enum tp_dynamic *to)
{
    const char *mark = strpbrk(w->text, "<>");
    if (!mark)
        return 0;
    char first[16];
    size_t n = (size_t)(mark - w->text);
    snprintf(first, sizeof first, "%.*s", (int)(n < sizeof first ? n : sizeof first - 1),
             w->text);
    if (n >= sizeof first || tp_dynamic_parse(first, from) < 0 ||
        tp_dynamic_parse(mark + 1, to) < 0)
        return fail(p, w->col,
                    "bad hairpin '%s': expected two dynamics (pp, p, mp, mf, f, ff) joined by "
                    "< (crescendo) or > (diminuendo), e.g. p<ff",
                    w->text);
    if (*mark == '<' ? *to <= *from : *to >= *from)
        return fail(p, w->col,
                    *mark == '<'
                        ? "bad hairpin '%s': a crescendo (<) ends louder than it starts"
                        : "bad hairpin '%s': a diminuendo (>) ends softer than it starts",
                    w->text);
    return 1;
}

/* The strokes of a roll lasting duration_s at rate_hz: the nearest whole
 * number (at least 2), and with tied_hand >= 0 the nearest whose next stroke
 * (the tied note) falls to that hand. */
static int roll_stroke_count(double duration_s, double rate_hz, enum tp_hand first,
                             int tied_hand)
{
    double exact = duration_s * rate_hz;
    int count = exact < 2.5 ? 2 : (int)lround(exact);
    if (tied_hand >= 0 && (int)(first ^ (count & 1)) != tied_hand)
        count += exact > count || count == 2 ? 1 : -1;
    return count;
}

/* Stroke k of count of a roll: evenly spaced over the roll's length, the
 * hands alternating from the roll's, the dynamic along the hairpin. */
static struct tp_score_note roll_stroke(const struct tp_score_note *roll,
                                        enum tp_dynamic dynamic_to, int k, int count)
{
    struct tp_score_note n = *roll;
    double interval_s = roll->duration_s / count;
    n.stroke = k;
    n.hand = (enum tp_hand)(roll->hand ^ (k & 1));
    n.onset_s = roll->onset_s + k * interval_s;
    n.duration_s = interval_s;
    n.beats = roll->beats / count;
    n.rate_hz = 1.0 / interval_s;
    double from = (int)roll->dynamic, to = (int)dynamic_to;
    double level = from + (to - from) * k / (count - 1);
    int whole = (int)floor(level + 1e-9);
    n.dynamic = (enum tp_dynamic)(whole < TP_FF ? whole : TP_FF);
    n.dynamic_step = whole < TP_FF ? fmax(level - whole, 0.0) : 0.0;
    return n;
}

enum tail_field { TAIL_DYNAMIC, TAIL_BEATS, TAIL_DRUM };

/* Which optional field a word after the location is: @DRUM or a pitch (a
 * letter A..G, or a number and Hz), beats (a number), else a dynamic. */
static enum tail_field tail_field_of(const char *word)
{
    if (word[0] == '@' || tp_pitch_looks_like(word))
        return TAIL_DRUM;
    return looks_numeric(word) ? TAIL_BEATS : TAIL_DYNAMIC;
}

/* Reads the optional [DYNAMIC] [BEATS] [PITCH | @DRUM] after the location
 * (words 3 to 5), in that order; *drum_word is NULL without the last. */
static int parse_note_tail(struct parser *p, const struct statement *st,
                           enum tp_dynamic *dynamic, enum tp_dynamic *dynamic_to, double *beats,
                           const struct word **drum_word)
{
    enum tail_field next = TAIL_DYNAMIC;
    *drum_word = NULL;
    int i = 3;
    for (; i < st->count; i++) {
        const struct word *w = &st->words[i];
        enum tail_field field = tail_field_of(w->text);
        if (field == TAIL_DYNAMIC && next == TAIL_BEATS)
            field = TAIL_BEATS; /* after a dynamic, only a number of beats */
        if (field < next)
            break;
        int hairpin = field == TAIL_DYNAMIC ? parse_hairpin(p, w, dynamic, dynamic_to) : 0;
        if (hairpin < 0)
            return -1;
        if (field == TAIL_DYNAMIC && !hairpin && tp_dynamic_parse(w->text, dynamic) < 0)
            return fail(p, w->col,
                        "unknown dynamic '%s': expected pp, p, mp, mf, f, ff, "
                        "a number of beats, a pitch or @DRUM",
                        w->text);
        if (field == TAIL_BEATS && parse_beats(p, w, MAX_NOTE_BEATS, beats) < 0)
            return -1;
        if (field == TAIL_DYNAMIC && !hairpin)
            *dynamic_to = *dynamic;
        if (field == TAIL_DRUM)
            *drum_word = w;
        next = field + 1;
    }
    return no_more_words(p, st, i, NOTE_FORM);
}

/* A roll's words after the hand: a last word `to` ties it to the next note
 * (returned, and dropped from *st); a hairpin is for rolls only. */
static int roll_words(struct parser *p, struct statement *st, const struct tp_score_note *note,
                      const struct word **to)
{
    *to = NULL;
    const struct word *last = &st->words[st->count - 1];
    if (st->count > 3 && strcmp(last->text, "to") == 0) {
        if (note->variation != TP_ROLL)
            return fail(p, last->col,
                        "'%s' ties a roll to the note after it: expected a roll (the "
                        "variation roll) before it",
                        last->text);
        *to = last;
        st->count--;
    }
    return 0;
}

/* Appends one entry (a note, or a stroke of a roll) to the notes. */
static int store_entry(struct parser *p, const struct tp_score_note *note)
{
    struct tp_score *s = p->score;
    struct tp_score_note *notes =
        make_room(p, s->notes, s->note_count, &p->capacity, sizeof *s->notes);
    if (!notes)
        return -1;
    s->notes = notes;
    s->notes[s->note_count++] = *note;
    return 0;
}

/* Stores the strokes of a roll (count of them). */
static int store_roll(struct parser *p, const struct tp_score_note *roll,
                      enum tp_dynamic dynamic_to, int count)
{
    for (int k = 0; k < count; k++) {
        struct tp_score_note stroke = roll_stroke(roll, dynamic_to, k, count);
        if (store_entry(p, &stroke) < 0)
            return -1;
    }
    return 0;
}

/* The note after a roll written `to` it is the roll's last stroke: the
 * roll's strokes are laid out again so that the note's hand comes next.
 * With `auto` on either, the strokes stay as the rate gives them and the
 * sticking makes the hands alternate into the note. */
static int tie_to_roll(struct parser *p, struct tp_score_note *note)
{
    struct roll_tie *tie = &p->tie;
    tie->active = 0;
    if (note->variation == TP_ROLL)
        return fail_at(p, note->col,
                       "a roll written `to` the note after it (line %d) ends on a struck "
                       "note, not on another roll",
                       tie->line);
    int written = tie->roll.sticking == TP_STICK_WRITTEN && note->sticking == TP_STICK_WRITTEN;
    int count = roll_stroke_count(tie->roll.duration_s, tie->roll.rate_hz, tie->roll.hand,
                                  written ? (int)note->hand : -1);
    p->score->note_count -= tie->count;
    if (store_roll(p, &tie->roll, tie->dynamic_to, count) < 0)
        return -1;
    note->index = tie->roll.index;
    note->stroke = count;
    return store_entry(p, note);
}

/* A roll written `to` a note that never comes. */
static int check_no_tie(struct parser *p)
{
    if (!p->tie.active)
        return 0;
    return tp_error_set(p->err, p->filename, p->tie.line, p->tie.col,
                        "a roll written `to` the note after it needs a struck note next, "
                        "not a rest or the end of the score");
}

/* Stores a note, a roll's strokes, or the note a roll is tied to. */
static int store_note(struct parser *p, struct tp_score_note *note, enum tp_dynamic dynamic_to,
                      const struct word *to)
{
    if (p->tie.active)
        return tie_to_roll(p, note);
    note->index = p->note_number++;
    if (note->variation != TP_ROLL)
        return store_entry(p, note);
    note->rate_hz = p->rate_hz > 0 ? p->rate_hz : tp_roll_rate_hz(note->pitch_hz);
    int count = roll_stroke_count(note->duration_s, note->rate_hz, note->hand, -1);
    if (to)
        p->tie = (struct roll_tie){1, p->line, to->col, *note, dynamic_to, count};
    return store_roll(p, note, dynamic_to, count);
}

/* The hands of a note read so far: the drum each plays next without a
 * pitch. An `auto` note leaves the hands' drums as they were (its hand is
 * chosen after parsing), a roll puts both hands on its drum. */
static void note_hands(struct parser *p, const struct tp_score_note *note)
{
    p->last_drum = note->drum;
    if (note->sticking == TP_STICK_WRITTEN || note->variation == TP_ROLL)
        p->hand_drum[note->hand] = note->drum;
    if (note->variation == TP_ROLL)
        p->hand_drum[!note->hand] = note->drum;
}

static int do_both(struct parser *p, struct tp_score_note *note, const struct word *drum_word,
                   const struct word *to);

static int do_note(struct parser *p, const struct statement *whole, enum tp_hand hand,
                   enum tp_sticking sticking)
{
    struct statement words = *whole, *st = &words;
    const struct word *w = whole->words;
    struct tp_score_note note = {.line = p->line,
                                 .col = w[0].col,
                                 .beats = 1.0,
                                 .hand = hand,
                                 .sticking = sticking,
                                 .grip = p->grip,
                                 .dynamic = p->dynamic,
                                 .performer = p->performer};
    if (need_word(p, st, 1, "variation (" VARIATIONS_TEXT ")") < 0)
        return -1;
    if (tp_variation_parse(w[1].text, &note.variation) < 0)
        return fail(p, w[1].col, "unknown variation '%s': expected " VARIATIONS_TEXT,
                    w[1].text);
    if (need_word(p, st, 2, "location (centre, one_third or rim)") < 0)
        return -1;
    if (tp_location_parse(w[2].text, &note.location) < 0)
        return fail(p, w[2].col,
                    "unknown location '%s': expected centre, center, "
                    "one_third or rim",
                    w[2].text);
    const struct word *drum_word, *to;
    enum tp_dynamic dynamic_to = note.dynamic;
    if (roll_words(p, st, &note, &to) < 0 ||
        parse_note_tail(p, st, &note.dynamic, &dynamic_to, &note.beats, &drum_word) < 0)
        return -1;
    if (dynamic_to != note.dynamic && note.variation != TP_ROLL)
        return fail(p, w[3].col,
                    "a hairpin ('%s') is for a roll: expected one dynamic for a single stroke",
                    w[3].text);
    if (sticking == TP_STICK_BOTH)
        return do_both(p, &note, drum_word, to);
    if (choose_drum(p, drum_word, &note) < 0 ||
        begin_event(p, w[0].col, note.beats, &note.onset_s, &note.duration_s, &note.tempo_bpm) <
            0 ||
        check_tuned(p, drum_word ? drum_word->col : w[0].col, &note) < 0)
        return -1;
    note.pitch_hz = p->tuned_hz[note.drum];
    note_hands(p, &note);
    return store_note(p, &note, dynamic_to, to);
}

/* The drums of a `both` without a pitch: the set's one tuning (every drum
 * tuned alike, or one drum), both hands on the drum of the previous note. */
static int both_unnamed_drums(struct parser *p, const struct tp_score_note *note, int drum[2])
{
    for (int i = 1; i < p->score->set.count; i++)
        if (!tp_pitch_same(p->tuned_hz[i], p->tuned_hz[0]))
            return fail_at(p, note->col,
                           "a double stop names its drums where the set's drums are tuned "
                           "differently: expected both ... PITCH+PITCH, @DRUM+@DRUM, or one "
                           "PITCH for both hands on one drum");
    drum[0] = drum[1] = p->last_drum;
    return 0;
}

/* One drum of a `both`: PITCH or @DRUM, text a part of the word at col. */
static int both_drum(struct parser *p, char *text, int col, int *drum)
{
    struct word part = {text, col, (int)strlen(text)};
    if (text[0] == '\0')
        return fail_at(p, col,
                       "a double stop's drums are PITCH+PITCH or @DRUM+@DRUM: "
                       "expected a pitch or @DRUM on either side of '+'");
    if (text[0] == '@')
        return parse_drum_ref(p, text + 1, col, text, drum);
    double hz;
    if (parse_pitch(p, text, col, &hz) < 0)
        return -1;
    return drum_of_pitch(p, &part, hz, -1, drum);
}

/* The drums of a `both`: drum[0] the left hand's, drum[1] the right's (the
 * one further left to the left hand); one drum for both hands when the word
 * names one, or none in a set of one tuning. */
static int both_drums(struct parser *p, const struct tp_score_note *note,
                      const struct word *drum_word, int drum[2])
{
    if (!drum_word)
        return both_unnamed_drums(p, note, drum);
    char *plus = strchr(drum_word->text, '+');
    if (plus)
        *plus = '\0';
    if (both_drum(p, drum_word->text, drum_word->col, &drum[0]) < 0)
        return -1;
    drum[1] = drum[0];
    if (plus &&
        both_drum(p, plus + 1,
                  drum_word->col +
                      count_chars(drum_word->text, (size_t)(plus - drum_word->text)) + 1,
                  &drum[1]) < 0)
        return -1;
    if (tp_sticking_further_left(&p->score->set, drum[1], drum[0])) {
        int swap = drum[0];
        drum[0] = drum[1];
        drum[1] = swap;
    }
    return 0;
}

/* A double stop: two entries at one onset, the left hand's first, one
 * score note (one index). */
static int do_both(struct parser *p, struct tp_score_note *note, const struct word *drum_word,
                   const struct word *to)
{
    if (note->variation == TP_ROLL || to)
        return fail_at(p, note->col,
                       "a double stop cannot be a roll: a roll is single strokes, hands "
                       "alternating (write `auto roll` or L/R roll for each drum)");
    if (p->tie.active)
        return fail_at(p, note->col,
                       "a roll written `to` the note after it (line %d) ends on a single "
                       "stroke, not on a double stop",
                       p->tie.line);
    int drum[2];
    if (both_drums(p, note, drum_word, drum) < 0 ||
        begin_event(p, note->col, note->beats, &note->onset_s, &note->duration_s,
                    &note->tempo_bpm) < 0)
        return -1;
    note->index = p->note_number++;
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        struct tp_score_note one = *note;
        one.hand = (enum tp_hand)h;
        one.drum = drum[h];
        one.pitch_hz = p->tuned_hz[drum[h]];
        if (check_tuned(p, drum_word ? drum_word->col : note->col, &one) < 0 ||
            store_entry(p, &one) < 0)
            return -1;
        p->hand_drum[h] = drum[h];
    }
    p->last_drum = drum[1];
    return 0;
}

static int do_statement(struct parser *p, const struct statement *st)
{
    static const struct {
        const char *keyword;
        int (*run)(struct parser *, const struct statement *);
    } keywords[] = {{"start", do_start}, {"tempo", do_tempo},     {"ramp", do_ramp},
                    {"grip", do_grip},   {"dynamic", do_dynamic}, {"performer", do_performer},
                    {"rest", do_rest},   {"drums", do_drums},     {"setup", do_setup},
                    {"tune", do_tune},   {"rate", do_rate}};
    const struct word *first = &st->words[0];
    for (size_t i = 0; i < sizeof keywords / sizeof keywords[0]; i++)
        if (strcmp(first->text, keywords[i].keyword) == 0)
            return keywords[i].run(p, st);
    enum tp_hand hand;
    if (tp_hand_parse(first->text, &hand) == 0)
        return do_note(p, st, hand, TP_STICK_WRITTEN);
    if (strcmp(first->text, "auto") == 0)
        return do_note(p, st, TP_RIGHT, TP_STICK_AUTO);
    if (strcmp(first->text, "both") == 0)
        return do_note(p, st, TP_LEFT, TP_STICK_BOTH);
    enum tp_variation variation;
    if (st->count > 1 && tp_variation_parse(st->words[1].text, &variation) == 0)
        return fail(p, first->col,
                    "unknown hand '%s': expected L, R, left, right, auto or both", first->text);
    return fail(p, first->col,
                "unknown word '%s': expected a note (" NOTE_FORM
                ") or start, tempo, ramp, grip, performer, dynamic, rest, drums, setup, tune, "
                "rate",
                first->text);
}

/* ---- the whole text -------------------------------------------------------- */

static int check_utf8(struct parser *p, const char *line)
{
    const unsigned char *s = (const unsigned char *)line;
    size_t i = 0;
    while (s[i]) {
        int len = utf8_sequence_length(s + i);
        if (len == 0)
            return tp_error_set(p->err, p->filename, p->line, count_chars(line, i) + 1,
                                "invalid UTF-8 (byte 0x%02X): a score is UTF-8 text", s[i]);
        i += (size_t)len;
    }
    return 0;
}

static int parse_lines(struct parser *p, char *text)
{
    char *line = text;
    if ((unsigned char)line[0] == 0xEF && (unsigned char)line[1] == 0xBB &&
        (unsigned char)line[2] == 0xBF)
        line += 3;
    for (p->line = 1; line; p->line++) {
        char *newline = strchr(line, '\n');
        if (newline)
            *newline = '\0';
        if (check_utf8(p, line) < 0)
            return -1;
        struct statement st;
        split_words(line, &st);
        if (st.count > 0 && do_statement(p, &st) < 0)
            return -1;
        line = newline ? newline + 1 : NULL;
    }
    return 0;
}

int tp_score_parse(const char *text, const char *filename,
                   const struct tp_performer_names *performers, struct tp_score *score,
                   struct tp_error *err)
{
    memset(score, 0, sizeof *score);
    tp_error_clear(err);
    tp_drum_set_default(&score->set);
    struct parser p = {.filename = filename ? filename : "",
                       .performers = performers,
                       .err = err,
                       .score = score,
                       .start_s = DEFAULT_START_S,
                       .next_onset_s = DEFAULT_START_S,
                       .tempo_bpm = DEFAULT_TEMPO_BPM,
                       .grip = TP_GERMAN,
                       .dynamic = TP_MF,
                       .tuned_hz = {TP_DEFAULT_DRUM_PITCH_HZ}};
    for (int i = 0; i < TP_DRUM_SET_MAX; i++)
        p.last_tuning[i] = -1;
    char *copy = strdup(text);
    if (!copy)
        return tp_error_set(err, p.filename, 0, 0, "out of memory");
    int status = parse_lines(&p, copy);
    if (status == 0)
        status = check_no_tie(&p);
    free(copy);
    if (status < 0) {
        tp_score_free(score);
        return -1;
    }
    start_pending_tunings(&p, p.next_onset_s);
    score->start_s = p.start_s;
    score->end_s = p.next_onset_s;
    return 0;
}

/* ---- files ----------------------------------------------------------------- */

/* Grows *buf to hold capacity bytes and a NUL; -1 with err when it cannot. */
static int grow_buffer(char **buf, size_t capacity, const char *path, struct tp_error *err)
{
    if (capacity > (size_t)SCORE_MAX_FILE_BYTES)
        return tp_error_set(err, path, 0, 0, "the score is larger than %ld MiB",
                            SCORE_MAX_FILE_BYTES >> 20);
    char *grown = realloc(*buf, capacity + 1);
    if (!grown)
        return tp_error_set(err, path, 0, 0, "out of memory reading the score");
    *buf = grown;
    return 0;
}

/* Reads a whole file into a NUL-terminated buffer; *bytes excludes the NUL. */
static char *read_file(const char *path, size_t *bytes, struct tp_error *err)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        tp_error_set(err, path, 0, 0, "cannot open the score: %s", strerror(errno));
        return NULL;
    }
    size_t size = 0, capacity = 0;
    char *buf = NULL;
    int failed = 0;
    for (size_t got = 1; got > 0 && !failed; size += got) {
        if (size == capacity) {
            capacity = capacity ? 2 * capacity : 4096;
            failed = grow_buffer(&buf, capacity, path, err) < 0;
        }
        got = failed ? 0 : fread(buf + size, 1, capacity - size, f);
    }
    if (!failed && ferror(f))
        failed = tp_error_set(err, path, 0, 0, "cannot read the score: %s", strerror(errno));
    fclose(f);
    if (failed) {
        free(buf);
        return NULL;
    }
    buf[size] = '\0';
    *bytes = size;
    return buf;
}

/* A NUL byte would end the text early: report where it is. */
static int check_no_nul(const char *path, const char *buf, size_t bytes, struct tp_error *err)
{
    const char *nul = memchr(buf, '\0', bytes);
    if (!nul)
        return 0;
    int line = 1;
    const char *line_start = buf;
    for (const char *s = buf; s < nul; s++)
        if (*s == '\n') {
            line++;
            line_start = s + 1;
        }
    return tp_error_set(err, path, line,
                        count_chars(line_start, (size_t)(nul - line_start)) + 1,
                        "NUL byte: a score is UTF-8 text");
}

int tp_score_parse_bytes(const char *text, size_t bytes, const char *filename,
                         const struct tp_performer_names *performers, struct tp_score *score,
                         struct tp_error *err)
{
    memset(score, 0, sizeof *score);
    tp_error_clear(err);
    if (check_no_nul(filename, text, bytes, err) != 0)
        return -1;
    return tp_score_parse(text, filename, performers, score, err);
}

int tp_score_load(const char *path, const struct tp_performer_names *performers,
                  struct tp_score *score, struct tp_error *err)
{
    memset(score, 0, sizeof *score);
    tp_error_clear(err);
    size_t bytes = 0;
    char *text = read_file(path, &bytes, err);
    if (!text)
        return -1;
    int status = tp_score_parse_bytes(text, bytes, path, performers, score, err);
    free(text);
    return status;
}

void tp_score_free(struct tp_score *score)
{
    free(score->notes);
    free(score->tunings);
    memset(score, 0, sizeof *score);
}

/* ---- humanizing ------------------------------------------------------------ */

/* splitmix64 (Steele, Lea, Flood 2014): a small generator whose stream
 * depends on the seed alone, the same on every machine. */
static uint64_t next_random(uint64_t *state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/* A standard normal deviate (Box and Muller 1958). */
static double normal_deviate(uint64_t *state)
{
    double u1 = ((double)(next_random(state) >> 11) + 1.0) / 9007199254740993.0;
    double u2 = (double)(next_random(state) >> 11) / 9007199254740992.0;
    return sqrt(-2.0 * log(u1)) * cos(2.0 * M_PI * u2);
}

/* How far a note of the hand may move: a quarter of the gap to that hand's
 * previous and next notes, so that no stroke comes nearer its neighbours
 * than half their scored distance. */
static double room_s(const struct tp_score *score, int i)
{
    double room_s = INFINITY;
    const struct tp_score_note *n = &score->notes[i];
    for (int j = i - 1; j >= 0; j--)
        if (score->notes[j].hand == n->hand) {
            room_s = 0.25 * (n->onset_s - score->notes[j].onset_s);
            break;
        }
    for (int j = i + 1; j < score->note_count; j++)
        if (score->notes[j].hand == n->hand) {
            room_s = fmin(room_s, 0.25 * (score->notes[j].onset_s - n->onset_s));
            break;
        }
    return room_s;
}

void tp_score_humanize(struct tp_score *score, double spread_s, unsigned seed)
{
    uint64_t state = seed;
    double *shift_s = malloc(((size_t)score->note_count + 1) * sizeof *shift_s);
    if (!shift_s || !(spread_s > 0.0)) {
        free(shift_s);
        return;
    }
    for (int i = 0; i < score->note_count; i++) {
        double limit_s = fmin(room_s(score, i), 3.0 * spread_s);
        shift_s[i] = fmax(-limit_s, fmin(limit_s, spread_s * normal_deviate(&state)));
    }
    for (int i = 0; i < score->note_count; i++)
        score->notes[i].onset_s = fmax(score->notes[i].onset_s + shift_s[i], 0.0);
    free(shift_s);
}
