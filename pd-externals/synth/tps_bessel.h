/* tps_bessel.h — Bessel functions of the first kind and their zeros, for the
 * modes of a circular membrane fixed at its rim.
 *
 * In: an order m and an argument x; or a number of modes wanted.
 * Out: J_m(x); the zeros j_mn of J_m, found by safeguarded Newton iteration
 * inside brackets given by the interlacing of the zeros of J_m and J_m+1
 * (Watson, "A Treatise on the Theory of Bessel Functions", ch. XV), sorted
 * by value. Paper: section 4.1 (the modal membrane sound feedback).
 */
#ifndef TPS_BESSEL_H
#define TPS_BESSEL_H

#ifdef __cplusplus
extern "C" {
#endif

/* One zero of a Bessel function: the membrane mode (m, n) has m nodal
 * diameters and n nodal circles (the rim included). */
struct tps_bessel_zero {
    int m;       /* order, 0.. */
    int n;       /* 1-based index of the zero */
    double j;    /* the zero: J_m(j) = 0 */
};

/* J_m(x), the Bessel function of the first kind of order m >= 0. */
double tps_bessel_j(int m, double x);

/* dJ_m/dx at x. */
double tps_bessel_j_derivative(int m, double x);

/* The `count` smallest zeros j_mn of all J_m (m >= 0, n >= 1), each (m, n)
 * once, sorted by value (ties by m). out holds count entries.
 * Returns 0, or -1 when count < 1 or memory runs out. */
int tps_bessel_zeros_sorted(int count, struct tps_bessel_zero *out);

#ifdef __cplusplus
}
#endif

#endif
