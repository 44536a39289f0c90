/* render.c — the offline renderer (not built yet). */
#include <stdio.h>

#include "shells.h"

int tp_render_command(int argc, char **argv, struct tp_cli *cli)
{
    (void)argc;
    (void)argv;
    (void)cli;
    fprintf(stderr, "timpanistd render: not built yet\n");
    return 1;
}
