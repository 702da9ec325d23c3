"""Nonlinear kinematic terms of the autopilot's models, evaluated on the estimates.

The filters and the law use the paper's linear models with the nonlinear remainder
held over a sample as a known forcing eta (eqs 13-14, 30-33, 56, 93). This module
computes that remainder exactly:

* position rows (the paper's eta_y, eta_x, eta_z of eqs 14, 32, 33): the exact runway-
  frame velocity U0 L_EB L_BS (1 + u', beta, alpha) minus the model's linear rows;
* steady-wind projection (the paper's xi of eqs 52-56): the steady air velocity
  (w_x, w_y) resolved in stability axes at the estimated attitude, minus the model's
  linear C_w (trim attitude); it enters through D: eta += D xi;
* dynamic rows (an extension, "a more general case can be treated similarly", eq 93):
  the exact Euler kinematics (phi-dot, psi-dot, theta-dot), the gravity components in
  stability axes and the second-order kinematic terms (omega x V) of the force
  equations, minus their linear parts. In a 25 deg bank the linear theta-dot = q is 0.03
  rad/s wrong and the lift needed is 10 % off: the filters and the law need these.

Standard library only (scalar math): called every 0.1 s with a few dozen operations.
"""

from __future__ import annotations

import math

from steepland.runtime.frames import euler_to_dcm


class Kinematics:
    """Constants from the gains file; eta(...) is the hot path."""

    def __init__(self, g: dict, force_offset: tuple = (0.0, 0.0, 0.0)):
        """force_offset (1/s): taken off the u', alpha and q rows' eta, the design model's forces at
        the gross weight's own trim (Autopilot.force_offset, docs/autopilot.md 8.6)."""
        d = g["design"]
        self.U0, self.g = d["U0"], d["g"]
        self.a0, self.th0, self.g0 = d["alpha0"], d["theta0"], d["gamma0"]
        self.ca, self.sa = math.cos(self.a0), math.sin(self.a0)
        self.kappa = d["kappa_alpha"]
        self.q_ad = d["q_per_alphadot"]
        la = g["lateral"]["law"]
        A = [list(map(float, row)) for row in la["A"]]
        self.A_phi_p, self.A_phi_r = A[0][3], A[0][4]
        self.A_psi_p, self.A_psi_r = A[1][3], A[1][4]
        self.A_beta_phi = A[2][0]
        self.A_y = A[5]
        D = [list(map(float, row)) for row in la["D"]]
        self.D_lat0 = [row[0] for row in D]
        Cw = la["Cw"]
        self.Cw_beta_wy = float(Cw[0][4])
        A9 = [list(map(float, row)) for row in g["longitudinal"]["A9"]]
        self.A_u_th = A9[1][0]
        self.A_al_th = A9[2][0]
        self.A_x = A9[4]
        self.A_z = A9[5]
        D9 = [list(map(float, row)) for row in g["longitudinal"]["D9"]]
        self.D_lon0 = [row[0] for row in D9]
        self.D_lon1 = [row[1] for row in D9]
        Cw9 = g["longitudinal"]["Cw9"]
        self.Cw_u_wx, self.Cw_al_wx = float(Cw9[0][4]), float(Cw9[1][4])
        self.tan_g0 = math.tan(self.g0)
        self.gear = tuple(g["aircraft"]["gear"])
        self.force_offset = tuple(map(float, force_offset))
        # eta_and_velocity's constants in one tuple of floats (one attribute read a call, not
        # 25, and no list indexing or slicing in the call: the same values it read before), the
        # trim gravity terms g sin(g0), g cos(g0) as the floats it computed every call, and -g, -sa
        # (the unary minus of `-g * st` is (-g) * st: the same float made once)
        self._eta_constants = (
            self.U0, self.g, self.ca, self.sa, self.th0, self.kappa, self.q_ad, self.A_phi_p, self.A_phi_r,
            self.A_psi_p, self.A_psi_r, self.A_beta_phi, self.A_u_th, self.A_al_th,
            self.g * math.sin(self.g0), self.g * math.cos(self.g0), *self.A_y[:3], *self.A_x[:3], *self.A_z[:3],
            self.Cw_beta_wy, self.Cw_u_wx, self.Cw_al_wx, *self.D_lat0[2:5], *self.D_lon0[1:4], *self.D_lon1[1:4],
            *self.force_offset, -self.g, -self.sa)
        self._check_structural_zeros()

    def _check_structural_zeros(self) -> None:
        """eta_and_velocity leaves out the products with coefficients the models' structure
        makes exactly 0 (a third of its arithmetic): the position rows y', x', z' are the
        kinematics of eqs 14, 32-33 (attitude, speed, sideslip and angle of attack only), and
        the steady wind's D xi enters no Euler-angle, position or actuator row. Dropped, a 0
        product changes no sum of finite values (s + 0 = s; the sums here start at +0.0 and are
        never -0.0) except for the sign of an exact 0, and a non-finite state makes the
        prediction non-finite anyway. A gains file with other structure is refused here, not
        flown with a wrong eta."""
        zero = {"A_y[3:]": self.A_y[3:], "A_x[3:]": self.A_x[3:], "A_z[3:]": self.A_z[3:],
                "D_lat[0, 1, 5, 6][0]": [self.D_lat0[i] for i in (0, 1, 5, 6)],
                "D9[0, 4:][0]": [self.D_lon0[0], *self.D_lon0[4:]],
                "D9[0, 4:][1]": [self.D_lon1[0], *self.D_lon1[4:]]}
        for name, vals in zero.items():
            if any(v != 0.0 for v in vals):
                raise ValueError(f"autopilot gains: {name} = {list(vals)}: the kinematics' eta assumes "
                                 f"these model coefficients are 0 (a kinematic row without that term)")

    # ---- frames ----------------------------------------------------------------------

    #: rows of L_BE (runway frame -> body axes), 3-2-1 Euler angles
    dcm = staticmethod(euler_to_dcm)

    def velocity(self, phi, theta, psi, u, beta, alpha):
        """Runway-frame velocity / U0 of the stability-axis velocity U0 (1 + u', beta, alpha)."""
        ca, sa = self.ca, self.sa
        vbx = (1.0 + u) * ca - alpha * sa
        vbz = (1.0 + u) * sa + alpha * ca
        l1, l2, l3 = self.dcm(phi, theta, psi)
        return (l1[0] * vbx + l2[0] * beta + l3[0] * vbz,
                l1[1] * vbx + l2[1] * beta + l3[1] * vbz,
                l1[2] * vbx + l2[2] * beta + l3[2] * vbz)

    def wind_stability(self, phi, theta, psi, wx, wy):
        """What the steady air velocity (wx, wy, 0) adds to (u', beta, alpha): -L_SE w / U0."""
        l1, l2, l3 = self.dcm(phi, theta, psi)
        bx = l1[0] * wx + l1[1] * wy
        by = l2[0] * wx + l2[1] * wy
        bz = l3[0] * wx + l3[1] * wy
        U0 = self.U0
        return (-(self.ca * bx + self.sa * bz) / U0, -by / U0, -(-self.sa * bx + self.ca * bz) / U0)

    def gear_offset(self, phi: float, theta: float) -> float:
        """Height of the CG above the lower main-gear tyre (m)."""
        x, y, z = self.gear
        ct = math.cos(theta)
        base = -math.sin(theta) * x + math.cos(phi) * ct * z
        side = abs(math.sin(phi) * ct * y)
        return base + side

    # ---- eta ---------------------------------------------------------------------------

    def eta(self, xl, xo, wx: float, wy: float):
        """(eta_lat, eta_lon, xi_lat, xi_lon) of eta_and_velocity."""
        return self.eta_and_velocity(xl, xo, wx, wy)[:4]

    def eta_and_velocity(self, xl, xo, wx: float, wy: float):
        """(eta_lat[7], eta_lon[9], xi_lat[3], xi_lon[3], velocity[3]) at the lateral state xl =
        (phi, psi, beta, p, r, y', dR) and the longitudinal xo = (theta_p, u', alpha, q,
        x', z', dT, dth, ds) (model units, numpy arrays or sequences of floats, read only as far
        as these: the autopilot passes its whole filter states), steady wind (wx, wy) m/s;
        velocity is velocity()'s runway-frame velocity / U0 of the state (computed on the way:
        the autopilot's estimates of the same state reuse it).

        Written out term by term on Python floats (the autopilot's hot path: 2 to 3 calls a
        step): L_BE once for the velocity and the wind projection, the linear rows' sums
        unrolled in the order of `sum` (0.0 first), so the values are those of velocity(),
        wind_stability() and sum() bit for bit."""
        if type(xl) is not list:            # (Python floats: the same arithmetic, cheaper)
            xl = xl.tolist() if hasattr(xl, "tolist") else list(xl)
        if type(xo) is not list:
            xo = xo.tolist() if hasattr(xo, "tolist") else list(xo)
        # (by index, not unpacked: no slices of the whole states; y', dR, x', z' and the actuator
        # states are not read)
        phi, psi, beta, p, r = xl[0], xl[1], xl[2], xl[3], xl[4]
        thp, u, al, q = xo[0], xo[1], xo[2], xo[3]
        (U0, g, ca, sa, th0, kappa, q_ad, A_phi_p, A_phi_r, A_psi_p, A_psi_r, A_beta_phi, A_u_th, A_al_th,
         g_sin_g0, g_cos_g0, Ay0, Ay1, Ay2, Ax0, Ax1, Ax2, Az0, Az1, Az2, Cw_beta_wy, Cw_u_wx, Cw_al_wx,
         D2, D3, D4, E01, E02, E03, E11, E12, E13, c_u, c_al, c_q, neg_g, neg_sa) = self._eta_constants
        cos, sin = math.cos, math.sin
        theta = th0 + thp
        pb = ca * p - sa * r
        rb = sa * p + ca * r
        cf, sf = cos(phi), sin(phi)
        ct, st = cos(theta), sin(theta)
        # Euler kinematics
        w_ = q * sf + rb * cf
        phidot = pb + w_ * st / ct
        psidot = w_ / ct
        thedot = q * cf - rb * sf
        # gravity in stability axes
        gxb, gyb, gzb = neg_g * st, g * sf * ct, g * cf * ct
        gxs = ca * gxb + sa * gzb
        gzs = neg_sa * gxb + ca * gzb
        eta_phi = phidot - (A_phi_p * p + A_phi_r * r)
        eta_psi = psidot - (A_psi_p * p + A_psi_r * r)
        eta_beta = gyb / U0 - A_beta_phi * phi - r * u + p * al
        eta_th = thedot - q
        eta_u = (gxs + g_sin_g0) / U0 - A_u_th * thp - q * al + r * beta
        eta_al = kappa * ((gzs - g_cos_g0) / U0 + q * u - p * beta) - A_al_th * thp
        eta_q = q_ad * eta_al
        # L_BE as euler_to_dcm (its columns: l1[j], l2[j], l3[j] = m1j, m2j, m3j)
        # (the products sf st, cf st and the sum 1 + u' made once: a * b * c is (a * b) * c)
        cp, sp = cos(psi), sin(psi)
        sfst, cfst = sf * st, cf * st
        m10, m11, m12 = ct * cp, ct * sp, -st
        m20, m21, m22 = sfst * cp - cf * sp, sfst * sp + cf * cp, sf * ct
        m30, m31, m32 = cfst * cp + sf * sp, cfst * sp - sf * cp, cf * ct
        # runway-frame velocity / U0 (velocity())
        u1 = 1.0 + u
        vbx = u1 * ca - al * sa
        vbz = u1 * sa + al * ca
        xd = m10 * vbx + m20 * beta + m30 * vbz
        yd = m11 * vbx + m21 * beta + m31 * vbz
        zd = m12 * vbx + m22 * beta + m32 * vbz
        # the linear position rows, their zero terms (p, r, y', dR; q, x', z' and the actuators)
        # left out (_check_structural_zeros)
        eta_y = yd - (0.0 + Ay0 * phi + Ay1 * psi + Ay2 * beta)
        eta_x = xd - (0.0 + Ax0 * thp + Ax1 * u + Ax2 * al)
        eta_z = zd - (0.0 + Az0 * thp + Az1 * u + Az2 * al)
        # steady-wind projection at the estimated attitude (wind_stability())
        bx = m10 * wx + m11 * wy
        by = m20 * wx + m21 * wy
        bz = m30 * wx + m31 * wy
        us, bs, als = -(ca * bx + sa * bz) / U0, -by / U0, -(neg_sa * bx + ca * bz) / U0
        xi_b = bs - Cw_beta_wy * wy
        xi_u = us - Cw_u_wx * wx
        xi_a = als - Cw_al_wx * wx
        eta_u -= c_u
        eta_al -= c_al
        eta_q -= c_q
        # (D xi in the Euler-angle, position and actuator rows is 0: _check_structural_zeros)
        eta_lat = [eta_phi, eta_psi, eta_beta + D2 * xi_b, D3 * xi_b, D4 * xi_b, eta_y, 0.0]
        eta_lon = [eta_th, eta_u + E01 * xi_u + E11 * xi_a, eta_al + E02 * xi_u + E12 * xi_a,
                   eta_q + E03 * xi_u + E13 * xi_a, eta_x, eta_z, 0.0, 0.0, 0.0]
        return eta_lat, eta_lon, (xi_b, 0.0, 0.0), (xi_u, xi_a, 0.0), (xd, yd, zd)

    def eta3d(self, eta_lon):
        """eta of the 3D control model (eqs 118-120): x' row dropped, h_gs row = eta_z +
        tan(g0) eta_x (the linear parts add up the same way)."""
        e = eta_lon
        return [e[0], e[1], e[2], e[3], e[5] + self.tan_g0 * e[4], e[6], e[7], e[8]]

    # ---- eq 117 ------------------------------------------------------------------------

    def alpha_for_path(self, phi: float, theta: float, psi: float, u: float, beta: float,
                       gamma_path: float) -> float:
        """Eq 117: the inertial angle of attack (perturbation) that points the inertial
        velocity along a path of angle gamma_path (climb positive) at the attitude
        (phi, theta, psi), speed 1 + u' and sideslip beta:
            alpha = -((L31 + t L11)(1 + u') + (L32 + t L12) beta) / (L33 + t L13),
        t = tan(gamma_path), L = L_ES = L_EB L_BS (stability -> runway frame). A diverged
        (infinite) attitude estimate gives NaN: math.cos(inf) raises, and doStep must return
        (the FMU layer publishes a non-finite output as 0)."""
        ca, sa = self.ca, self.sa
        # L_BE's entries (l1[0], l1[2], l2[0], l2[2], l3[0], l3[2]) of euler_to_dcm, the same
        # expressions: only the x and z columns are needed (the step's hot path; a try costs
        # nothing there, unlike three isinf tests)
        try:
            cf, sf = math.cos(phi), math.sin(phi)
            ct, st = math.cos(theta), math.sin(theta)
            cp, sp = math.cos(psi), math.sin(psi)
        except ValueError:
            return math.nan
        l10, l12 = ct * cp, -st
        l20, l22 = sf * st * cp - cf * sp, sf * ct
        l30, l32 = cf * st * cp + sf * sp, cf * ct
        # columns of L_ES: x_s = ca x_b + sa z_b, y_s = y_b, z_s = -sa x_b + ca z_b (in body),
        # turned to the runway frame by L_EB = L_BE^T
        L11 = ca * l10 + sa * l30
        L31 = ca * l12 + sa * l32
        L12, L32 = l20, l22
        L13 = -sa * l10 + ca * l30
        L33 = -sa * l12 + ca * l32
        t = math.tan(gamma_path)
        return -((L31 + t * L11) * (1.0 + u) + (L32 + t * L12) * beta) / (L33 + t * L13)
