"""Flare disturbance rejection: what the landing law adds to the paper's LQR tracking law
below the flare height so that it lands on a plant it was not designed on (docs/autopilot.md,
sec. 8.1).

The LQR law tracks the flare path through feed-forwards computed on the design model (no
ground effect, the data set's mass, derivatives and lags) and has no integrator: any
persistent extra lift (ground effect, a lighter aircraft, a lift-curve slope above the
model's) leaves a steady height error, and with a 0.0104 final path slope every 0.1 m of
it moves the touchdown about 10 m. The additions, each with its constant in
steepland/data/autopilot_design.toml [guidance]:

* integral action on the flare-path error: the height command is moved against the
  integrated error h - h_d, `flare_integral_rate` (1/s) times the integral, limited to
  +-`flare_integral_limit` m (anti-windup), integrating only below
  `flare_integral_gear_height` of estimated gear height, in the ground cushion where the
  lift bias it is for appears (over the whole flare it wound up on the pull-up's lag); in
  the high turbulence measured on the glideslope its rate is scaled down for the landing
  (scale_integral, turbulence_level.py: it integrated the gusts' height errors too,
  docs/autopilot.md sec. 8.17);
* the optimal gust feed-forward of the LQR design, `flare_gust_feedforward` times, in
  the flare only, low-passed with `flare_gust_time_constant_s`: the filter takes the ground-effect lift for an updraft (its w-gust
  estimate reaches -1 m/s over the runway) and the feed-forward of that estimate is a
  lift-bias estimate acting at once, where the integrator needs seconds; with the ground
  effect in the filter's model (docs/autopilot.md sec. 8.7) the lift enters from the model
  and the filter's estimate (the turbulence and the model's error) only times
  `flare_gust_turbulence_factor`; outside the flare the gust feed-forward stays off (the
  approach's gust_feedforward = 0);
* a thrust retard: below `flare_retard_gear_height` (estimated main-gear height) the
  throttle lever is run toward idle at `flare_retard_rate` and the airspeed reference
  follows the estimated airspeed, so the elevator alone holds the path while the
  aircraft slows (the law otherwise holds approach thrust into the ground cushion),
  down to `flare_retard_speed_drop` below the approach speed; there a speed hold of its
  own (a PI law on the airspeed below that floor, `flare_speed_hold_*`, at most
  `flare_speed_hold_max_deg` of lever above idle) drives the lever, not the law's
  throttle (docs/autopilot.md sec. 8.4);
* a bumpless final segment: the constant sink-rate ramp starts where the aircraft is,
  with the integral cleared (`flare_final_integral_restart`), so that the height
  command neither steps nor climbs back when the flare path hands over;
* the final segment's sink rate is the one that reaches the runway at the aim point,
  between the paper's touchdown sink rate and `flare_final_sink_rate_max`: an aircraft
  that lagged the flare path in a strong head wind handed over 2-5 m high and floated at
  the paper's 0.64 m/s and idle thrust until the pitch passed the tail-strike attitude
  (docs/autopilot.md sec. 8.3);
* a touchdown-point loop in the final segment (`steer_final`): while the aircraft sinks
  slower than the ramp, the sink rate is re-aimed at `flare_final_steer_target_x` from
  where it is (`flare_final_steer`), and a ramp above an aircraft that has stopped sinking
  faster than it slides down to it (`flare_final_follow_down`) instead of pulling it back
  up into the ground cushion, where it floated (docs/autopilot.md sec. 8.10);
* the flare path's pitch-rate feed-forward taken as the rotation of the air-relative path
  (`flare_pitch_rate_air_path`, pitch_rate_factor): in a head wind the inertial path's rate
  pitched the aircraft up ahead of the path, which then handed over high (sec. 8.10); the
  head wind it reads is eq 115's estimate or its steady part, optionally low-passed
  (rate_head_wind), and the retard's speed floor may be asked to hold for a time before it
  latches (`flare_speed_floor_persistence_s`, at_floor);
* a long-landing protection: below `flare_long_protect_gear_height` the touchdown point
  is predicted from the estimated gear height, sink rate and ground speed; once it passes
  `flare_long_protect_x` the lever runs to idle past the speed hold, the final segment may
  sink at up to `flare_long_protect_sink_rate_max`, and the elevator gets a bounded
  nose-down share for the height above the command and the sink rate below the
  command's: at the capped approach speed heavy aircraft floated on the speed hold's
  60-80 kN, and the law alone answered a ramp metres below the aircraft with a degree or
  two of elevator (docs/autopilot.md sec. 8.8); on the flare path it watches too while the
  aircraft climbs faster than `flare_long_protect_flare_climb_rate` below
  `flare_long_protect_flare_gear_height` (a balloon in MIL severe turbulence, latched there
  0.1-5 s earlier than at the hand-over, sec. 8.14);
* a pitch-attitude floor in the final segment (`pitch_floor`): below
  `flare_pitch_floor_gear_height` the protection's nose-down share is at most
  `flare_pitch_floor_elevator_deg_per_deg` times the estimated pitch's margin above
  `flare_pitch_floor_deg`, and below the floor the same gain pitches the nose up (at most
  `flare_pitch_floor_elevator_max_deg`): in MIL severe turbulence the protection pushed
  the nose through the level attitude and 34 of 2,000 landings met the runway nose gear
  first (docs/autopilot.md sec. 8.13);
* a pitch-attitude ceiling on the flare (`pitch_ceiling`): below
  `flare_pitch_ceiling_gear_height` the elevator gets a nose-down share of
  `flare_pitch_ceiling_elevator_deg_per_deg` per deg of estimated pitch above
  `flare_pitch_ceiling_deg`, at most `flare_pitch_ceiling_elevator_max_deg`: a heavy aircraft
  with little ground effect that sank below the flare path was pitched toward the tail-strike
  attitude to hold it (13.3 deg against 13.4 in the paper's high turbulence), where a firmer
  touchdown on a lower attitude is the lesser risk (docs/autopilot.md sec. 8.19).

A constant of 0 switches its addition off.
"""

from __future__ import annotations

import math

#: the [guidance] key of FlareControl.ge_lag_height, optional (absent: 0, off)
GROUND_EFFECT_LAG_KEY = "flare_ground_effect_lag_gear_height"
#: the [guidance] key of FlareControl.ge_lag_runway, optional (absent: 0 s)
GROUND_EFFECT_LAG_RUNWAY_KEY = "flare_ground_effect_lag_runway_s"


def _lag(prev, x, T: float, tau: float):
    """One sample T of a first-order lag of time constant tau from prev toward x (floats or
    arrays; the step's share capped at 1, and 1 for tau <= 0: x itself)."""
    return prev + (x - prev) * (min(T / tau, 1.0) if tau > 0.0 else 1.0)


class FlareControl:
    def __init__(self, guidance: dict, T: float):
        self.T = float(T)
        self.k_int = self.k_int_nominal = float(guidance.get("flare_integral_rate", 0.0))
        self.int_limit = float(guidance.get("flare_integral_limit", 0.0))
        self.int_gear_height = float(guidance.get("flare_integral_gear_height", 0.0))
        # m: the integrator's input (h - h_d) clipped at +-this (0: not clipped): a lift bias's
        # small steady error integrates at the full rate, a gust's large transient one is capped
        # (docs/autopilot.md sec. 8.17)
        self.int_error_limit = float(guidance.get("flare_integral_error_limit", 0.0))
        # m/s: the integral holds while the estimated gust along the runway exceeds this (0:
        # never): an airspeed gust's height error is an energy transient that reverses with
        # the gust, not the lift bias the integral is for (docs/autopilot.md sec. 8.20)
        self.int_gust_hold = float(guidance.get("flare_integral_gust_hold", 0.0))
        # 1: the hold only for the wind-up a head gust makes, the aircraft above the path and the
        # gust along the runway positive (0: either sign); held both ways, it also kept the
        # integral from lifting aircraft a gust had put below the path (sec. 8.20)
        self.int_gust_hold_above = bool(guidance.get("flare_integral_gust_hold_above_only", 0.0))
        # s: the aim point moved short by this times the estimated steady head wind at the
        # flare's engagement (0: the fixed aim; aim_for_head_wind, sec. 8.20)
        self.aim_head_wind_s = float(guidance.get("flare_aim_head_wind_s", 0.0))
        # s: the low-pass of the estimated wind along the runway both read (track_head_wind),
        # run from the glideslope track on: the filter's steady-wind state swung -2 to +3.6
        # m/s in a second in Table 2's high turbulence, its gust states' part by 0.75 m/s
        self.head_wind_tau = float(guidance.get("flare_head_wind_time_constant_s", 0.0))
        # s: the final segment's targets (final_sink_rate's) moved short by this times that
        # head wind at the flare's engagement (0: fixed; target_for_head_wind, sec. 8.20)
        self.target_head_wind_s = float(guidance.get("flare_final_target_head_wind_s", 0.0))
        self.gust_ff = float(guidance.get("flare_gust_feedforward", 0.0))
        self.gust_tau = float(guidance.get("flare_gust_time_constant_s", 0.0))
        # the filter's own wind estimate's share of the feed-forward and its low-pass, once the
        # ground-effect lift comes from the model (gust_command's W_ge): what is left in the
        # estimate is the model's error (a ground effect off the nominal) and the turbulence
        self.turb_factor_nominal = float(guidance.get("flare_gust_turbulence_factor", 1.0))
        self.turb_factor = self.turb_factor_nominal   # this landing's (scale_turbulence_share)
        self.turb_tau = float(guidance.get("flare_gust_turbulence_time_constant_s", self.gust_tau))
        # the model's lift part's own low-pass (gust_command's W_ge), by default the gust_tau
        # of the filter's estimate it replaced (docs/autopilot.md sec. 8.11)
        self.ge_tau = float(guidance.get("flare_ground_effect_time_constant_s", self.gust_tau))
        # m: below this estimated gear height that low-pass's time constant goes linearly with
        # the gear height from ge_tau to ge_lag_runway (s) at the runway: the lag the lift
        # feed-forward should have where the cushion grows fastest, in the last metres, where
        # lagged by 1 s it let the aircraft ride above the path and the integral pull it down
        # at the hand-over (docs/autopilot.md sec. 8.18, round 2; 0: off, the whole
        # flare at ge_tau)
        self.ge_lag_height = float(guidance.get(GROUND_EFFECT_LAG_KEY, 0.0))
        self.ge_lag_runway = float(guidance.get(GROUND_EFFECT_LAG_RUNWAY_KEY, 0.0))
        self.retard_height = float(guidance.get("flare_retard_gear_height", 0.0))
        self.retard_rate = math.radians(float(guidance.get("flare_retard_rate_dps", 0.0)))
        self.retard_drop = float(guidance.get("flare_retard_speed_drop", 1.0e9))
        # the speed hold at the retard's floor: lever rad per m/s below the floor, and per m
        # (the integral's, gain / time constant); 0: the lever stays where the retard left it
        self.hold_gain = math.radians(float(guidance.get("flare_speed_hold_gain_deg_per_mps", 0.0)))
        hold_tau = float(guidance.get("flare_speed_hold_time_constant_s", 0.0))
        self.hold_int_gain = self.hold_gain / hold_tau if hold_tau > 0.0 else 0.0
        # rad of lever above idle the hold may add: the B-737's engines sit below the CG, and
        # an unbounded hold (85 kN) pitched the aircraft up against the elevator's stop
        self.hold_max = math.radians(float(guidance.get("flare_speed_hold_max_deg", 1.0e3)))
        # s the estimated airspeed must stay at or below the floor before the floor latches
        # (at_floor; 0: one sample): the floor moves with the filter's wind estimate, +-0.2 m/s
        # from step to step in a shear, and one sample under it kept the thrust to touchdown
        self.floor_persist = float(guidance.get("flare_speed_floor_persistence_s", 0.0))
        # lever rad/s the law may advance the throttle at on the flare path before the retard
        # (absent: its own rate, unbounded): thrust asked in the pull-up arrives an engine lag
        # later, in the float (throttle_rate)
        self.flare_advance = math.radians(float(guidance.get("flare_throttle_advance_max_dps", math.inf)))
        self.final_sink_max = float(guidance.get("flare_final_sink_rate_max", 0.0))
        self.final_restart = bool(guidance.get("flare_final_integral_restart", 0.0))
        # the flare path's pitch-rate feed-forward as the rotation of the air-relative path
        # (pitch_rate_factor): 1 on, 0 the inertial path's (the paper's eq 117 kinematics)
        self.air_path_rate = bool(guidance.get("flare_pitch_rate_air_path", 0.0))
        # the head wind that factor reads (rate_head_wind): the steady-wind estimate alone (1)
        # or with the gust states' part (0), low-passed with this time constant (s; 0: none)
        self.air_path_steady = bool(guidance.get("flare_pitch_rate_steady_wind", 0.0))
        self.air_path_tau = float(guidance.get("flare_pitch_rate_wind_time_constant_s", 0.0))
        self.final_target_x = float(guidance.get("flare_final_target_x", guidance.get("flare_aim_x", 0.0)))
        # the final segment's touchdown-point loop (steer_final): the sink rate re-aimed at
        # every step (1) or only at the hand-over (0), and the ramp slid down to an aircraft
        # below it (1) instead of pulling it back up into the cushion
        self.final_steer = bool(guidance.get("flare_final_steer", 0.0))
        self.final_follow = bool(guidance.get("flare_final_follow_down", 0.0))
        # the re-aim's own target, beyond the hand-over's: re-aimed at flare_final_target_x the
        # landings that end near it were asked for more sink as the distance to it closed
        self.steer_target_x = float(guidance.get("flare_final_steer_target_x", self.final_target_x))
        self.targets_nominal = (self.final_target_x, self.steer_target_x)
        # the long-landing protection: the predicted touchdown point past which the thrust goes
        # (0: off), below which gear height it is watched, the least sink rate of the prediction
        # and the lever above idle left to the speed hold once it acts
        self.long_x = float(guidance.get("flare_long_protect_x", 0.0))
        self.long_gear_height = float(guidance.get("flare_long_protect_gear_height", 0.0))
        self.long_gear_height_min = float(guidance.get("flare_long_protect_gear_height_min", 0.0))
        self.long_sink_min = float(guidance.get("flare_long_protect_sink_min", 0.1))
        # m/s of estimated climb above which, and m of gear height below which, the protection
        # watches the flare path too (a balloon: a gust lifting the aircraft off the path's end;
        # absent: the final segment only)
        self.long_climb = float(guidance.get("flare_long_protect_flare_climb_rate", math.inf))
        self.long_climb_gear_height = float(guidance.get("flare_long_protect_flare_gear_height", self.long_gear_height))
        self.long_lever = math.radians(float(guidance.get("flare_long_protect_lever_deg", 0.0)))
        self.long_sink_max = float(guidance.get("flare_long_protect_sink_rate_max", self.final_sink_max))
        # nose-down elevator once protected: rad per m above the height command and per m/s of
        # sink below the command's, at most long_elevator_max (rad)
        self.long_k_h = math.radians(float(guidance.get("flare_long_protect_elevator_deg_per_m", 0.0)))
        self.long_k_v = math.radians(float(guidance.get("flare_long_protect_elevator_deg_per_mps", 0.0)))
        self.long_elevator_max = math.radians(float(guidance.get("flare_long_protect_elevator_max_deg", 0.0)))
        # the final segment's pitch floor (pitch_floor): rad of attitude, m of gear height below
        # which it holds, rad of elevator per rad below it (0: off) and its most nose-up rad
        self.floor_theta = math.radians(float(guidance.get("flare_pitch_floor_deg", 0.0)))
        self.floor_gear_height = float(guidance.get("flare_pitch_floor_gear_height", 0.0))
        self.floor_k = float(guidance.get("flare_pitch_floor_elevator_deg_per_deg", 0.0))
        self.floor_max = math.radians(float(guidance.get("flare_pitch_floor_elevator_max_deg", 0.0)))
        # the flare's pitch ceiling (pitch_ceiling): rad of attitude, m of gear height below which
        # it holds, rad of nose-down elevator per rad above it (0: off) and its most rad
        self.ceiling_theta = math.radians(float(guidance.get("flare_pitch_ceiling_deg", 90.0)))
        self.ceiling_gear_height = float(guidance.get("flare_pitch_ceiling_gear_height", 0.0))
        self.ceiling_k = float(guidance.get("flare_pitch_ceiling_elevator_deg_per_deg", 0.0))
        self.ceiling_max = math.radians(float(guidance.get("flare_pitch_ceiling_elevator_max_deg", 0.0)))
        # the height command no higher than the aircraft while the ceiling acts (1) or as it is (0)
        self.ceiling_relief = bool(guidance.get("flare_pitch_ceiling_relief", 0.0))
        self.reset()

    def reset(self) -> None:
        self.k_int = self.k_int_nominal   # 1/s: the integral's rate (scale_integral's at the flare)
        self.gust_hold_on = False  # the gust hold acts in this landing (scale_integral's level > 0)
        self.turb_factor = self.turb_factor_nominal
        self.integral = 0.0        # m s: integrated height error over the flare path
        self.retard = False        # latched once the gear is below the retard height
        self.gust_lp = 0.0         # low-passed gust feed-forward command (rad, etc.)
        self.turb_lp = 0.0         # the same of the filter's wind estimate, with W_ge apart
        self.speed_floor = False   # retarded down to the lowest airspeed allowed (latched)
        self.speed_error = 0.0     # m/s: the floor's airspeed minus the estimated airspeed
        self.speed_error_prev = math.nan
        self.floor_time = 0.0      # s the airspeed has been at or below the floor, unbroken
        self.hold_top = math.nan   # rad above idle: the speed hold's lever ceiling
        self.h_ramp = math.nan     # m: the final segment's height command at t_ramp
        self.t_ramp = math.nan
        self.v_final = math.nan    # m/s: the final segment's constant sink-rate command
        self.long_protect = False  # the predicted touchdown passed flare_long_protect_x (latched)
        self.rate_wind_lp = math.nan  # m/s: rate_head_wind's low-passed head wind
        self.ceiling_on = False    # the pitch ceiling acts at this step (pitch_ceiling)
        self.head_wind_lp = math.nan  # m/s: track_head_wind's low-passed head wind
        self.final_target_x, self.steer_target_x = self.targets_nominal

    def scale_integral(self, factor: float, level: float = 0.0) -> None:
        """The integral's rate for this landing: flare_integral_rate times factor (the
        measured turbulence's, turbulence_level.py integral_scale; docs/autopilot.md sec. 8.17);
        the gust hold (int_gust_hold) acts only at a measured turbulence level above 0: in the
        calm shear rows the high-passed wind estimate passed the hold too and those landings
        floated 8-11 m further (sec. 8.20)."""
        self.k_int = self.k_int_nominal * factor
        self.gust_hold_on = level > 0.0

    def scale_turbulence_share(self, factor: float) -> None:
        """The gust feed-forward's turbulence share for this landing: flare_gust_turbulence_factor
        times factor (turbulence_level.py gust_share_scale, at the flare's engagement)."""
        self.turb_factor = self.turb_factor_nominal * factor

    def start_final(self, t: float, h: float, v_final: float) -> None:
        """The final segment's ramp starts at the estimated height h and descends at the
        constant sink rate v_final (final_sink_rate). With final_restart the integral is
        cleared, so the command starts at h and stays on the ramp; without it the ramp
        starts at h plus the integral's shift (the command does not step either), but the
        integral then integrates against that lifted ramp, unwinds in a few seconds and
        takes the command back up by the shift (docs/autopilot.md sec. 8.4)."""
        if self.final_restart:
            self.integral = 0.0
        self.h_ramp, self.t_ramp, self.v_final = h + self.k_int * self.integral, t, float(v_final)

    def final_sink_rate(self, v_td: float, gear_height: float, x: float, ground_speed: float,
                        target_x: float | None = None) -> float:
        """The final segment's constant sink rate: the one that puts the main gear on the
        runway at `flare_final_target_x` (gear_height m up at x, at ground_speed), never
        below the paper's v_td (a slower one is the float) nor above
        `flare_final_sink_rate_max` (0: always v_td, the paper's law). The target lies
        beyond the aim point: from the nominal hand-over (the gear 0.63 m up, 60 m before
        the aim) and from the small lag of a head wind this is v_td; an aircraft that
        lagged the flare path by metres is brought down before the target instead of
        floating along the runway at v_td."""
        to_target = (self.final_target_x if target_x is None else target_x) - x
        v_max = self.long_sink_max if self.long_protect else self.final_sink_max
        if v_max <= v_td:
            return v_td
        if to_target <= 0.0 or ground_speed <= 1.0:
            return v_max
        return min(max(v_td, gear_height * ground_speed / to_target), v_max)

    def steer_final(self, t: float, h: float, sink_rate: float, v_td: float, gear_height: float, x: float,
                    ground_speed: float) -> None:
        """The final segment's touchdown-point loop, at every step of the segment (h the
        estimated height). With final_steer, while the aircraft sinks slower than the ramp,
        the sink rate is re-aimed at `flare_final_steer_target_x` from where the aircraft is
        (final_sink_rate; never below the segment's present one) and the ramp re-anchored at
        its present command so that the command does not step: an aircraft that floats is
        asked for more sink as that target comes closer, up to the segment's maximum.
        Re-aimed at the hand-over's target (440 m), the landings that end near it were asked
        for more as the distance closed: Table 2's mean sink rate 0.864 -> 0.878 m/s, its
        turbulent rows up to 0.24 m/s harder. With final_follow a ramp above an aircraft
        that sinks no faster than the ramp (sink_rate, estimated) slides down to it: the
        aircraft handed over sinking 1-1.7 m/s onto a 0.64 m/s ramp, passed below it, and
        the law's pull-up back to it levelled the aircraft 0.2-0.4 m above the runway, where
        the cushion floated it 100-150 m; one below the ramp and sinking faster keeps the
        ramp and the pull-up that softens its touchdown (docs/autopilot.md sec. 8.10)."""
        if self.final_steer and sink_rate < self.v_final:
            v = self.final_sink_rate(v_td, gear_height, x, ground_speed, self.steer_target_x)
            if v > self.v_final:
                self.h_ramp, self.t_ramp, self.v_final = self.final_height(t), t, v
        if self.final_follow and h < self.final_height(t) and sink_rate <= self.v_final:
            self.h_ramp, self.t_ramp = h, t

    def pitch_rate_factor(self, ground_speed: float, head_wind: float) -> float:
        """The factor on the flare path's pitch-rate feed-forward (curvature x ground speed,
        the inertial path's rotation): with air_path_rate, V_g / (V_g + head_wind), the
        rotation of the air-relative path. At a held angle of attack the attitude follows the
        air-relative path angle, about h_dot / V_air with h_dot = slope x V_g, which turns at
        curvature x V_g^2 / V_air: in a head wind slower than the inertial path. Fed the
        inertial rate, the aircraft pitched up ahead of the path in the pull-up (gear 40-10 m)
        and reached the hand-over high, 0.76 m per 10 m/s of head wind (docs/autopilot.md
        sec. 8.10)."""
        if not self.air_path_rate:
            return 1.0
        return ground_speed / max(ground_speed + head_wind, 1.0)

    def rate_head_wind(self, steady: float, gust: float) -> float:
        """The head wind pitch_rate_factor is given (in the units of its inputs), from the filter's steady-wind and
        gust estimates along the runway (eq 115's two parts): the steady part alone with
        flare_pitch_rate_steady_wind, low-passed (first order, from its first value) with
        flare_pitch_rate_wind_time_constant_s. Read with the gusts in high turbulence the
        factor swung 0.94-1.05 within a second (Table 2 row 15, docs/autopilot.md sec. 8.10)."""
        w = steady if self.air_path_steady else steady + gust
        if self.air_path_tau <= 0.0:
            return w
        lp = self.rate_wind_lp
        self.rate_wind_lp = w if math.isnan(lp) else _lag(lp, w, self.T, self.air_path_tau)
        return self.rate_wind_lp

    @property
    def head_wind_active(self) -> bool:
        return self.aim_head_wind_s != 0.0 or self.int_gust_hold > 0.0 or self.target_head_wind_s != 0.0

    def target_for_head_wind(self, head_wind: float) -> None:
        """The final segment's targets for the estimated steady head wind (m/s) at the flare's
        engagement, each less target_head_wind_s x head_wind: they set its sink rate only where
        the aircraft hands over high (final_sink_rate's floor is v_td), as a head-wind aircraft
        does, and not on the flare path, where Table 2 row 15 seed 5 touches down."""
        self.final_target_x, self.steer_target_x = (x - self.target_head_wind_s * head_wind
                                                     for x in self.targets_nominal)

    def track_head_wind(self, head_wind: float) -> float:
        """The estimated wind along the runway (head wind positive, eq 115's whole estimate)
        low-passed with head_wind_tau from its first value; returns the gust, the estimate
        less its low-pass (height_command's hold reads it)."""
        lp = self.head_wind_lp
        self.head_wind_lp = head_wind if math.isnan(lp) else _lag(lp, head_wind, self.T, self.head_wind_tau)
        return head_wind - self.head_wind_lp

    def aim_for_head_wind(self, aim_x: float, head_wind: float) -> float:
        """The aim point for the estimated steady head wind (m/s) at the flare's engagement:
        aim_x less aim_head_wind_s x head_wind. The law's flare hands a head-wind aircraft
        over higher than a tail-wind one (0.6-0.8 m at Table 2's 5.14 m/s, sec. 8.16) and
        the final segment carries that height 20-25 m further; the shift takes that share
        of the touchdown point back where it is made, at the path's end."""
        return aim_x - self.aim_head_wind_s * head_wind

    def final_height(self, t: float) -> float:
        """The final segment's height command at t: the ramp at the sink rate v_final."""
        return self.h_ramp - self.v_final * (t - self.t_ramp)

    def height_command(self, h: float, h_d: float, gear_height: float, gust: float = 0.0) -> float:
        """The path's height h_d corrected by the integral action (h the estimate). It
        integrates only below `flare_integral_gear_height` of estimated gear height (0:
        the whole flare): the lift bias it is for grows in the ground cushion, and above
        it the error it would integrate is the pull-up's transient lag, whose windup
        carried the aircraft 0.5 m above the path to the runway (docs sec. 8.1). With
        int_gust_hold it holds while the estimated gust along the runway (gust, m/s)
        is larger: Table 2 row 15 seed 5 wound it up on a head gust's climb and then
        levelled off on the runway 60-100 m short when the gust reversed (sec. 8.17)."""
        if self.k_int <= 0.0:
            return h_d
        bound = self.int_limit / self.k_int
        if (self.int_gear_height <= 0.0 or gear_height <= self.int_gear_height) and \
                not self._gust_holds(h - h_d, gust):
            e = h - h_d
            if self.int_error_limit > 0.0:
                e = min(max(e, -self.int_error_limit), self.int_error_limit)
            self.integral = min(max(self.integral + e * self.T, -bound), bound)
        return h_d - self.k_int * self.integral

    def _gust_holds(self, e: float, gust: float) -> bool:
        """Whether the integral holds at height error e (m) and gust (m/s, head positive)."""
        if not (self.gust_hold_on and self.int_gust_hold > 0.0):
            return False
        if self.int_gust_hold_above:
            return gust > self.int_gust_hold and e > 0.0
        return abs(gust) > self.int_gust_hold

    def update_retard(self, gear_height: float) -> bool:
        if self.retard_rate > 0.0 and gear_height <= self.retard_height:
            self.retard = True
        return self.retard

    def update_long_protection(self, x: float, gear_height: float, sink_rate: float, ground_speed: float) -> bool:
        """Latches once the touchdown point predicted from the estimated gear height, sink
        rate (at least long_sink_min) and ground speed, x + V_g h / max(sink, min), passes
        flare_long_protect_x with the gear between flare_long_protect_gear_height_min and
        flare_long_protect_gear_height."""
        if self.long_x > 0.0 and not self.long_protect and \
                self.long_gear_height_min < gear_height <= self.long_gear_height:
            t_go = gear_height / max(sink_rate, self.long_sink_min)
            self.long_protect = x + ground_speed * t_go > self.long_x
        return self.long_protect

    def long_elevator(self, height_error: float, sink_command: float, sink_rate: float) -> float:
        """The protection's nose-down elevator (rad, >= 0): height_error m above the height
        command, sink_rate m/s against the command's sink_command; 0 until it latches and
        once the aircraft sinks at the protection's sink-rate maximum (in MIL turbulence the
        push on an aircraft already sinking 2-3 m/s made hard, nose-first touchdowns)."""
        if not self.long_protect or sink_rate >= self.long_sink_max:
            return 0.0
        de = self.long_k_h * height_error + self.long_k_v * (sink_command - sink_rate)
        return min(max(de, 0.0), self.long_elevator_max)

    def pitch_floor(self, long_elevator: float, theta: float, gear_height: float) -> float:
        """The flare's extra elevator (rad, + nose down) once the pitch floor is applied:
        long_elevator (the protection's share) as it is above flare_pitch_floor_gear_height
        of estimated gear height or with the floor off; below it the share is at most
        floor_k times the estimated pitch theta's margin above the floor, and under the floor
        the same gain nose up, at most floor_max (docs/autopilot.md sec. 8.13)."""
        if self.floor_k <= 0.0 or gear_height > self.floor_gear_height:
            return long_elevator
        margin = theta - self.floor_theta
        if margin >= 0.0:
            return min(long_elevator, self.floor_k * margin)
        return -min(-self.floor_k * margin, self.floor_max)

    def pitch_ceiling(self, elevator: float, theta: float, gear_height: float) -> float:
        """The flare's extra elevator (rad, + nose down) with the pitch ceiling: `elevator` (the
        protection's share and the floor's) as it is with the ceiling off, above
        flare_pitch_ceiling_gear_height of estimated gear height, or with the estimated pitch
        theta at or under the ceiling; above it, at least ceiling_k times the excess, at most
        ceiling_max. The law holds the flare path with the attitude: an aircraft that cannot
        hold it on its lift (heavy, little ground effect, below the path) was pitched to the
        tail-strike attitude; pushed, it touches down firmer on a lower one (docs/autopilot.md
        sec. 8.19)."""
        self.ceiling_on = not (self.ceiling_k <= 0.0 or gear_height > self.ceiling_gear_height
                               or theta <= self.ceiling_theta)
        if not self.ceiling_on:
            return elevator
        return max(elevator, min(self.ceiling_k * (theta - self.ceiling_theta), self.ceiling_max))

    def stabilizer_rate(self, rate: float) -> float:
        """The stabilizer-rate command with the pitch ceiling: no nose-up trim (a negative rate)
        while the ceiling acts; the law's trim otherwise winds the stabilizer against the
        ceiling's elevator and takes it back within seconds."""
        return max(rate, 0.0) if self.ceiling_on else rate

    def speed_reference(self, u_ref: float, u: float, U0: float) -> float:
        """The airspeed reference (u' of the law) once retarded: the estimated speed, so
        the elevator alone holds the path, but not below the reference less
        retard_speed_drop; there the law holds that speed again with the throttle (the
        speed loss is the pitch-up a heavy aircraft needs to hold the path: unbounded,
        it ends in a tail strike)."""
        floor = u_ref - self.retard_drop / U0
        self.speed_floor = (self.speed_floor and self.hold_gain > 0.0) or self.at_floor(u <= floor)
        self.speed_error = (floor - u) * U0
        return max(u, floor)

    def at_floor(self, below: bool) -> bool:
        """Whether the floor is reached: the airspeed at or below it (below) for
        flare_speed_floor_persistence_s unbroken (one sample with 0). Row 19 of Table 2 (head
        wind with shear) reached the retard 0.1 m/s under a floor that a step later was 0.2 m/s
        under the airspeed: latched, the speed hold kept 60 kN to touchdown and it landed 30 m
        long (docs/autopilot.md sec. 8.10)."""
        self.floor_time = self.floor_time + self.T if below else 0.0
        return below and self.floor_time >= self.floor_persist - 1.0e-9

    def throttle_rate(self, law_rate: float, lever_above_idle: float = 0.0) -> float:
        """The throttle-rate command: the law's, or toward idle once retarded (the
        actuator limits then stop it at idle) until the speed floor is reached. At the
        floor the law's throttle stays out (its path-error terms ran the MD-11's thrust
        from idle to 240 kN in the final segment, holding it in the air): the lever is
        either held (hold gain 0) or run by a speed hold of its own, a PI law on the
        airspeed below the floor in rate form, hold_gain x d(error)/dt + hold_int_gain x
        error, which thrusts only for the speed (without it a heavy aircraft in a strong
        head wind lost 5-15 m/s at idle and its pitch passed the tail-strike attitude,
        docs/autopilot.md sec. 8.4), up to hold_max above idle or the lever it found there
        if higher; the actuator limits stop it at idle."""
        if not self.retard:
            return min(law_rate, self.flare_advance)
        if self.long_protect and lever_above_idle > self.long_lever:
            return -self.retard_rate
        if not self.speed_floor:
            return -self.retard_rate
        if self.hold_gain <= 0.0:
            return min(law_rate, 0.0)
        e, prev = self.speed_error, self.speed_error_prev
        self.speed_error_prev = e
        if math.isnan(prev):
            # the hold's ceiling: its maximum above idle, or the lever the retard left if
            # that is higher (cut to the ceiling at once, a heavy aircraft still in the
            # pull-up lost the thrust it was flaring on and struck its tail on the path)
            self.hold_top = max(self.hold_max, lever_above_idle)
        de = 0.0 if math.isnan(prev) else (e - prev) / self.T
        rate = self.hold_gain * de + self.hold_int_gain * e
        top = min(self.hold_top, self.long_lever) if self.long_protect else self.hold_top
        return min(rate, (top - lever_above_idle) / self.T)

    def gust_command(self, dHw, W, W_ge=None, gear_height=math.nan):
        """The flare's extra command from the gust feed-forward: gust_ff x (Hw_optimal -
        Hw) W (zero on the steady-wind columns), low-passed with gust_time_constant so
        that the slow part (the ground-effect lift the filter reads as an updraft) passes
        and the turbulence does not. With W_ge (the ground-effect model's lift as the
        equivalent vertical gust, the filter then predicting it) that part is W_ge's, and
        the filter's estimate W enters times turbulence_factor through a low-pass of its own
        (turbulence_time_constant): the lift the model misses, which builds up over seconds.
        The model's part has its own low-pass (ground_effect_time_constant, by default
        gust_time_constant): it has no turbulence in it, and lagged it answers the cushion a
        second late (docs/autopilot.md sec. 8.11); below ge_lag_height of gear_height (the
        estimate) that low-pass's time constant goes linearly to ge_lag_runway at the runway."""
        if self.gust_ff <= 0.0:
            return 0.0
        if W_ge is None:
            u = -self.gust_ff * (dHw @ W)
        else:
            u = -self.gust_ff * (dHw @ W_ge)
            if self.turb_factor != 0.0:
                v = -self.gust_ff * self.turb_factor * (dHw @ W)
                self.turb_lp = _lag(self.turb_lp, v, self.T, self.turb_tau)
        tau = self.gust_tau if W_ge is None else self.ge_tau
        if W_ge is not None and self.ge_lag_height > 0.0 and gear_height < self.ge_lag_height:
            tau = self.ge_lag_runway + (tau - self.ge_lag_runway) * max(gear_height, 0.0) / self.ge_lag_height
        if tau > 0.0:
            self.gust_lp = _lag(self.gust_lp, u, self.T, tau)
            u = self.gust_lp
        return u + self.turb_lp if W_ge is not None else u
