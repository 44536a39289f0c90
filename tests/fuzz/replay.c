/* replay.c — a main for the fuzzing harnesses without libFuzzer, built with
 * the normal compiler: runs inputs through one harness, as `make test` does
 * with every seed and regression input (tests/integration/fuzz-replay.sh).
 *
 * In: files and directories (each regular file in a directory is one input,
 * in name order). Out: one line per input on stdout with -v; exit status 0
 * when every input ran, 1 when one could not be read; an input that breaks
 * the harness aborts the process, as under libFuzzer.
 */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fuzz_support.h"

static int verbose;

static int replay_file(const char *path)
{
    FILE *file = fopen(path, "rb");
    if (!file) {
        fprintf(stderr, "replay: cannot open %s\n", path);
        return -1;
    }
    size_t size = 0, capacity = 4096;
    uint8_t *data = malloc(capacity);
    size_t got;
    while (data && (got = fread(data + size, 1, capacity - size, file)) > 0) {
        size += got;
        uint8_t *grown = size == capacity ? realloc(data, capacity *= 2) : data;
        if (!grown)
            free(data);
        data = grown;
    }
    int failed = !data || ferror(file);
    fclose(file);
    if (failed) {
        fprintf(stderr, "replay: cannot read %s\n", path);
        free(data);
        return -1;
    }
    if (verbose)
        printf("%s (%zu bytes)\n", path, size);
    LLVMFuzzerTestOneInput(data, size);
    free(data);
    return 0;
}

static int by_name(const struct dirent **a, const struct dirent **b)
{
    return strcmp((*a)->d_name, (*b)->d_name);
}

/* Every regular file of a directory, or the file itself; counts them in
 * *inputs. Returns how many could not be read. */
static int replay_path(const char *path, int *inputs)
{
    struct stat info;
    if (stat(path, &info) != 0) {
        fprintf(stderr, "replay: no such file or directory: %s\n", path);
        return 1;
    }
    if (!S_ISDIR(info.st_mode)) {
        ++*inputs;
        return replay_file(path) != 0;
    }
    struct dirent **entries;
    int count = scandir(path, &entries, NULL, by_name);
    int unreadable = count < 0;
    for (int i = 0; i < count; i++) {
        char file[4096];
        snprintf(file, sizeof file, "%s/%s", path, entries[i]->d_name);
        if (stat(file, &info) == 0 && S_ISREG(info.st_mode)) {
            ++*inputs;
            unreadable += replay_file(file) != 0;
        }
        free(entries[i]);
    }
    free(entries);
    return unreadable;
}

int main(int argc, char **argv)
{
    int first = 1;
    if (argc > 1 && strcmp(argv[1], "-v") == 0) {
        verbose = 1;
        first = 2;
    }
    LLVMFuzzerInitialize(&argc, &argv);
    int unreadable = 0, inputs = 0;
    for (int i = first; i < argc; i++)
        unreadable += replay_path(argv[i], &inputs);
    printf("replayed %d inputs\n", inputs);
    return unreadable ? 1 : 0;
}
