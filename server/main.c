/* main.c — the timpanistd command line (not built yet). */
#include <stdio.h>
#include <string.h>

#include "shells.h"

int main(int argc, char **argv)
{
    struct tp_cli cli = {argv[0], "data", 0};
    if (argc > 1 && strcmp(argv[1], "render") == 0)
        return tp_render_command(argc - 1, argv + 1, &cli);
    return tp_serve_command(argc - 1, argv + 1, &cli);
}
