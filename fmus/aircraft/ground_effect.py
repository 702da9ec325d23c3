"""Ground effect on lift, induced drag and pitching moment, as functions of height over span.

Lift and induced drag follow JSBSim's 737 (aircraft/737/737.xml, the source of the whole data
set): the factor kCLge(h/b) multiplies the wing-body lift (737.xml's CLalpha table and flap
increment, here CL_0 + CL_alpha alpha; not the elevator's lift), and kCDge(h/b) multiplies the
induced drag CD_k CL^2. h is the height above the runway of JSBSim's aerodynamic reference
point (AERORP, the point its property aero/h_b-mac-ft refers to) and b the span.

JSBSim applies these forces at the AERORP, so their moment about the CG follows from the
AERORP's position. 737.xml has no ground effect on the downwash at the tail; that part is the
image-vortex method (Katzoff & Sweberg, NACA Report 738, 1942; McCormick, Aerodynamics,
Aeronautics, and Flight Mechanics, 2nd ed., 1995, ground effect on the downwash at the tail):
the wing's trailing vortex pair, of span b' = (pi/4) b for elliptic loading, has an image
below the runway that induces an upwash at the tail. In the Trefftz plane the downwash at a
tail a height dz above the vortices, with the wing a height h_w above the runway, is reduced
by the ratio

    R = (b'^2 + 4 dz^2) / (b'^2 + 4 (2 h_w + dz)^2),

so eps_ge = eps (1 - R). The free-air downwash is the lifting-line value eps = 2 CL_w / (pi A)
(Nelson, Flight Stability and Automatic Control, 2nd ed., 1998, ch. 2) of the wing-body lift,
which itself grows by kCLge in ground effect. The tail sees delta_alpha_t = -(eps_ge - eps);
its pitching moment is Cm_ds delta_alpha_t, Cm_ds being the data's tail-incidence derivative
-eta a_t V_H. The tail's own lift increment is not added: JSBSim's kCLge is taken as the lift
change of the whole airplane.

JSBSim's tables end at h/b = 1.1 (lift) and 0.8 (drag), above which it has no ground effect.
The image-vortex ratio decays only as 1/h^2, so the model subtracts its value at h/b = 1.1:
above that height there is no ground effect at all, and below it the downwash change is
continuous (the part removed is at most R(1.1 b) = 0.03 of the free-air downwash).

`scale` (the FMU parameter ground_effect) multiplies every increment: kCL - 1, kCD - 1 and R.
The induced-drag factor is kept at or above 0 (reached only at h/b < 0.05 with scale 2).

The autopilot FMU evaluates the same increments on its estimates (fmus/autopilot/
ground_effect_model.py). It has its own copy and does not share a function with this one,
because the two round differently (the table interpolation, the square of the lift). Either
copy in the other's form changes that FMU's outputs: that module's docstring gives the
measurements.
"""

from __future__ import annotations

import math

from steepland.runtime.aircraft_data import ground_effect_factors

#: vortex span over wing span for elliptic loading (Prandtl; McCormick)
VORTEX_SPAN_RATIO = math.pi / 4.0
#: the FMU parameter ground_effect's default: the tables and the method as cited
NOMINAL_SCALE = 1.0


class GroundEffect:
    """The constants of the ground-effect increments (model.Aircraft.eom evaluates them).
    Both tables are put on one grid (the union of their points, where both are still exactly
    linear between neighbours) with the scale folded in, so that an evaluation is one
    bisection and a few products: it runs at every RK4 stage near the ground."""

    def __init__(self, tables: dict, data: dict[str, float], scale: float):
        if not 0.0 <= scale <= 2.0:
            raise ValueError(f"ground_effect = {scale!r}: outside [0, 2]")
        self.scale = g = float(scale)
        b = data["b"]
        self.b = b
        grid, kcl, kcd = ground_effect_factors(tables)
        # kCL - 1 and kCD - 1, scaled, at the grid points and their slopes to the next one
        self.xs = tuple(grid)
        self.cl = tuple(g * (k - 1.0) for k in kcl)
        self.cd = tuple(g * (k - 1.0) for k in kcd)
        self.cl_slope = tuple((c1 - c0) / (x1 - x0) for x0, x1, c0, c1 in zip(grid, grid[1:], self.cl, self.cl[1:]))
        self.cd_slope = tuple((c1 - c0) / (x1 - x0) for x0, x1, c0, c1 in zip(grid, grid[1:], self.cd, self.cd[1:]))
        self.hb_max = grid[-1]
        if self.cl[-1] != 0.0 or self.cd[-1] != 0.0:
            raise ValueError(f"ground-effect tables end at h/b {grid[-1]} with factors "
                             f"{kcl[-1]}, {kcd[-1]}, not 1: the model would jump there")
        #: AERORP height above which nothing changes (the FMU checks this before calling)
        self.h_max = self.hb_max * b
        self.bv2 = (VORTEX_SPAN_RATIO * b) ** 2
        self.deps_dalpha = 2.0 * data["CL_alpha"] / (math.pi * b * b / data["S"])
        self.cm_tail = data["Cm_ds"]  # Cm per rad of tail angle of attack, -eta a_t V_H

        #: what model.Aircraft.eom unpacks to evaluate the increments at every RK4 stage (the
        #: evaluation is written out there: a call per stage would cost a fifth of its time)
        #: (the segments between grid points as (x0, kCL - 1, its slope, kCD - 1, its slope):
        #: one subscript per evaluation instead of five)
        self.constants = (self.xs, self.cl, self.cd,
                          tuple(zip(self.xs, self.cl, self.cl_slope, self.cd, self.cd_slope)),
                          self.bv2, 2.0 * self.h_max, self.deps_dalpha, g, -self.cm_tail)

