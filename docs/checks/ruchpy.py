"""An independent re-implementation of ruch's scenes and steps, written from the README's formulas.

Lesson files are read with tomllib; forces, energies, the three steps (Verlet with both velocity
predictions), the static equilibrium (Newton on the analytic stiffness) and the linearised step
matrices from the analytic K and C are all written here, without any of ruch's code.
"""
import tomllib
import numpy as np


class Scene:
    def __init__(self, path):
        with open(path, "rb") as f:
            doc = tomllib.load(f)
        sim = doc["sim"]
        self.D = sim["dimensions"]
        self.dt = sim["dt"]
        self.duration = sim.get("duration", 10.0)
        self.g = np.array(sim.get("gravity", [0.0] * self.D), float)
        self.drag = sim.get("drag", 0.0)
        names, mass, pos, vel = [], [], [], []
        for b in doc.get("body", []):
            names.append(b["name"])
            mass.append(0.0 if b.get("fixed", False) else b["mass"])
            pos.append(b["position"])
            vel.append(b.get("velocity", [0.0] * self.D))
        idx = {n: i for i, n in enumerate(names)}
        springs = []
        for s in doc.get("spring", []):
            a, b = idx[s["between"][0]], idx[s["between"][1]]
            L = s.get("rest_length", float(np.linalg.norm(np.subtract(pos[b], pos[a]))))
            springs.append((a, b, s["stiffness"], L, s.get("damping", 0.0)))
        for c in doc.get("chain", []):
            a, b = idx[c["from"]], idx[c["to"]]
            start, end = np.array(pos[a], float), np.array(pos[b], float)
            n = c["count"]
            L = float(np.linalg.norm(end - start)) / (n + 1)
            prev = a
            for i in range(1, n + 1):
                names.append(f"{c['from']}-{c['to']}.{i}")
                mass.append(c["mass"])
                pos.append(list(start + (end - start) * i / (n + 1)))
                vel.append([0.0] * self.D)
                springs.append((prev, len(names) - 1, c["stiffness"], L, c.get("damping", 0.0)))
                prev = len(names) - 1
            springs.append((prev, b, c["stiffness"], L, c.get("damping", 0.0)))
        self.m = np.array(mass, float)
        self.w = np.where(self.m > 0, 1.0 / np.where(self.m > 0, self.m, 1.0), 0.0)
        self.r0 = np.array(pos, float)
        self.v0 = np.array(vel, float)
        self.sa = np.array([s[0] for s in springs], int)
        self.sb = np.array([s[1] for s in springs], int)
        self.k = np.array([s[2] for s in springs], float)
        self.L = np.array([s[3] for s in springs], float)
        self.c = np.array([s[4] for s in springs], float)
        self.movable = self.m > 0

    # --- forces and energies -------------------------------------------------------------
    def force(self, r, v):
        """F(r, v) on every body and the dissipated power."""
        F = np.zeros_like(r)
        F[self.movable] += self.m[self.movable, None] * self.g
        d = r[self.sb] - r[self.sa]
        dv = v[self.sb] - v[self.sa]
        lin = self.L == 0.0
        Fa = np.zeros_like(d)
        P = 0.0
        if lin.any():
            Fa[lin] = self.k[lin, None] * d[lin] + self.c[lin, None] * dv[lin]
            P += np.sum(self.c[lin] * np.sum(dv[lin] ** 2, axis=1))
        el = ~lin
        if el.any():
            length = np.linalg.norm(d[el], axis=1)
            u = d[el] / np.maximum(length, 1e-300)[:, None]
            closing = np.sum(dv[el] * u, axis=1)
            Fa[el] = u * (self.k[el] * (length - self.L[el]) + self.c[el] * closing)[:, None]
            P += np.sum(self.c[el] * closing ** 2)
        np.add.at(F, self.sa, Fa)
        np.add.at(F, self.sb, -Fa)
        if self.drag:
            F -= self.drag * v
            P += self.drag * np.sum(v[self.movable] ** 2)
        return F, P

    def potential(self, r):
        d = r[self.sb] - r[self.sa]
        stretch = np.linalg.norm(d, axis=1) - self.L
        return -np.sum(self.m[self.movable] * (r[self.movable] @ self.g)) + 0.5 * np.sum(self.k * stretch ** 2)

    def energy_scale(self):
        """E*: every movable body's kinetic energy and its weight lifted across the scene, plus
        every spring stretched by its own length (the errors' scale when E0 is about 0)."""
        size = np.linalg.norm(self.r0.max(axis=0) - self.r0.min(axis=0))
        mv = self.movable
        bodies = np.sum(0.5 * self.m[mv] * np.sum(self.v0[mv] ** 2, axis=1) + self.m[mv] * np.linalg.norm(self.g) * size)
        length = np.maximum(np.linalg.norm(self.r0[self.sb] - self.r0[self.sa], axis=1), self.L)
        return bodies + np.sum(0.5 * self.k * length ** 2)

    def error_scale(self, E0):
        """|E0|, or E* when |E0| is below a millionth of it."""
        scale = self.energy_scale()
        return abs(E0) if abs(E0) >= 1e-6 * scale else scale

    def kinetic(self, v):
        return 0.5 * np.sum(self.m[:, None] * v ** 2)

    # --- the steps ------------------------------------------------------------------------
    def run(self, method, dt, steps, r=None, v=None, every=None, energy=True):
        """Integrate; returns final r, and (times, E_total+dissipated) sampled at every step."""
        r = (self.r0 if r is None else r).copy()
        v = (self.v0 if v is None else v).copy()
        w = self.w[:, None]
        F, P = self.force(r, v)
        dissipated = 0.0
        E = np.empty(steps + 1)
        E[0] = self.kinetic(v) + self.potential(r)
        if method.startswith("verlet"):
            u = v - F * w * dt / 2.0
            Fp = F.copy()
        for n in range(steps):
            if method == "euler":
                r = r + v * dt
                v = v + F * w * dt
                Fn, Pn = self.force(r, v)
            elif method == "euler-cromer":
                v = v + F * w * dt
                r = r + v * dt
                Fn, Pn = self.force(r, v)
            else:
                a = F * w
                u = u + a * dt
                r = r + u * dt
                if method == "verlet-two-point":
                    vhat = u + (a + Fp * w) * dt / 4.0
                else:  # verlet, the one-point prediction
                    vhat = u + a * dt / 2.0
                Fp = F
                Fn, Pn = self.force(r, vhat)
                v = u + Fn * w * dt / 2.0
            dissipated += (P + Pn) * dt / 2.0
            F, P = Fn, Pn
            if energy:
                E[n + 1] = self.kinetic(v) + self.potential(r) + dissipated
        return r, v, E

    # --- linear theory --------------------------------------------------------------------
    def dofs(self):
        return [(b, k) for b in range(len(self.m)) if self.movable[b] for k in range(self.D)]

    def _pack(self, x):
        return np.array([x[b, k] for b, k in self.dofs()])

    def _unpack(self, q, base):
        x = base.copy()
        for (b, k), val in zip(self.dofs(), q):
            x[b, k] = val
        return x

    def KC(self, r):
        """Analytic stiffness K = −∂F/∂r and damping C = −∂F/∂v at rest at r, on the dofs."""
        N, D = r.shape
        K = np.zeros((N * D, N * D))
        C = np.zeros((N * D, N * D))
        for a, b, k, L, c in zip(self.sa, self.sb, self.k, self.L, self.c):
            d = r[b] - r[a]
            if L == 0.0:
                Ks = k * np.eye(D)
                Cs = c * np.eye(D)
            else:
                l = np.linalg.norm(d)
                u = d / l
                uu = np.outer(u, u)
                Ks = k * uu + k * (l - L) / l * (np.eye(D) - uu)
                Cs = c * uu
            for M, S in ((K, Ks), (C, Cs)):
                ia, ib = slice(a * D, a * D + D), slice(b * D, b * D + D)
                M[ia, ia] += S
                M[ib, ib] += S
                M[ia, ib] -= S
                M[ib, ia] -= S
        sel = [b * D + k for b, k in self.dofs()]
        C = C[np.ix_(sel, sel)]
        if self.drag:
            C += self.drag * np.eye(len(sel))
        return K[np.ix_(sel, sel)], C

    def equilibrium(self, tol=1e-12):
        """Newton on F(r, 0) = 0 from the initial positions, with line search on the potential."""
        r = self.r0.copy()
        zero = np.zeros_like(r)
        for _ in range(200):
            F = self._pack(self.force(r, zero)[0])
            if np.max(np.abs(F)) < tol:
                return r
            K, _ = self.KC(r)
            step = np.linalg.lstsq(K + 1e-12 * np.trace(K) / len(K) * np.eye(len(K)), F, rcond=None)[0]
            t = 1.0
            e0 = self.potential(r)
            while t > 1e-8:
                trial = self._unpack(self._pack(r) + t * step, r)
                if self.potential(trial) <= e0 + 1e-15 * abs(e0):
                    break
                t /= 2
            r = trial
        raise RuntimeError("no equilibrium")

    def step_matrix(self, method, dt, K, C):
        """The linearised one-step map of `method` for M q'' = −K q − C q'."""
        n = len(K)
        Mi = np.diag(np.array([self.w[b] for b, _ in self.dofs()]))
        A, B = -Mi @ K, -Mi @ C  # a = A q + B v
        I, Z = np.eye(n), np.zeros((n, n))
        if method == "euler":
            # q' = q + dt v; v' = v + dt (A q + B v)
            return np.block([[I, dt * I], [dt * A, I + dt * B]])
        if method == "euler-cromer":
            # v' = v + dt (A q + B v); q' = q + dt v'
            V = np.hstack([dt * A, I + dt * B])
            Q = np.hstack([I, Z]) + dt * V
            return np.vstack([Q, V])
        # Verlet: state (q, u_{n-1/2}, a_n[, a_{n-1}])
        if method == "verlet-two-point":
            # u' = u + dt a; q' = q + dt u'; vhat = u' + (a + ap) dt/4; a' = A q' + B vhat; ap' = a
            U = np.hstack([Z, I, dt * I, Z])
            Q = np.hstack([I, Z, Z, Z]) + dt * U
            Vh = U + np.hstack([Z, Z, dt / 4 * I, dt / 4 * I])
            Anew = A @ Q + B @ Vh
            Ap = np.hstack([Z, Z, I, Z])
            return np.vstack([Q, U, Anew, Ap])
        U = np.hstack([Z, I, dt * I])
        Q = np.hstack([I, Z, Z]) + dt * U
        Vh = U + np.hstack([Z, Z, dt / 2 * I])
        return np.vstack([Q, U, A @ Q + B @ Vh])


def radius(M):
    return np.max(np.abs(np.linalg.eigvals(M)))


def largest_stable(stable, start, rel=1e-10):
    lo = hi = None
    if stable(start):
        lo = start
        while stable(2 * lo):
            lo *= 2
        hi = 2 * lo
    else:
        hi = start
        while not stable(hi / 2):
            hi /= 2
        lo = hi / 2
    while hi - lo > rel * hi:
        mid = (lo + hi) / 2
        if stable(mid):
            lo = mid
        else:
            hi = mid
    return lo
