"""The aircraft data set's ground effect as the longitudinal filter's known forcing (issue 11).

The design model has no ground effect: over the runway the filter read the cushion's lift as
an updraft (its w-gust estimate reached -1 m/s), and the flare's gust feed-forward, 4 x, was
what corrected that lift, at the price of feeding the turbulence to the elevator
(docs/autopilot.md secs. 8.1, 8.5, 8.7). Here the lift, induced-drag and pitching-moment
increments of the data set's own model (the aircraft FMU's fmus/aircraft/ground_effect.py:
JSBSim's kCLge / kCDge of the aerodynamic reference point's height over the span, the
image-vortex downwash at the tail; constants written by steepland/design/ground_effect.py)
are evaluated on the estimates: the height, the attitude, the angle of attack and airspeed
with the steady wind (not the gust, which the filter estimates), at the gross weight with
the inertia scaled with it (fmus/aircraft/dispersion.py scales them so). The lift-curve
part uses the wing-body lift CL_0 + CL_alpha alpha; the induced drag's polar position the
lift that holds the weight.

`forcing` returns None above the tables' end (h/b = 1.1, about 32 m for the B-737): the
approach is the paper's filter, bit for bit.

Why this is a second evaluation of the aircraft's formula and not one function both FMUs call
(measured in session 25). Sharing could be packaged: the FMU builder vendors every steepland
module an FMU imports into that FMU (as it does steepland/runtime/frames.py and
aircraft_data.py), so a function in steepland/runtime would reach both FMUs. No single
function gives both FMUs their present bits, though, because the two round differently in
two places:

* the table interpolation: here c_i + (c_i+1 - c_i) ((h/b - x_i) / (x_i+1 - x_i)); the
  aircraft's Aircraft.eom uses c_i + s_i (h/b - x_i) with the slope s_i worked out once. The
  two differ in 7,950 of 100,000 random h/b on the B-737 grid. With the aircraft's form here,
  `benchmarks/autopilot_step.py --baseline 1342509 --repeat 1` printed "1599 of 58671 values"
  differing (the largest 2.7e-15 of a signal's range); with this form in Aircraft.eom, the
  default landing's touchdown (tests/test_build_identity.py) moved (x_rwy 397.4254135759551
  to ...554);
* the induced-drag factor's square: here (cl + dcl) ** 2, which goes through the C library's
  pow; the aircraft multiplies cl_ge * cl_ge. These differ in 1,680 of 2,000,000 random values
  in [0, 3).

The other terms are already the same bits in both: the reference point's height
h_cg + sin(theta) x_ref - cos(phi) cos(theta) z_ref equals the aircraft's
-(z + l13 x_ref + l33 z_ref) when h_cg = -z (IEEE rounding is symmetric in sign; 0 of 100,000
random attitudes differ), and the same holds for the tail's dz and the image ratio. Where the
inputs differ (the estimates, the lift that holds the weight as the polar's position), that is
the model's choice, not rounding. Also, the aircraft evaluates its copy inline in Aircraft.eom
at every RK4 stage near the ground, where fmus/aircraft/ground_effect.py says a call would cost
about a fifth of the evaluation's time. So a shared function would change one FMU's outputs,
and the two copies stay.
"""

from __future__ import annotations

import math
from bisect import bisect_right


class GroundEffectModel:
    def __init__(self, c: dict, gross_weight: float, U0: float, g: float):
        s = float(c["scale"])
        self.xs = tuple(map(float, c["h_over_b"]))
        self.cl = tuple(s * float(v) for v in c["kcl_minus_1"])
        self.cd = tuple(s * float(v) for v in c["kcd_minus_1"])
        self.scale = s
        self.b = float(c["b"])
        self.h_max = self.xs[-1] * self.b
        self.half_rho_s = 0.5 * float(c["rho"]) * float(c["S"])
        self.cbar = float(c["cbar"])
        self.m = float(gross_weight)
        self.Iyy = float(c["Iyy"]) * self.m / float(c["mass"])
        self.CL_0, self.CL_alpha = float(c["CL_0"]), float(c["CL_alpha"])
        self.CD_k, self.CL_mindrag = float(c["CD_k"]), float(c["CL_mindrag"])
        self.neg_cm_tail = -float(c["Cm_ds"])
        self.x_ref, self.z_ref = float(c["x_aero_ref"]), float(c["z_aero_ref"])
        self.dx_tail, self.dz_tail = float(c["dx_tail"]), float(c["dz_tail"])
        self.deps_dalpha = float(c["deps_dalpha"])
        self.bv2 = float(c["vortex_span"]) ** 2
        self.U0, self.g = float(U0), float(g)
        # the CG height at and above which `increments` is None for every attitude: the
        # reference point is h_cg + sin(theta) x_ref - cos(phi) cos(theta) z_ref, which can be
        # no lower than h_cg - |x_ref| - |z_ref| (the 1 m covers the sums' rounding); the
        # autopilot tests the state against it before any call (Autopilot._ground_effect)
        self.h_cg_above = self.h_max + abs(self.x_ref) + abs(self.z_ref) + 1.0
        self.v_max = 2.0 * self.U0         # m/s, and below: the model's domain
        self.alpha_max = 0.5               # rad

    def increments(self, h_cg: float, phi: float, theta: float, alpha: float, V: float):
        """(drag, lift, pitching moment) increments (N, N, N m) at the CG height h_cg above
        the runway, bank phi, pitch theta, aerodynamic angle of attack alpha (total, rad) and
        airspeed V; None above the tables' end."""
        if not (0.0 < V < self.v_max and abs(alpha) < self.alpha_max and abs(theta) < 1.0 and abs(phi) < 1.0):
            # outside the tables' domain (attached flow at landing speeds), or a diverged
            # estimate (a held gyro fault): no increment, so that the model does not feed the
            # divergence (its forcing grows with V^2)
            return None
        st, ct, cf = math.sin(theta), math.cos(theta), math.cos(phi)
        h_ref = h_cg + st * self.x_ref - cf * ct * self.z_ref
        if not h_ref < self.h_max:         # (also a diverged, NaN estimate)
            return None
        xs = self.xs
        hb = h_ref / self.b
        if hb >= xs[-1]:                   # h_ref an ulp under h_max can round onto the end
            return None
        if hb <= xs[0]:
            kcl1, kcd1 = self.cl[0], self.cd[0]
        else:
            i = bisect_right(xs, hb) - 1
            f = (hb - xs[i]) / (xs[i + 1] - xs[i])
            kcl1 = self.cl[i] + (self.cl[i + 1] - self.cl[i]) * f
            kcd1 = self.cd[i] + (self.cd[i + 1] - self.cd[i]) * f
        kcd1 = max(kcd1, -1.0)
        dz = st * self.dx_tail - cf * ct * self.dz_tail
        top = (2.0 * h_ref if h_ref > 0.0 else 0.0) + dz
        top_max = 2.0 * self.h_max + dz
        bv2 = self.bv2
        img = (bv2 + 4.0 * dz * dz) * (1.0 / (bv2 + 4.0 * top * top) - 1.0 / (bv2 + 4.0 * top_max * top_max))
        img = self.scale * img if img > 0.0 else 0.0
        qs = self.half_rho_s * V * V
        cl_wb = self.CL_0 + self.CL_alpha * alpha
        dcl = kcl1 * cl_wb
        cl = self.m * self.g / qs if qs > 0.0 else cl_wb
        cl_md = cl - self.CL_mindrag
        dcd = self.CD_k * dcl * (2.0 * cl_md + dcl) + kcd1 * self.CD_k * (cl + dcl) ** 2
        d_eps = self.deps_dalpha * alpha * ((1.0 + kcl1) * (1.0 - img) - 1.0)
        sa, ca = math.sin(alpha), math.cos(alpha)
        dcm = self.neg_cm_tail * d_eps + (self.z_ref * (dcl * sa - dcd * ca) + self.x_ref * (dcl * ca + dcd * sa)) / self.cbar
        return qs * dcd, qs * dcl, qs * self.cbar * dcm

    def forcing(self, h_cg: float, phi: float, theta: float, alpha: float, V: float, kappa: float,
                q_per_alphadot: float):
        """(u', alpha, q rows' forcing in 1/s and 1/s^2, and the fx, fz specific-force
        increments / U0 in 1/s) of the increments, or None above the tables' end: the
        specific forces along the stability axes' x and z (drag back, lift up), the alpha
        row's with the model's alpha-dot scale kappa, the q row's the moment over the
        inertia plus the alpha-dot coupling of the model's q row."""
        inc = self.increments(h_cg, phi, theta, alpha, V)
        if inc is None:
            return None
        dD, dL, dM = inc
        fx = -dD / (self.m * self.U0)
        fz = -dL / (self.m * self.U0)
        f_al = kappa * fz
        return fx, f_al, dM / self.Iyy + q_per_alphadot * f_al, fx, fz
