"""Linear stability limits of every lesson from the analytic K and C (numpy), free directions left out."""
import sys
import numpy as np
from ruchpy import Scene, radius, largest_stable

def analyse(path):
    s = Scene(path)
    if len(s.sa) == 0:
        return None
    req = s.equilibrium()
    K, C = s.KC(req)
    n = len(K)
    # free directions: null(K) ∩ null(C)
    U, sv, Vt = np.linalg.svd(K)
    nk = Vt[sv <= 1e-9 * sv[0]].T
    if nk.shape[1]:
        cn = C @ nk
        u2, s2, v2 = np.linalg.svd(cn)
        s2 = np.concatenate([s2, np.zeros(v2.shape[0] - len(s2))])
        free = nk @ v2[s2 <= 1e-9 * max(np.abs(C).max(), 1e-300)].T
    else:
        free = nk
    f = free.shape[1]
    def deflate(J):
        if f == 0:
            return J
        S = np.zeros((J.shape[0], 2 * f))
        S[:n, :f] = free
        S[n:2 * n, f:] = free
        return J - (J @ S) @ S.T
    out = {"free": f}
    for method in ["euler-cromer", "verlet", "verlet-two-point"]:
        out[method] = largest_stable(lambda dt: radius(deflate(s.step_matrix(method, dt, K, C))) <= 1 + 1e-9, s.dt)
    Mi = np.diag([s.w[b] for b, _ in s.dofs()])
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ C]])
    mu = np.linalg.eigvals(deflate(A))
    mu = mu[np.abs(mu) > 1e-9 * np.abs(mu).max()]
    zeta = -mu.real / np.abs(mu)
    if np.any(zeta <= 1e-9):
        out["euler"] = 0.0
    else:
        out["euler"] = np.min(-2 * mu.real / np.abs(mu) ** 2)
    i = np.argmin(zeta)
    out["least damped"] = (zeta[i], abs(mu[i]))
    w2 = np.linalg.eigvalsh(np.sqrt(Mi) @ (K + K.T) / 2 @ np.sqrt(Mi))
    out["omega_max"] = np.sqrt(w2[-1])
    return out

for path in sys.argv[1:]:
    r = analyse(path)
    name = path.split("/")[-1][:-5]
    if r is None:
        print(f"{name}: no springs, no equilibrium")
        continue
    print(f"{name}: free {r['free']}, euler {r['euler']:.7g} s, euler-cromer {r['euler-cromer']:.9g} s, "
          f"verlet (one-point) {r['verlet']:.9g} s, two-point {r['verlet-two-point']:.9g} s, "
          f"omega_max {r['omega_max']:.6g}, least damped zeta {r['least damped'][0]:.3g} at {r['least damped'][1]:.4g} rad/s")
