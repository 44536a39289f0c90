/* import.c — `timpanistd import FILE.mid [--track N] [--channel N] [-o FILE.score]`:
 * a Standard MIDI File as a gesture score (midi_import.h), on standard
 * output or into FILE.score.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "midi_import.h"
#include "shells.h"
#include "usage.h"

struct import_options {
    const char *input, *output;
    struct tp_midi_select select;
};

static int number_option(const char *name, const char *value, int most, int *out)
{
    char *end;
    long n = value ? strtol(value, &end, 10) : 0;
    if (!value || !*value || *end || n < 1 || n > most) {
        char what[64];
        snprintf(what, sizeof what, "import: %s needs a number 1..%d", name, most);
        return tp_usage_error(what, value);
    }
    *out = (int)n;
    return EXIT_OK;
}

static int parse_options(int argc, char **argv, struct import_options *o)
{
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *value = i + 1 < argc ? argv[i + 1] : NULL;
        int status = EXIT_OK;
        if (strcmp(a, "--track") == 0) {
            status = number_option(a, value, 65535, &o->select.track);
            i++;
        } else if (strcmp(a, "--channel") == 0) {
            status = number_option(a, value, 16, &o->select.channel);
            i++;
        } else if (strcmp(a, "-o") == 0 || strcmp(a, "--output") == 0) {
            if (!value)
                return tp_usage_error("import: -o needs a file", NULL);
            o->output = value;
            i++;
        } else if (a[0] == '-' && a[1] != '\0')
            return tp_usage_error("import: unknown option", a);
        else if (o->input)
            return tp_usage_error("import takes one MIDI file; unexpected", a);
        else
            o->input = a;
        if (status != EXIT_OK)
            return status;
    }
    return o->input ? EXIT_OK : tp_usage_error("import needs a MIDI file", NULL);
}

static int write_text(const char *path, const char *text)
{
    FILE *f = path ? fopen(path, "w") : stdout;
    if (!f) {
        fprintf(stderr, "%s: error: cannot create: ", path);
        perror(NULL);
        return EXIT_RUNTIME;
    }
    int failed = fputs(text, f) < 0;
    failed |= path ? fclose(f) != 0 : fflush(f) != 0;
    if (failed) {
        fprintf(stderr, "%s: error: cannot write\n", path ? path : "standard output");
        return EXIT_RUNTIME;
    }
    return EXIT_OK;
}

int tp_import_command(int argc, char **argv, struct tp_cli *cli)
{
    (void)cli;
    for (int i = 1; i < argc; i++)
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            printf("usage: ");
            tp_usage_import(stdout);
            printf("\n");
            tp_usage_common(stdout);
            return EXIT_OK;
        }
    struct import_options o = {0};
    int status = parse_options(argc, argv, &o);
    if (status != EXIT_OK)
        return status;
    unsigned char *bytes;
    size_t size;
    char *text = NULL;
    struct tp_error err;
    if (tp_input_read(o.input, &bytes, &size, &err) == 0) {
        status = tp_midi_import(bytes, size, o.input, &o.select, &text, &err);
        free(bytes);
    } else
        status = -1;
    if (status != 0) {
        char line[512];
        fprintf(stderr, "%s\n", tp_error_format(&err, line, sizeof line));
        return EXIT_USAGE;
    }
    status = write_text(o.output, text);
    free(text);
    return status;
}
