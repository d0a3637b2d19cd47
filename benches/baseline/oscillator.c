/* The oscillator lesson (m = 1 kg, k = 4 N/m, x0 = 1 m, v0 = 0) under ruch's velocity-form Verlet
 * with the Taylor start, as a plain C loop: the floor for the per-step cost of a 1-body scene.
 * Its x and v are ruch's to the last bit (`ruch run oscillator --integrator verlet --dt 0.01
 * --steps S --every S`).
 * Build and run:  gcc -O3 -o oscillator oscillator.c && ./oscillator STEPS
 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

int main(int argc, char **argv) {
    long steps = argc > 1 ? atol(argv[1]) : 628319;
    double k = 4.0, dt = 0.01, x = 1.0, v = 0.0;
    double a = -(x * k);            /* a_0 = F/m, m = 1 */
    double u = v - a * (dt / 2.0);  /* u_{-1/2}, so that u_{1/2} = v_0 + a_0·dt/2 */
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (long s = 0; s < steps; s++) {
        u += a * dt;
        x += u * dt;
        a = -(x * k);
    }
    v = u + a * (dt / 2.0);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double seconds = (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec);
    printf("%ld steps: %.3f ns per step, x %.17g, v %.17g\n", steps, seconds * 1e9 / steps, x, v);
    return 0;
}
