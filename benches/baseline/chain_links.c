/* The benchmark chain (see chain.c) in the loop the compiler can vectorise: the springs first, into
 * a per-link array, then the bodies; positions, velocities and forces as separate x and y arrays.
 * Same scene, same method (Euler-Cromer), and the operations in ruch's order, so that with
 * -ffp-contract=off (no fused multiply-adds) its checksum is ruch's to the last bit.
 * Build and run (SSE2, then AVX2; neither uses -ffast-math). -fno-math-errno only lets sqrt skip
 * setting errno for a negative argument (it has none here), which GCC needs to vectorise it; the
 * bits are those without it:
 *   gcc -O3 -ffp-contract=off -fno-math-errno -o chain_links chain_links.c -lm
 *   gcc -O3 -ffp-contract=off -fno-math-errno -march=x86-64-v3 -o chain_links_v3 chain_links.c -lm
 *   ./chain_links N STEPS
 * Check with -fopt-info-vec-optimized that both loops of a step are vectorised: GCC 12 vectorises
 * neither fmax nor an errno-setting sqrt, nor loops over pointers that may alias.
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

/* The springs into the per-link arrays: restrict-qualified, so that the compiler may vectorise,
 * and max written as a comparison (GCC does not vectorise fmax). */
static void links(long n, const double *restrict x, const double *restrict y,
                  const double *restrict vx, const double *restrict vy, double *restrict lx,
                  double *restrict ly, double k, double rest, double c) {
    for (long i = 0; i + 1 < n; i++) {
        double dx = x[i + 1] - x[i], dy = y[i + 1] - y[i];
        double dvx = vx[i + 1] - vx[i], dvy = vy[i + 1] - vy[i];
        double len = sqrt(dx * dx + dy * dy);
        double safe = len > DBL_MIN ? len : DBL_MIN;
        double ux = dx / safe, uy = dy / safe;
        double mag = k * (len - rest) + c * (dvx * ux + dvy * uy);
        lx[i + 1] = ux * mag;
        ly[i + 1] = uy * mag;
    }
}

int main(int argc, char **argv) {
    long n = argc > 1 ? atol(argv[1]) : 1000, steps = argc > 2 ? atol(argv[2]) : 10000;
    double k = 100.0, rest = 1.0, c = argc > 3 ? atof(argv[3]) : 0.5, g = -9.81, dt = 0.001;
    if (n < 3 || steps < 0) return 2;
    double *x = calloc(n, sizeof *x), *y = calloc(n, sizeof *y), *vx = calloc(n, sizeof *vx),
           *vy = calloc(n, sizeof *vy), *w = calloc(n, sizeof *w), *m = calloc(n, sizeof *m);
    /* Link i joins bodies i and i + 1; lx[0] and lx[n] stay 0, so body i feels l[i + 1] − l[i]. */
    double *lx = calloc(n + 1, sizeof *lx), *ly = calloc(n + 1, sizeof *ly);
    for (long i = 0; i < n; i++) {
        x[i] = (double)i;
        m[i] = (i == 0 || i == n - 1) ? 0.0 : 1.0;
        w[i] = (i == 0 || i == n - 1) ? 0.0 : 1.0;
    }
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (long s = 0; s < steps; s++) {
        links(n, x, y, vx, vy, lx, ly, k, rest, c);
        for (long i = 0; i < n; i++) {
            double fx = 0.0 * m[i] + (lx[i + 1] - lx[i]), fy = g * m[i] + (ly[i + 1] - ly[i]);
            vx[i] += fx * (w[i] * dt);
            vy[i] += fy * (w[i] * dt);
            x[i] += vx[i] * dt;
            y[i] += vy[i] * dt;
        }
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double seconds = (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec), sum = 0.0;
    for (long i = 0; i < n; i++) sum += x[i] + y[i];
    printf("%ld bodies, %ld steps: %.3f ns per body-step, checksum %.17g\n", n, steps,
           seconds * 1e9 / ((double)steps * n), sum);
    return 0;
}
