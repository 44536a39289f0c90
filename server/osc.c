/* osc.c — the OSC daemon (not built yet). */
#include <stdio.h>

#include "shells.h"

int tp_serve_command(int argc, char **argv, struct tp_cli *cli)
{
    (void)argc;
    (void)argv;
    (void)cli;
    fprintf(stderr, "timpanistd serve: not built yet\n");
    return 1;
}
