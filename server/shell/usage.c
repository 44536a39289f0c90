/* usage.c — the usage texts of usage.h. Every range printed here is the
 * constant the option's parser checks against. */
#include "usage.h"

#include "daemon.h"
#include "osc_protocol.h"
#include "render.h"
#include "simulation.h"
#include "tps_render.h"

#ifndef TP_DATADIR
#define TP_DATADIR "/usr/local/share/timpanist"
#endif

void tp_usage_serve(FILE *out)
{
    fprintf(out,
            "timpanistd [serve] [--port N] [--bind ADDR] [--scores DIR] [--rate HZ]\n"
            "                   [--unsubscribe-others]\n"
            "  The live daemon (the default command): steps the simulation in real time,\n"
            "  plays scores and live hits it is sent over OSC (UDP) and sends every\n"
            "  impact to its subscribers.\n"
            "    --port N       UDP port to listen on (default %s; 0 picks a free one)\n"
            "    --bind ADDR    numeric IPv4 address to listen at (default %s: this\n"
            "                   machine only)\n"
            "    --scores DIR   the only directory /score/load reads from\n"
            "                   (default DATA/scores)\n"
            "    --rate HZ      physics steps per second, %g..%g (default 1000; render\n"
            "                   goes to %g, but in real time a step's sleep must stay\n"
            "                   above 100 us)\n"
            "    --unsubscribe-others\n"
            "                   let /unsubscribe remove a subscription of another host\n"
            "                   than the sender's (by default each host removes only\n"
            "                   its own)\n",
            TP_DAEMON_DEFAULT_PORT, TP_DAEMON_DEFAULT_BIND, TP_DAEMON_RATE_MIN_HZ,
            TP_DAEMON_RATE_MAX_HZ, TP_SIMULATION_RATE_MAX_HZ);
}

void tp_usage_render(FILE *out)
{
    fprintf(out,
            "timpanistd render SCORE [--events F.csv] [--trajectory F.csv] [--audio F.wav]\n"
            "                  [--sound sample|signal|modal] [--gain DB]\n"
            "                  [--audio-format pcm24|pcm16|float] [--motion F.bvh]\n"
            "                  [--motion-rate HZ] [--kinematic] [--rate HZ]\n"
            "                  [--gains JOINT:KS:KD]...\n"
            "                  [--humanize MS] [--seed N]\n"
            "  Simulates SCORE as fast as the machine allows and writes the files asked\n"
            "  for, all of them or none; the same score, options and build give\n"
            "  byte-identical files. Strokes that never struck the head, roll\n"
            "  strokes that met it again within 30 ms (a buzz), and rolls whose strokes\n"
            "  struck more than 3 %% softer than single strokes of their dynamic are\n"
            "  warned of on stderr at their note's line and column.\n"
            "    --events F.csv      one row per stick-head contact\n"
            "    --trajectory F.csv  the stick tips at %d Hz: the centres of the felt\n"
            "                        balls (radius %.3f m), x y z in m, z above the\n"
            "                        head (%.3f at a touch)\n"
            "    --audio F.wav       the impacts through the sound feedback, 48 kHz\n"
            "                        (.wav or .flac)\n"
            "    --sound KIND        sample, signal or modal (default modal), each at the\n"
            "                        one reference level: a mf legato stroke at the\n"
            "                        beating spot peaks at %.1f dBFS\n"
            "    --gain DB           the audio's gain, %g..%g dB (default 0); the levels\n"
            "                        are written as played, never rescaled, with a\n"
            "                        warning when the mix passes 0 dBFS\n"
            "    --audio-format F    pcm24 (default), pcm16, or float (.wav only; keeps\n"
            "                        a mix beyond full scale)\n"
            "    --motion F.bvh      the motion as BVH, in the gesture database's hierarchy\n"
            "                        (z up, metres)\n"
            "    --kinematic         the plan alone (forward kinematics, no physics, so\n"
            "                        no --events or --audio)\n"
            "    --rate HZ           physics steps per second, %g..%g (default 1000)\n"
            "    --motion-rate HZ    the motion's frames per second, %g..%g, a whole\n"
            "                        divisor of --rate (default %d, or the nearest\n"
            "                        divisor)\n"
            "    --gains J:KS:KD     servo gains of joint J (N m/rad, N m s/rad) instead\n"
            "                        of the automatic ones, repeatable\n"
            "    --humanize MS       each onset moved by a random amount, normally\n"
            "                        distributed with this standard deviation, ms, at\n"
            "                        most %g (default 0: exactly as scored)\n"
            "    --seed N            the seed of --humanize's draws, 0..4294967295\n"
            "                        (default 0)\n",
            TP_RENDER_TRAJECTORY_RATE_HZ, TP_MALLET_RADIUS_M, TP_MALLET_RADIUS_M,
            tps_stroke_peak_dbfs(TPS_REFERENCE_VELOCITY_MPS, TPS_REFERENCE_FORCE_N),
            TPS_RENDER_MIN_GAIN_DB, TPS_RENDER_MAX_GAIN_DB, TP_SIMULATION_RATE_MIN_HZ,
            TP_SIMULATION_RATE_MAX_HZ, TP_RENDER_MOTION_RATE_MIN_HZ, TP_SIMULATION_RATE_MAX_HZ,
            TP_RENDER_MOTION_RATE_HZ, TP_RENDER_HUMANIZE_MAX_MS);
}

void tp_usage_check(FILE *out)
{
    fputs("timpanistd check SCORE|FILE.mid\n"
          "  Validates SCORE (its syntax, and a gesture unit in the database for every\n"
          "  note) and prints a summary: notes per hand, rests, first onset, end,\n"
          "  duration, tempo range. With --verbose, one line per note: index, onset\n"
          "  (s), hand, variation, location, dynamic, beats, tempo.\n",
          out);
}

void tp_usage_import(FILE *out)
{
    fputs("timpanistd import FILE.mid [--track N] [--channel N] [-o FILE.score]\n"
          "  Writes a Standard MIDI File (format 0 or 1) as a gesture score: the tempo\n"
          "  map as tempo lines, a set of drums and tune lines chosen for the part,\n"
          "  velocities as dynamics, hands alternating. check and render take a MIDI\n"
          "  file directly, imported with the defaults.\n"
          "    --track N      only track N (1..; default every track)\n"
          "    --channel N    only channel N, 1..16 (default every channel but 10,\n"
          "                   General MIDI's drums)\n"
          "    -o FILE.score  write the score there (default standard output)\n",
          out);
}

void tp_usage_common(FILE *out)
{
    fputs("options of every command:\n"
          "    --data DIR     the data directory (gesture database, scores, samples);\n"
          "                   default $TIMPANIST_DATA, else ../data next to the binary\n"
          "                   when it holds gestures/index.tsv (a source tree), else\n"
          "                   " TP_DATADIR "\n"
          "    --verbose, -v  say more (twice or -vv: more still)\n"
          "    --help, -h     this text;  --version  the version\n",
          out);
}

void tp_usage_osc(FILE *out)
{
    char rows[8192];
    tp_osc_describe(rows, sizeof rows);
    fprintf(out, "OSC in (serve); a number may be an int or a float:\n%s\n", rows);
    tp_osc_describe_out(rows, sizeof rows);
    fprintf(out, "OSC out:\n%s\nSee timpanistd(1).\n", rows);
}

void tp_usage_all(FILE *out)
{
    fputs("usage:\n", out);
    tp_usage_serve(out);
    fputc('\n', out);
    tp_usage_render(out);
    fputc('\n', out);
    tp_usage_check(out);
    fputc('\n', out);
    tp_usage_import(out);
    fputs("\ntimpanistd --help | -h | --version\n\n", out);
    tp_usage_common(out);
    fputs("\nexit status: 0 success, 1 runtime failure, 2 bad usage or bad input; errors\n"
          "in a file are reported as FILE:LINE:COL: error: MESSAGE on stderr.\n\n",
          out);
    tp_usage_osc(out);
}
