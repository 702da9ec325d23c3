"""Dryden turbulence with rotational gusts (paper section II.C, MIL-F-8785C form).

Exactly discretised state-space shaping filters driven by seeded Gaussian white
noise; numpy only, so the FMU and in-process tools and tests use the same code.

Conventions (docs/wind.md has the derivations):

* gust velocities ``u, v, w`` are velocities of the air along the aircraft's body
  axes (x forward, y right, z down), in m/s;
* rotational gusts follow the kinematics of a frozen field (Etkin):
  ``p_g = dw_g/dy``, ``q_g = -dw_g/dx``, ``r_g = dv_g/dx``; the aircraft's rates
  relative to the air are its body rates minus these. With Taylor's hypothesis
  (d/dx = (1/V) d/dt) and the span/tail averaging of MIL-F-8785C:
  ``r_g = +(s/V) / (1 + 3b s/(pi V)) v_g`` and ``q_g = -(s/V) / (1 + 4b s/(pi V)) w_g``;
* the white noise has unit intensity, E[n(t) n(t')] = delta(t - t'); a one-sided
  spectrum Phi(omega) (integral over 0..inf equal to the variance) then needs a
  filter with |H(j omega)|^2 = pi Phi(omega). The paper's white noise has a
  one-sided PSD of 1 (intensity pi), so its B_W, B_wl are ours divided by sqrt(pi).

Each step x[k+1] = Phi x[k] + S n[k] with Phi = expm(A dt), S S^T = Qd =
int_0^dt e^{As} B B^T e^{A^T s} ds (Van Loan): the samples have exactly the
statistics of the continuous process at any step size.
"""

from __future__ import annotations

import math

import numpy as np

FT = 0.3048                      # m per ft
KT = 1852.0 / 3600.0             # m/s per knot

NONE, PAPER_AVERAGE, PAPER_HIGH, MIL_LIGHT, MIL_MODERATE, MIL_SEVERE, EXPLICIT = range(7)
LEVEL_NAMES = {
    NONE: "none",
    PAPER_AVERAGE: "paper average (sigma_u = sigma_v = 2 ft/s, sigma_w = 1 ft/s)",
    PAPER_HIGH: "paper high (twice the average sigmas)",
    MIL_LIGHT: "MIL-F-8785C low altitude, light (W20 = 15 kt)",
    MIL_MODERATE: "MIL-F-8785C low altitude, moderate (W20 = 30 kt)",
    MIL_SEVERE: "MIL-F-8785C low altitude, severe (W20 = 45 kt)",
    EXPLICIT: "explicit sigma_u/v/w and L_u/v/w parameters",
}
#: the paper's "average" level: .61 m/s (2 ft/s) along x and y body axes, .30 m/s (1 ft/s) vertical
PAPER_SIGMA = (2.0 * FT, 2.0 * FT, 1.0 * FT)
MIL_W20 = {MIL_LIGHT: 15.0 * KT, MIL_MODERATE: 30.0 * KT, MIL_SEVERE: 45.0 * KT}

H_MIN = 10.0 * FT      # MIL-F-8785C low-altitude model holds from 10 ft; held below
H_LOW = 1000.0 * FT    # top of the low-altitude formulas
H_HIGH = 2000.0 * FT   # medium/high-altitude scale length from here up
L_HIGH = 1750.0 * FT   # Dryden medium/high-altitude scale length
V_MIN = 5.0            # m/s: filters are designed at max(V, V_MIN) (frozen field needs V > 0)

#: design grids (see DrydenTurbulence): geometric steps in V and h
V_GRID_RATIO = 1.005
H_GRID_RATIO = 1.02

_LN_V = math.log(V_GRID_RATIO)
_LN_H = math.log(H_GRID_RATIO)


# ---- turbulence parameters -------------------------------------------------------

def mil_scale_lengths(h: float) -> tuple[float, float, float]:
    """MIL-F-8785C Dryden scale lengths (L_u, L_v, L_w) in m at height h (m).

    Below 1000 ft: L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2 (h in ft),
    h held at 10 ft below 10 ft; above 2000 ft all 1750 ft; linear in between.
    """
    hf = min(max(h, H_MIN), H_HIGH) / FT
    if hf <= 1000.0:
        luv = hf / (0.177 + 0.000823 * hf) ** 1.2
        return luv * FT, luv * FT, hf * FT
    f = (hf - 1000.0) / 1000.0        # 1000 ft: all three are 1000 ft
    L = (1000.0 + f * 750.0) * FT
    return L, L, L


def mil_sigmas(w20: float, h: float) -> tuple[float, float, float]:
    """MIL-F-8785C low-altitude intensities (sigma_u, sigma_v, sigma_w), m/s.

    sigma_w = 0.1 W20, sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4 (h in ft,
    held within 10..1000 ft; above 1000 ft the 1000-ft values, which are isotropic).
    """
    hf = min(max(h, H_MIN), H_LOW) / FT
    sw = 0.1 * w20
    suv = sw / (0.177 + 0.000823 * hf) ** 0.4
    return suv, suv, sw


def turbulence_parameters(level: int, h: float, sigma=(0.0, 0.0, 0.0), scale=(1.0, 1.0, 1.0)):
    """(sigma_u, sigma_v, sigma_w, L_u, L_v, L_w) for a level at height h (m).

    sigma/scale are the explicit values (level EXPLICIT only). The paper's levels
    use its sigmas with the MIL-F-8785C low-altitude scale lengths at h.
    """
    if level == EXPLICIT:
        return (float(sigma[0]), float(sigma[1]), float(sigma[2]),
                float(scale[0]), float(scale[1]), float(scale[2]))
    Lu, Lv, Lw = mil_scale_lengths(h)
    if level == NONE:
        return 0.0, 0.0, 0.0, Lu, Lv, Lw
    if level in (PAPER_AVERAGE, PAPER_HIGH):
        k = 1.0 if level == PAPER_AVERAGE else 2.0
        return k * PAPER_SIGMA[0], k * PAPER_SIGMA[1], k * PAPER_SIGMA[2], Lu, Lv, Lw
    if level in MIL_W20:
        su, sv, sw = mil_sigmas(MIL_W20[level], h)
        return su, sv, sw, Lu, Lv, Lw
    raise ValueError(f"turbulence level {level!r} is not one of {sorted(LEVEL_NAMES)}")


def height_dependent(level: int) -> bool:
    return level != EXPLICIT and level != NONE


# ---- the Dryden spectra (one-sided, per rad/s: integral over 0..inf = variance) ----

def psd_u(omega, sigma_u, L_u, V):
    """Phi_u(omega) = Phi_u(Omega)/V, Phi_u(Omega) = sigma^2 (2L/pi) / (1 + (L Omega)^2)."""
    x = L_u * np.asarray(omega) / V
    return sigma_u ** 2 * 2.0 * L_u / (math.pi * V) / (1.0 + x * x)


def psd_v(omega, sigma_v, L_v, V):
    """Phi_v(Omega) = sigma^2 (L/pi) (1 + 3 (L Omega)^2) / (1 + (L Omega)^2)^2, over V (eq 39 x V^2)."""
    x2 = (L_v * np.asarray(omega) / V) ** 2
    return sigma_v ** 2 * L_v / (math.pi * V) * (1.0 + 3.0 * x2) / (1.0 + x2) ** 2


psd_w = psd_v  # same form with sigma_w, L_w (eq 59 x V^2)


def psd_p(omega, sigma_w, L_w, b, V):
    """eq 40 over V: (sigma_w^2 / L_w) 0.8 (pi L_w / 4b)^(1/3) / (1 + (4b Omega / pi)^2)."""
    x = 4.0 * b * np.asarray(omega) / (math.pi * V)
    return sigma_w ** 2 / L_w * 0.8 * (math.pi * L_w / (4.0 * b)) ** (1.0 / 3.0) / V / (1.0 + x * x)


def psd_q(omega, sigma_w, L_w, b, V):
    """eq 60: Omega^2 / (1 + (4b Omega / pi)^2) Phi_w."""
    om = np.asarray(omega)
    x = 4.0 * b * om / (math.pi * V)
    return (om / V) ** 2 / (1.0 + x * x) * psd_w(om, sigma_w, L_w, V)


def psd_r(omega, sigma_v, L_v, b, V):
    """eq 41: Omega^2 / (1 + (3b Omega / pi)^2) Phi_v."""
    om = np.asarray(omega)
    x = 3.0 * b * om / (math.pi * V)
    return (om / V) ** 2 / (1.0 + x * x) * psd_v(om, sigma_v, L_v, V)


def h_rv(omega, b, V):
    """Transfer from the side gust to the yaw-rate gust, r_g / v_g at j omega."""
    s = 1j * np.asarray(omega)
    return (s / V) / (1.0 + 3.0 * b * s / (math.pi * V))


def h_qw(omega, b, V):
    """Transfer from the vertical gust to the pitch-rate gust, q_g / w_g at j omega."""
    s = 1j * np.asarray(omega)
    return -(s / V) / (1.0 + 4.0 * b * s / (math.pi * V))


# ---- continuous state-space shaping filters -----------------------------------------

def continuous_blocks(params, b: float, V: float):
    """The four independent blocks as (A, B) numpy arrays, unit-intensity noise.

    u: [u_g]; v: [v_g, v2, r_g]; w: [w_g, w2, q_g]; p: [p_g].
    The second-order v and w filters are the paper's realisation (Appendix A_W, B_W):
    x1' = x2 + b1 n, x2' = -a^2 x1 - 2a x2 + (b0 - 2a b1) n, gust = x1, a = V/L,
    b1 = sigma sqrt(3a), b0 = sigma a^1.5, i.e. H = sigma sqrt(a) (sqrt3 s + a) / (s + a)^2.
    """
    su, sv, sw, Lu, Lv, Lw = params
    au = V / Lu
    Au = np.array([[-au]])
    Bu = np.array([[su * math.sqrt(2.0 * au)]])

    def second_order(sig, L, k, sign):
        a = V / L
        b1 = sig * math.sqrt(3.0 * a)
        b2 = sig * a ** 1.5 * (1.0 - 2.0 * math.sqrt(3.0))
        A = np.array([[0.0, 1.0, 0.0],
                      [-a * a, -2.0 * a, 0.0],
                      [0.0, sign * k / V, -k]])
        B = np.array([[b1], [b2], [sign * k / V * b1]])
        return A, B

    kr = math.pi * V / (3.0 * b)
    kq = math.pi * V / (4.0 * b)
    Av, Bv = second_order(sv, Lv, kr, +1.0)   # r_g' = -kr r_g + (kr/V) v_g'
    Aw, Bw = second_order(sw, Lw, kq, -1.0)   # q_g' = -kq q_g - (kq/V) w_g'
    Ap = np.array([[-kq]])
    gain = sw * math.sqrt(0.8 * math.pi * (math.pi * Lw / (4.0 * b)) ** (1.0 / 3.0) / (Lw * V))
    Bp = np.array([[kq * gain]])
    return {"u": (Au, Bu), "v": (Av, Bv), "w": (Aw, Bw), "p": (Ap, Bp)}


def stationary_covariance(A, B):
    """P with A P + P A^T + B B^T = 0 (A stable), by a Kronecker solve."""
    n = A.shape[0]
    eye = np.eye(n)
    K = np.kron(eye, A) + np.kron(A, eye)
    Q = B @ B.T
    P = np.linalg.solve(K, -Q.reshape(-1)).reshape(n, n)
    return 0.5 * (P + P.T)


# ---- exact discretisation (numpy only) -----------------------------------------------

_PADE6 = (1.0, 1.0 / 2.0, 5.0 / 44.0, 1.0 / 66.0, 1.0 / 792.0, 1.0 / 15840.0, 1.0 / 665280.0)


def expm(M) -> np.ndarray:
    """Matrix exponential of one matrix or a stack (..., n, n): diagonal [6/6] Pade
    approximant with scaling and squaring.

    The argument is scaled by 2^-s so that every 1-norm is at most 0.5, where the
    approximant's truncation error is below 1e-16 relative.
    """
    M = np.asarray(M, dtype=float)
    n = M.shape[-1]
    norm = float(np.abs(M).sum(axis=-2).max()) if M.size else 0.0
    s = 0
    if norm > 0.5:
        s = int(math.ceil(math.log2(norm / 0.5)))
    X = M / (2.0 ** s)
    eye = np.eye(n)
    X2 = X @ X
    X4 = X2 @ X2
    X6 = X4 @ X2
    c = _PADE6
    even = c[0] * eye + c[2] * X2 + c[4] * X4 + c[6] * X6
    odd = X @ (c[1] * eye + c[3] * X2 + c[5] * X4)
    R = np.linalg.solve(even - odd, even + odd)
    for _ in range(s):
        R = R @ R
    return R


def van_loan(A, B, dt: float):
    """(Phi, Qd) of x' = A x + B n, n unit-intensity white noise, over dt; A and B
    may be stacks (k, n, n) and (k, n, m) of systems of the same size."""
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    n = A.shape[-1]
    M = np.zeros(A.shape[:-2] + (2 * n, 2 * n))
    M[..., :n, :n] = -A
    M[..., :n, n:] = B @ np.swapaxes(B, -1, -2)
    M[..., n:, n:] = np.swapaxes(A, -1, -2)
    E = expm(M * dt)
    Phi = np.swapaxes(E[..., n:, n:], -1, -2)
    Qd = Phi @ E[..., :n, n:]
    return Phi, 0.5 * (Qd + np.swapaxes(Qd, -1, -2))


def noise_factor(Q) -> np.ndarray:
    """Lower-triangular S with S S^T = Q (Cholesky; eigen + QR if Q is singular)."""
    Q = 0.5 * (np.asarray(Q, dtype=float) + np.asarray(Q, dtype=float).T)
    if not Q.any():
        return np.zeros_like(Q)
    try:
        return np.linalg.cholesky(Q)
    except np.linalg.LinAlgError:
        lam, U = np.linalg.eigh(Q)
        F = U * np.sqrt(np.clip(lam, 0.0, None))
        R = np.linalg.qr(F.T, mode="r")
        return R.T


def discretise(params, b: float, V: float, dt: float, covariance: bool = True):
    """Discrete blocks {name: (Phi, S, P)} for the given parameters: P is the
    stationary covariance (continuous = discrete, the discretisation being exact),
    None unless asked for. The two third-order blocks share one Van Loan call."""
    cont = continuous_blocks(params, b, V)
    out = {}
    for name in ("u", "p"):
        A, B = cont[name]
        a = -A[0, 0]
        phi = math.exp(-a * dt)
        q = B[0, 0] ** 2 * -math.expm1(-2.0 * a * dt) / (2.0 * a)
        p = np.array([[B[0, 0] ** 2 / (2.0 * a)]]) if covariance else None
        out[name] = (np.array([[phi]]), np.array([[math.sqrt(q)]]), p)
    (Av, Bv), (Aw, Bw) = cont["v"], cont["w"]
    Phis, Qds = van_loan(np.stack([Av, Aw]), np.stack([Bv, Bw]), dt)
    for k, (name, A, B) in enumerate((("v", Av, Bv), ("w", Aw, Bw))):
        out[name] = (Phis[k], noise_factor(Qds[k]), stationary_covariance(A, B) if covariance else None)
    return {name: out[name] for name in ("u", "v", "w", "p")}


def _flat_design(blocks):
    """The discretisation as a tuple of Python floats for the scalar hot path."""
    (phu, su, _), (phv, sv, _), (phw, sw, _), (php, sp, _) = (
        blocks["u"], blocks["v"], blocks["w"], blocks["p"])

    def m3(Phi, S):
        return tuple(float(x) for x in Phi.reshape(-1)) + (
            float(S[0, 0]), float(S[1, 0]), float(S[1, 1]),
            float(S[2, 0]), float(S[2, 1]), float(S[2, 2]))
    return ((float(phu[0, 0]), float(su[0, 0])) + m3(phv, sv) + m3(phw, sw)
            + (float(php[0, 0]), float(sp[0, 0])))


_CACHE: dict = {}
_CACHE_MAX = 8192     # designs of about 1 kB each


class DrydenTurbulence:
    """Dryden turbulence: u, v, w, p, q, r gusts along body axes.

    ``dt`` is the fixed step. The filters are designed on a geometric grid: V
    (held at V_MIN or above) in steps of 0.5 % and, for the height-dependent
    levels, h (held within 10..2000 ft) in steps of 2 %; each step uses the grid
    point nearest to the current (V, h), i.e. within 0.25 % of V and 1 % of h.
    A design is recomputed only when the grid cell changes and is cached per
    process, so thousands of landings reuse it; the output depends only on the
    seed and the input history, never on what was cached before.

    Random numbers: four PCG64 streams (u, v, w, p axes) spawned from
    SeedSequence(seed), read in blocks of ``chunk`` steps. The initial state is
    drawn from the stationary distribution at the first (V, h), so the record has
    its full statistics from t = 0.
    """

    STATE_NAMES = ("u1", "v1", "v2", "v3", "w1", "w2", "w3", "p1")

    def __init__(self, dt: float, level: int = PAPER_AVERAGE, wingspan: float = 28.35, seed: int = 1,
                 sigma=(0.0, 0.0, 0.0), scale=(533.4, 533.4, 533.4), chunk: int = 1024):
        if level not in LEVEL_NAMES:
            raise ValueError(f"turbulence level {level!r} is not one of {sorted(LEVEL_NAMES)}")
        self.dt = float(dt)
        self.level = int(level)
        self.wingspan = float(wingspan)
        self.seed = int(seed)
        self.sigma = tuple(float(s) for s in sigma)
        self.scale = tuple(float(s) for s in scale)
        self.chunk = int(chunk)
        self.active = self.level != NONE
        self._hdep = height_dependent(self.level)
        gens = [np.random.Generator(np.random.PCG64(s)) for s in np.random.SeedSequence(self.seed).spawn(4)]
        self._gu, self._gv, self._gw, self._gp = gens
        self._i = self.chunk
        self._nu = self._nv = self._nw = self._np = None
        # state, in the order of STATE_NAMES
        self.x = [0.0] * 8
        self.u = self.v = self.w = self.p = self.q = self.r = 0.0
        self._cell = None
        self._last_vh = None
        self._d = None
        self.params = turbulence_parameters(self.level, 0.0, self.sigma, self.scale)
        self.V_design = 0.0
        self.h_design = 0.0
        self.redesigns = 0
        self.started = False

    # ---- design ---------------------------------------------------------------

    def _grid(self, V: float, h: float):
        # every step (the airspeed changes every step): the clamps are max(V, V_MIN) and
        # min(max(h, H_MIN), H_HIGH) written out, which decide as the builtins do, NaN included
        iv = round(math.log((V_MIN if V < V_MIN else V) / V_MIN) / _LN_V)
        if self._hdep:
            h = H_MIN if h < H_MIN else h
            ih = round(math.log((H_HIGH if h > H_HIGH else h) / H_MIN) / _LN_H)
        else:
            ih = 0
        return iv, ih

    def design_point(self, V: float, h: float) -> tuple[float, float]:
        """The grid (V, h) the filters are designed at for the actual (V, h)."""
        iv, ih = self._grid(V, h)
        hq = min(H_MIN * H_GRID_RATIO ** ih, H_HIGH) if self._hdep else h
        return V_MIN * V_GRID_RATIO ** iv, hq

    def design(self, V: float, h: float):
        """Set the filters for (V, h); cheap when the grid cell is unchanged."""
        if not (0.0 <= V < math.inf and 0.0 <= h < math.inf):
            raise ValueError(f"airspeed {V!r} m/s and height {h!r} m must be finite and >= 0")
        self._last_vh = (V, h)
        cell = self._grid(V, h)
        if cell == self._cell:
            return
        self._cell = cell
        Vq, hq = self.design_point(V, h)
        params = turbulence_parameters(self.level, hq, self.sigma, self.scale)
        key = (self.dt, self.wingspan, Vq) + params
        d = _CACHE.get(key)
        if d is None:
            d = _flat_design(discretise(params, self.wingspan, Vq, self.dt, covariance=False))
            if len(_CACHE) >= _CACHE_MAX:
                _CACHE.clear()
            _CACHE[key] = d
        self._d = d
        self.params = params
        self.V_design, self.h_design = Vq, hq
        self.redesigns += 1

    def blocks(self):
        """The current design as {block: (Phi, S, P)} (for tests and tools)."""
        return discretise(self.params, self.wingspan, self.V_design, self.dt)

    # ---- simulation -----------------------------------------------------------

    def start(self, V: float, h: float) -> None:
        """Design for (V, h) and draw the initial state from the stationary distribution."""
        self.design(V, h)
        self.started = True
        if not self.active:
            return
        blocks = self.blocks()
        x = []
        for name, gen in (("u", self._gu), ("v", self._gv), ("w", self._gw), ("p", self._gp)):
            P = blocks[name][2]
            x.extend((noise_factor(P) @ gen.standard_normal(P.shape[0])).tolist())
        self.x = [float(v) for v in x]
        self._outputs()

    def _refill(self) -> None:
        n = self.chunk
        self._nu = self._gu.standard_normal(n).tolist()
        self._nv = self._gv.standard_normal(3 * n).tolist()
        self._nw = self._gw.standard_normal(3 * n).tolist()
        self._np = self._gp.standard_normal(n).tolist()
        self._i = 0

    def _outputs(self) -> None:
        x = self.x
        self.u, self.v, self.r, self.w, self.q, self.p = x[0], x[1], x[3], x[4], x[6], x[7]

    def step(self, V: float, h: float) -> None:
        """Advance one step dt with the filters designed for (V, h) (held over the step)."""
        if not self.started:
            self.start(V, h)
        if not self.active:
            return
        if (V, h) != self._last_vh:
            self.design(V, h)
        i = self._i
        if i >= self.chunk:
            self._refill()
            i = 0
        self._i = i + 1
        j = 3 * i
        (fu, gu, a00, a01, a02, a10, a11, a12, a20, a21, a22, s00, s10, s11, s20, s21, s22,
         b00, b01, b02, b10, b11, b12, b20, b21, b22, t00, t10, t11, t20, t21, t22, fp, gp) = self._d
        xu, v1, v2, v3, w1, w2, w3, xp = self.x
        nv = self._nv
        m0, m1, m2 = nv[j], nv[j + 1], nv[j + 2]
        nw = self._nw
        k0, k1, k2 = nw[j], nw[j + 1], nw[j + 2]
        xu = fu * xu + gu * self._nu[i]
        v1, v2, v3 = (a00 * v1 + a01 * v2 + a02 * v3 + s00 * m0,
                      a10 * v1 + a11 * v2 + a12 * v3 + s10 * m0 + s11 * m1,
                      a20 * v1 + a21 * v2 + a22 * v3 + s20 * m0 + s21 * m1 + s22 * m2)
        w1, w2, w3 = (b00 * w1 + b01 * w2 + b02 * w3 + t00 * k0,
                      b10 * w1 + b11 * w2 + b12 * w3 + t10 * k0 + t11 * k1,
                      b20 * w1 + b21 * w2 + b22 * w3 + t20 * k0 + t21 * k1 + t22 * k2)
        xp = fp * xp + gp * self._np[i]
        self.x = [xu, v1, v2, v3, w1, w2, w3, xp]
        self.u, self.v, self.r, self.w, self.q, self.p = xu, v1, v3, w1, w3, xp

    def run(self, n: int, V: float, h: float) -> np.ndarray:
        """n steps at constant (V, h); returns an (n, 6) array of u, v, w, p, q, r
        after each step (the state at t = dt, 2 dt, ...)."""
        out = []
        record = out.append
        step = self.step
        for _ in range(n):
            step(V, h)
            record((self.u, self.v, self.w, self.p, self.q, self.r))
        return np.array(out).reshape(n, 6)
