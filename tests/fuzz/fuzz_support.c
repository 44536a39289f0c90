/* fuzz_support.c — see fuzz_support.h. */
#include "fuzz_support.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#ifndef TP_FUZZ_DATA_DIR
#define TP_FUZZ_DATA_DIR "data"
#endif
#ifndef TP_FUZZ_WORK_DIR
#define TP_FUZZ_WORK_DIR "build/fuzz/work"
#endif

void tp_fuzz_require(int ok, const char *what)
{
    if (ok)
        return;
    fprintf(stderr, "fuzz: property violated: %s\n", what);
    abort();
}

const char *tp_fuzz_data_dir(void)
{
    const char *dir = getenv("TIMPANIST_DATA");
    return dir && dir[0] ? dir : TP_FUZZ_DATA_DIR;
}

/* mkdir -p of a path of at most 4095 bytes. */
static void make_directories(const char *path)
{
    char partial[4096];
    snprintf(partial, sizeof partial, "%s", path);
    for (char *slash = partial + 1; *slash; slash++) {
        if (*slash != '/')
            continue;
        *slash = '\0';
        mkdir(partial, 0755);
        *slash = '/';
    }
    if (mkdir(partial, 0755) != 0 && errno != EEXIST) {
        fprintf(stderr, "fuzz: cannot make %s: %s\n", partial, strerror(errno));
        abort();
    }
}

const char *tp_fuzz_work_dir(void)
{
    static int made;
    if (!made) {
        make_directories(TP_FUZZ_WORK_DIR);
        made = 1;
    }
    return TP_FUZZ_WORK_DIR;
}

static struct tp_gesture_db fuzz_db;
static const char **fuzz_names;
static struct tp_performer_names fuzz_performers;

const struct tp_gesture_db *tp_fuzz_gesture_db(void)
{
    if (fuzz_names)
        return &fuzz_db;
    char dir[4200];
    struct tp_error err;
    snprintf(dir, sizeof dir, "%s/gestures", tp_fuzz_data_dir());
    if (tp_gesture_db_load(dir, &fuzz_db, &err) != 0) {
        char text[600];
        fprintf(stderr, "fuzz: %s\n", tp_error_format(&err, text, sizeof text));
        abort();
    }
    fuzz_names = calloc((size_t)fuzz_db.performer_count + 1, sizeof *fuzz_names);
    tp_fuzz_require(fuzz_names != NULL, "memory for the performer names");
    tp_gesture_db_performer_names(&fuzz_db, fuzz_names);
    fuzz_performers.names = fuzz_names;
    fuzz_performers.count = fuzz_db.performer_count;
    return &fuzz_db;
}

const struct tp_performer_names *tp_fuzz_performers(void)
{
    tp_fuzz_gesture_db();
    return &fuzz_performers;
}

char *tp_fuzz_text(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    tp_fuzz_require(text != NULL, "memory for the input's copy");
    memcpy(text, data, size);
    text[size] = '\0';
    return text;
}
