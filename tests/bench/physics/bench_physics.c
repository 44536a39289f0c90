/* bench_physics.c — the physics engine's speed on a score.
 *
 * In: the gesture database directory, a score, a repeat count. Out (stdout):
 * the time to load the score (planning, leads from the plan's kinematics),
 * then, for the stepping with event collection (the work of the daemon's
 * loop and of the renderer's, files aside), the real-time factor (simulated
 * seconds per wall second and per CPU second), microseconds per physics step
 * and the share spent inside dWorldStep versus our code (tp_simulation_stats).
 * The best of the repeats is reported. Section 3 of the paper, as a whole.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "simulation.h"

static double clock_s(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

struct figures {
    double load_s, wall_s, cpu_s, simulated_s;
    long events;
    struct tp_simulation_stats stats;
};

static int run_once(const struct tp_gesture_db *db, const struct tp_score *score,
                    struct figures *out)
{
    struct tp_simulation_config config;
    tp_simulation_config_default(&config, db);
    struct tp_error err;
    struct tp_simulation *sim = tp_simulation_new(&config, &err);
    if (!sim) {
        fprintf(stderr, "bench_physics: %s\n", err.msg);
        return -1;
    }
    double load_start = clock_s(CLOCK_MONOTONIC);
    if (tp_simulation_play_score(sim, score, 0.0, &err) != 0) {
        char text[512];
        fprintf(stderr, "bench_physics: %s\n", tp_error_format(&err, text, sizeof text));
        tp_simulation_free(sim);
        return -1;
    }
    out->load_s = clock_s(CLOCK_MONOTONIC) - load_start;
    double end_s = tp_simulation_score_end_s(sim) + 0.5;
    out->events = 0;
    double wall = clock_s(CLOCK_MONOTONIC), cpu = clock_s(CLOCK_PROCESS_CPUTIME_ID);
    while (tp_simulation_time_s(sim) < end_s) {
        tp_simulation_step(sim);
        struct tp_event event;
        while (tp_simulation_next_event(sim, &event))
            out->events++;
    }
    out->wall_s = clock_s(CLOCK_MONOTONIC) - wall;
    out->cpu_s = clock_s(CLOCK_PROCESS_CPUTIME_ID) - cpu;
    out->simulated_s = tp_simulation_time_s(sim);
    tp_simulation_stats(sim, &out->stats);
    tp_simulation_free(sim);
    return 0;
}

static void report(const char *path, const struct tp_score *score, const struct figures *f)
{
    const struct tp_simulation_stats *st = &f->stats;
    double per_step_us = 1e6 * f->wall_s / st->steps;
    double inside = st->physics_s / (st->physics_s + st->control_s);
    printf("score %s: %d notes, %.1f s simulated, %ld events\n", path, score->note_count,
           f->simulated_s, f->events);
    printf("load (plan + leads from the plan's kinematics): %.3f s\n", f->load_s);
    printf("real-time factor: %.0f x (wall), %.0f x (CPU)\n", f->simulated_s / f->wall_s,
           f->simulated_s / f->cpu_s);
    printf("per physics step: %.2f us (%ld steps at %.0f Hz)\n", per_step_us, st->steps,
           st->steps / f->simulated_s);
    printf("inside ODE (dWorldStep): %.0f %%, our code (planner, servos, contacts): %.0f %%\n",
           100 * inside, 100 * (1 - inside));
    printf("  = %.2f us in dWorldStep + %.2f us ours per step\n", 1e6 * st->physics_s / st->steps,
           1e6 * st->control_s / st->steps);
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: bench_physics GESTURE_DIR SCORE [REPEATS]\n");
        return 2;
    }
    int repeats = argc > 3 ? atoi(argv[3]) : 3;
    struct tp_gesture_db db;
    struct tp_error err;
    char text[512];
    if (tp_gesture_db_load(argv[1], &db, &err) != 0) {
        fprintf(stderr, "bench_physics: %s\n", tp_error_format(&err, text, sizeof text));
        return 1;
    }
    const char *names[64];
    int count = db.performer_count < 64 ? db.performer_count : 64;
    tp_gesture_db_performer_names(&db, names);
    struct tp_performer_names performers = {names, count};
    struct tp_score score;
    if (tp_score_load(argv[2], &performers, &score, &err) != 0) {
        fprintf(stderr, "bench_physics: %s\n", tp_error_format(&err, text, sizeof text));
        return 1;
    }
    struct figures best = {0}, f;
    for (int r = 0; r < repeats; r++)
        if (run_once(&db, &score, &f) == 0 && (r == 0 || f.wall_s < best.wall_s))
            best = f;
    if (best.stats.steps > 0)
        report(argv[2], &score, &best);
    tp_score_free(&score);
    tp_gesture_db_free(&db);
    return best.stats.steps > 0 ? 0 : 1;
}
