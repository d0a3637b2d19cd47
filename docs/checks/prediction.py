"""Verlet's two velocity predictions, checked independently (numpy, docs/checks/ruchpy.py):
on a damped oscillator over zeta the orders, energy error and drift and the limits; on every damped
built-in lesson the energy error and drift at the lesson's dt and the limits."""
import sys, os
import numpy as np
from ruchpy import Scene, radius, largest_stable

HERE = os.path.dirname(os.path.abspath(__file__))
LESSONS = os.path.join(HERE, "..", "..", "lessons")
METHODS = ["verlet-two-point", "verlet"]  # the two-point and the one-point prediction


def energy_errors(s, method, dt, steps):
    r, v, E = s.run(method, dt, steps)
    err = (E - E[0]) / s.error_scale(E[0])
    return r, np.max(np.abs(err)), err[-1]


def exact_x(t, omega, zeta):
    if zeta < 1:
        wd = omega * np.sqrt(1 - zeta ** 2)
        return np.exp(-zeta * omega * t) * (np.cos(wd * t) + zeta * omega / wd * np.sin(wd * t))
    return np.exp(-omega * t) * (1 + omega * t)


def limit(s, method):
    req = s.equilibrium()
    K, C = s.KC(req)
    return largest_stable(lambda dt: radius(s.step_matrix(method, dt, K, C)) <= 1 + 1e-9, s.dt)


def oscillators():
    for zeta in [0.01, 0.1, 0.5, 1.0]:
        s = Scene(os.path.join(LESSONS, "damped-oscillator.toml"))
        s.c[:] = 4.0 * zeta  # m = 1, k = 4: c = 2·zeta·sqrt(k·m)
        steps = round(s.duration / s.dt)
        for method in METHODS:
            pos, en = [], []
            for k in range(8):
                dt = s.dt / 2 ** k
                r, worst, final = energy_errors(s, method, dt, steps * 2 ** k)
                pos.append(abs(r[1, 0] - exact_x(steps * s.dt, 2.0, zeta)))
                en.append(worst)
                if k == 0:
                    first = (worst, final)
            order = lambda e: " ".join(f"{np.log2(e[i] / e[i + 1]):.3f}" for i in range(7))
            print(f"oscillator zeta = {zeta} | {method} | {order(pos)} | {order(en)} | "
                  f"{first[0]:.3e} | {first[1]:+.3e} | {limit(s, method):.6f} s")


def lessons():
    for name in ["damped-oscillator", "spring-chain", "braid", "goo-bridge", "jelly-cube"]:
        s = Scene(os.path.join(LESSONS, name + ".toml"))
        steps = round(s.duration / s.dt)
        for method in METHODS:
            r, worst, final = energy_errors(s, method, s.dt, steps)
            print(f"{name} | {method} | {worst:.3e} | {final:+.3e}")
            if method == "verlet" and len(sys.argv) > 1:  # the final positions, to compare with ruch run
                np.savetxt(os.path.join(sys.argv[1], name + ".txt"), r)


if __name__ == "__main__":
    lessons()
    oscillators()
