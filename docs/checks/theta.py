"""A one-parameter family of Verlet velocity predictions on the damped-oscillator lesson (m = 1,
k = 4, c = 4ζ, x0 = 1, dt = 0.1 s, 40 s): v̂ = u_{n+1/2} + dt/2·((1 + θ)·a_n − θ·a_{n−1}), θ = −1/2 the
two-point prediction, 0 the one-point, 1 linear extrapolation. Prints the worst and the final error
of total + dissipated energy and the linear stability limit ω·dt of each."""
import numpy as np
def run(th, zeta, dt, T=40.0):
    k, c = 4.0, 4.0 * zeta
    x, v = 1.0, 0.0
    a = -k * x - c * v
    u = v - a * dt / 2; ap = a
    W = 0.0; P = c * v * v
    E0 = 0.5 * v * v + 0.5 * k * x * x
    worst = 0
    for n in range(round(T / dt)):
        u += a * dt; x += u * dt
        vh = u + dt / 2 * ((1 + th) * a - th * ap)
        ap = a
        a = -k * x - c * vh
        v = u + a * dt / 2
        Pn = c * vh * vh
        W += (P + Pn) * dt / 2; P = Pn
        e = (0.5 * v * v + 0.5 * k * x * x + W - E0) / E0
        worst = max(worst, abs(e))
    return worst, e
def limit(th, zeta, omega=2.0):
    k, c = omega**2, 2*zeta*omega
    def stable(dt):
        # state (x, u, a, ap)
        # u' = u + dt a; x' = x + dt u'; vh = u' + dt/2((1+th)a - th ap); a' = -k x' - c vh; ap' = a
        U = np.array([0, 1, dt, 0.0]); X = np.array([1, 0, 0, 0.0]) + dt * U
        VH = U + dt / 2 * np.array([0, 0, 1 + th, -th])
        A = -k * X - c * VH
        M = np.array([X, U, A, [0, 0, 1, 0.0]])
        return np.max(np.abs(np.linalg.eigvals(M))) <= 1 + 1e-9
    # the first unstable dt on a grid, then bisection
    lo, hi = 1e-3, 10.0
    dts = np.linspace(1e-3, 1.2, 4000)
    for d in dts:
        if not stable(d):
            hi = d; break
        lo = d
    for _ in range(50):
        m = (lo + hi) / 2
        if stable(m): lo = m
        else: hi = m
    return lo * omega
for zeta in [0.05, 0.5, 1.0]:
    for th in [-0.5, 0.0, 0.25, 0.5, 1.0]:
        w, e = run(th, zeta, 0.1)
        print(f"zeta {zeta} theta {th:+.2f}: max dE/E0 {w:.3e} final {e:+.3e}  limit omega*dt {limit(th, zeta):.4f}")
