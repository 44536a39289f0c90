/* bench_membrane.c — cost of the modal membrane of the synthesis library.
 *
 * In: argv[1] modes (default 1024), argv[2] seconds of audio (default 10).
 * Out: one line "membrane-c MODES modes: X ns per mode-sample (Y x real time)"
 * for 48 kHz audio in Pd-sized blocks of 64, the drum struck every 0.5 s.
 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "tps_membrane.h"

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

int main(int argc, char **argv)
{
    int modes = argc > 1 ? atoi(argv[1]) : 1024;
    double seconds = argc > 2 ? atof(argv[2]) : 10.0;
    const double rate_hz = 48000.0;
    const int block = 64;
    tps_membrane *membrane = tps_membrane_create(rate_hz);
    if (!membrane || tps_membrane_set_modes(membrane, modes, NULL) != 0) {
        fprintf(stderr, "bench_membrane: cannot build %d modes\n", modes);
        return 1;
    }
    struct tps_strike hit = {0.667, 0.3, 4.0, 20.0, 0.0};
    float out[64];
    long blocks = (long)(seconds * rate_hz / block);
    double checksum = 0.0;
    double start = now_s();
    for (long b = 0; b < blocks; b++) {
        if (b % (long)(0.5 * rate_hz / block) == 0)
            tps_membrane_strike(membrane, &hit);
        tps_membrane_process(membrane, out, block);
        checksum += out[0];
    }
    double elapsed = now_s() - start;
    double mode_samples = (double)modes * blocks * block;
    printf("membrane-c %d modes: %.3f ns per mode-sample (%.1f x real time, checksum %.3g)\n",
           modes, elapsed * 1e9 / mode_samples, blocks * block / rate_hz / elapsed, checksum);
    tps_membrane_destroy(membrane);
    return 0;
}
