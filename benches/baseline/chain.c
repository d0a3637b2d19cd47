/* The benchmark chain in straightforward C, for comparison with `ruch bench`:
 * N bodies at (i, 0), mass 1, ends fixed, springs k = 100, rest length 1, damping c along the
 * spring, gravity (0, -9.81), dt = 0.001, Euler-Cromer.
 * Build and run:  gcc -O3 -o chain chain.c -lm && ./chain N STEPS
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

int main(int argc, char **argv) {
    long n = argc > 1 ? atol(argv[1]) : 1000, steps = argc > 2 ? atol(argv[2]) : 10000;
    double k = 100.0, rest = 1.0, c = argc > 3 ? atof(argv[3]) : 0.5, g = -9.81, dt = 0.001;
    double *x = calloc(n, sizeof *x), *y = calloc(n, sizeof *y), *vx = calloc(n, sizeof *vx),
           *vy = calloc(n, sizeof *vy), *fx = calloc(n, sizeof *fx), *fy = calloc(n, sizeof *fy),
           *w = calloc(n, sizeof *w), *m = calloc(n, sizeof *m);
    for (long i = 0; i < n; i++) {
        x[i] = (double)i;
        m[i] = 1.0;
        w[i] = (i == 0 || i == n - 1) ? 0.0 : 1.0;
    }
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (long s = 0; s < steps; s++) {
        for (long i = 0; i < n; i++) {
            fx[i] = 0.0;
            fy[i] = m[i] * g;
        }
        for (long i = 0; i + 1 < n; i++) {
            double dx = x[i + 1] - x[i], dy = y[i + 1] - y[i];
            double dvx = vx[i + 1] - vx[i], dvy = vy[i + 1] - vy[i];
            double len = sqrt(dx * dx + dy * dy);
            double ux = dx / len, uy = dy / len;
            double mag = k * (len - rest) + c * (dvx * ux + dvy * uy);
            fx[i] += mag * ux; fy[i] += mag * uy;
            fx[i + 1] -= mag * ux; fy[i + 1] -= mag * uy;
        }
        for (long i = 0; i < n; i++) {
            vx[i] += fx[i] * w[i] * dt; vy[i] += fy[i] * w[i] * dt;
            x[i] += vx[i] * dt; y[i] += vy[i] * dt;
        }
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double seconds = (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec), sum = 0.0;
    for (long i = 0; i < n; i++) sum += x[i] + y[i];
    printf("%ld bodies, %ld steps: %.3f ns per body-step, checksum %.17g\n", n, steps,
           seconds * 1e9 / ((double)steps * n), sum);
    return 0;
}
