"""What a flight log says: armed and steady-spin windows, spin rate, attitude, thrust, wing lift.

Steps (:func:`analyze_log`):

1. **Armed intervals** from the motor outputs (0 when disarmed): each run of samples with a
   non-zero output, bounded by the disarmed samples around it (the motors were armed at some
   instant between them; at 0.3 Hz the bounds are uncertain by about 3.5 s).
2. **Yaw rate**: the log's yaw-rate column when it has one; otherwise the slope of the
   unwrapped yaw, by a running straight-line fit over +-0.75 s (:func:`rate_from_yaw`). The yaw is unwrapped with the rate as a guide
   (:func:`unwrap_yaw`): each step is taken as the 2 pi branch nearest to rate x dt, so a step
   a little over pi (a jittered sample at 10 rad/s and 4 Hz) is not folded back. When the spin
   per sample approaches pi the branch is ambiguous: a window whose largest step exceeds
   :data:`ALIAS_STEP_RAD` (0.75 pi) is flagged as possibly aliased (the true rate may be
   2 pi / dt - omega).
3. **Steady spin**: in each armed interval, the longest run of consecutive attitude samples
   with |omega| >= ``min_spin_rad_s``, tilt <= ``max_tilt_deg`` and max - min of omega within
   ``band`` of its level; kept when it lasts ``min_window_s``.
4. **Spin rate of a window**: the mean of the yaw-rate column, or the slope of a straight-line
   fit of the unwrapped yaw against time; both are reported when both exist (a cross-check).
5. **Thrust** of each armed motor-output sample in the window through the thrust-stand curve
   (:class:`~airfoil_tool.flight.stand.ThrustCurve`, optionally corrected to the battery
   voltage interpolated at the sample), output channel k driving motor k of the vehicle.
6. **Wing lift** from the vertical force balance (the paper's Sec. "Hardware Hover
   Performance"), per output sample, motors grouped by cant:

       L = m g - cos(roll) cos(pitch) sum_i T_i cos(a_i)

   with the window's mean tilt factor. Uncertainty (1 sigma): the curve's residual s for every
   motor, fully correlated (one calibration), sigma_fit = s sum_i cos(a_i), and the standard
   error of the mean over the window's samples, sigma_spread = std(L_k) / sqrt(n); the two in
   quadrature. One sample in a window has no spread estimate (said in the notes).

:func:`summarize_trials` gives the mean and standard deviation over several windows (trials).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from airfoil_tool.errors import InputError
from airfoil_tool.flight.log import FlightLog, mean_rate_hz
from airfoil_tool.flight.stand import GRAM_FORCE_N, ThrustCurve

#: a spin per attitude sample above this [rad] is flagged as possibly aliased
ALIAS_STEP_RAD = 0.75 * math.pi
#: an altitude change over a window above this [m] is noted (not a level hover)
ALTITUDE_CHANGE_M = 0.3
#: the steady window of the paper's trials [s]
PAPER_WINDOW_S = 10.0
DEFAULT_MIN_SPIN_RAD_S = 1.0
DEFAULT_BAND = 0.10
DEFAULT_MIN_WINDOW_S = 3.0
DEFAULT_MAX_TILT_DEG = 15.0


def wrap_pi(x):
    """Angles wrapped into [-pi, pi)."""
    return (np.asarray(x, float) + math.pi) % (2 * math.pi) - math.pi


def unwrap_yaw(t_s: np.ndarray, yaw_rad: np.ndarray, rate_rad_s: np.ndarray | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
    """Continuous yaw [rad] from wrapped yaw, each step on the 2 pi branch nearest the predicted
    rotation rate x dt.

    The predicted rate is ``rate_rad_s`` (e.g. the log's yaw-rate column) when given, otherwise
    the mean of the last three steps' rates (starting from rest). Returns ``(yaw, ambiguity)``:
    ``ambiguity[k]`` is |step - prediction| / pi of step k (0 at the first sample; near 1 the
    branch was a toss-up). ``rate_rad_s = 0`` everywhere gives :func:`numpy.unwrap`.
    """
    t = np.asarray(t_s, float)
    y = np.asarray(yaw_rad, float)
    n = len(y)
    out = np.empty(n)
    amb = np.zeros(n)
    if n == 0:
        return out, amb
    out[0] = y[0]
    recent: deque = deque(maxlen=3)
    for k in range(1, n):
        dt = t[k] - t[k - 1]
        if rate_rad_s is not None:
            w = 0.5 * (rate_rad_s[k] + rate_rad_s[k - 1])
        else:
            w = sum(recent) / len(recent) if recent else 0.0
        pred = w * dt
        r = float(wrap_pi(y[k] - y[k - 1] - pred))
        step = pred + r
        out[k] = out[k - 1] + step
        amb[k] = abs(r) / math.pi
        if dt > 0:
            recent.append(step / dt)
    return out, amb


def rate_from_yaw(t_s: np.ndarray, yaw_unwrapped: np.ndarray, half_s: float = 0.75) -> np.ndarray:
    """Yaw rate [rad/s]: slope of the least-squares line through the unwrapped yaw within
    +-``half_s`` of each sample (at least its two neighbours), computed with running sums."""
    t = np.asarray(t_s, float)
    y = np.asarray(yaw_unwrapped, float)
    n = len(y)
    if n < 2:
        return np.zeros(n)
    tc = t - t[0]
    i = np.arange(n)
    lo = np.minimum(np.searchsorted(tc, tc - half_s, side="left"), np.maximum(i - 1, 0))
    hi = np.maximum(np.searchsorted(tc, tc + half_s, side="right"), np.minimum(i + 2, n))
    c = lambda a: np.concatenate([[0.0], np.cumsum(a)])  # noqa: E731
    S1, St, Sy, Stt, Sty = c(np.ones(n)), c(tc), c(y), c(tc * tc), c(tc * y)
    m = S1[hi] - S1[lo]
    st, sy = St[hi] - St[lo], Sy[hi] - Sy[lo]
    den = m * (Stt[hi] - Stt[lo]) - st * st
    with np.errstate(invalid="ignore", divide="ignore"):
        w = (m * (Sty[hi] - Sty[lo]) - st * sy) / den
    return np.where(den > 1e-12, w, 0.0)


def armed_intervals(log: FlightLog) -> list[tuple[float, float, int, int]]:
    """``(t_start, t_end, first, last)`` per armed run of motor-output samples: ``first..last``
    are the indices of the run's samples, ``t_start``/``t_end`` the disarmed samples around it
    (the log's first/last attitude time at the ends). No outputs: one interval over the log."""
    ta = log.attitude_t_s
    t_lo, t_hi = (float(ta[0]), float(ta[-1])) if len(ta) else (0.0, 0.0)
    if not log.outputs.size:
        return [(t_lo, t_hi, -1, -1)]
    armed = np.any(np.nan_to_num(log.outputs) > 0, axis=1)
    t = log.output_t_s
    runs = []
    k = 0
    while k < len(armed):
        if not armed[k]:
            k += 1
            continue
        j = k
        while j + 1 < len(armed) and armed[j + 1]:
            j += 1
        start = float(t[k - 1]) if k > 0 else min(t_lo, float(t[k]))
        end = float(t[j + 1]) if j + 1 < len(armed) else max(t_hi, float(t[j]))
        runs.append((start, end, k, j))
        k = j + 1
    return runs


def longest_steady_run(w: np.ndarray, ok: np.ndarray, band: float) -> tuple[int, int]:
    """Indices ``(i, j)`` of the longest run of consecutive samples, all ``ok``, whose max - min
    of ``w`` is at most ``band`` x the run's level (mean of its max and min). ``(0, -1)`` if none.
    Two pointers with monotonic deques: O(n)."""
    best = (0, -1)
    n = len(w)
    i = 0
    mx: deque = deque()
    mn: deque = deque()
    for j in range(n):
        if not ok[j]:
            i = j + 1
            mx.clear()
            mn.clear()
            continue
        while mx and w[mx[-1]] <= w[j]:
            mx.pop()
        mx.append(j)
        while mn and w[mn[-1]] >= w[j]:
            mn.pop()
        mn.append(j)
        while i <= j:
            hi, lo = w[mx[0]], w[mn[0]]
            if hi - lo <= band * abs(0.5 * (hi + lo)):
                break
            i += 1
            while mx and mx[0] < i:
                mx.popleft()
            while mn and mn[0] < i:
                mn.popleft()
        if j - i > best[1] - best[0]:
            best = (i, j)
    return best


@dataclass(frozen=True)
class MotorGroup:
    """Motors of one cant and radius: their mean thrust per motor and vertical share."""
    motors: tuple[int, ...]          # 1-based vehicle motor numbers
    cant_deg: float
    radius_m: float
    command_mean: float
    thrust_per_motor_N: float
    vertical_N: float


@dataclass(frozen=True)
class SpinWindow:
    """One steady-spin window of a log (a trial): spin, attitude, thrust and wing lift.

    Lift quantities are None when the window has no output sample, when a command is outside
    the thrust-stand table (``thrust_error`` says which), or without a stand table/vehicle.
    """
    t_start_s: float
    t_end_s: float
    n_attitude: int
    spin_rate_rad_s: float
    spin_rate_std_rad_s: float
    spin_source: str
    spin_rate_yaw_fit_rad_s: float
    spin_rate_column_rad_s: float | None
    max_step_rad: float
    aliasing: bool
    roll_mean_deg: float
    roll_std_deg: float
    pitch_mean_deg: float
    pitch_std_deg: float
    tilt_max_deg: float
    n_outputs: int
    command_mean: float | None
    command_per_channel: tuple[float, ...]
    voltage_mean_V: float | None
    altitude_change_m: float | None
    vertical_accel_m_s2: float | None
    groups: tuple[MotorGroup, ...] = ()
    motor_thrust_total_N: float | None = None
    motor_thrust_vertical_N: float | None = None
    wing_lift_N: float | None = None
    wing_lift_sigma_N: float | None = None
    wing_lift_sigma_fit_N: float | None = None
    wing_lift_sigma_spread_N: float | None = None
    wing_lift_fraction: float | None = None
    thrust_error: str | None = None
    notes: tuple[str, ...] = ()

    @property
    def duration_s(self) -> float:
        return self.t_end_s - self.t_start_s

    def to_dict(self) -> dict:
        d = {k: getattr(self, k) for k in self.__dataclass_fields__ if k != "groups"}
        d["duration_s"] = self.duration_s
        d["spin_rate_rpm"] = self.spin_rate_rad_s * 30 / math.pi
        d["command_per_channel"] = list(self.command_per_channel)
        d["notes"] = list(self.notes)
        d["groups"] = [g.__dict__ | {"motors": list(g.motors)} for g in self.groups]
        for k in ("motor_thrust_total_N", "motor_thrust_vertical_N", "wing_lift_N", "wing_lift_sigma_N"):
            v = getattr(self, k)
            d[k.replace("_N", "_g")] = None if v is None else v / GRAM_FORCE_N
        return d


@dataclass(frozen=True)
class LogAnalysis:
    """The analysis of one log: its rates, armed intervals, steady-spin windows and notes."""
    name: str
    format: str
    vehicle: str
    mass_kg: float | None
    duration_s: float
    attitude_rate_hz: float
    output_rate_hz: float
    yaw_source: str
    armed: tuple[tuple[float, float], ...]
    windows: tuple[SpinWindow, ...]
    notes: tuple[str, ...] = ()
    yaw_unwrapped_rad: np.ndarray | None = field(default=None, repr=False, compare=False)
    yaw_rate_rad_s: np.ndarray | None = field(default=None, repr=False, compare=False)

    @property
    def best(self) -> SpinWindow | None:
        """The longest window with a lift estimate, else the longest window (None if none)."""
        with_lift = [w for w in self.windows if w.wing_lift_N is not None]
        pool = with_lift or list(self.windows)
        return max(pool, key=lambda w: w.duration_s) if pool else None

    def to_dict(self) -> dict:
        return {"log": self.name, "format": self.format, "vehicle": self.vehicle, "mass_kg": self.mass_kg,
                "duration_s": self.duration_s, "attitude_rate_hz": self.attitude_rate_hz,
                "output_rate_hz": self.output_rate_hz, "yaw_source": self.yaw_source,
                "armed": [list(a) for a in self.armed], "windows": [w.to_dict() for w in self.windows],
                "notes": list(self.notes)}


def _interp_or_nan(t, tp, fp):
    if len(tp) == 0:
        return np.full(np.shape(t), np.nan)
    return np.interp(t, tp, fp)


def _groups(vehicle) -> list[tuple[tuple[int, ...], float, float]]:
    keys: dict = {}
    for i, m in enumerate(vehicle.motors):
        keys.setdefault((round(m.cant_deg, 6), round(m.radius_m, 6)), []).append(i)
    return [(tuple(v), k[0], k[1]) for k, v in keys.items()]


def _lift(log: FlightLog, sel: np.ndarray, tilt_factor: float, vehicle, curve: ThrustCurve) -> dict:
    """Thrust and lift of the output samples ``sel`` (see the module docstring, step 6)."""
    cmd = log.outputs[sel]
    n_mot = len(vehicle.motors)
    if cmd.shape[1] != n_mot:
        raise InputError(f"the log has {cmd.shape[1]} output channels and the vehicle {n_mot} motors",
                         field="vehicle")
    volts = _interp_or_nan(log.output_t_s[sel], log.voltage_t_s, log.voltage_V)
    thrust = np.empty_like(cmd)
    for k in range(n_mot):
        thrust[:, k] = curve.thrust(cmd[:, k], volts, what=f"command of {log.output_names[k]}")
    cos_a = np.array([math.cos(math.radians(m.cant_deg)) for m in vehicle.motors])
    vertical = tilt_factor * thrust @ cos_a
    W = vehicle.mass_kg * vehicle.gravity_m_s2
    lift = W - vertical
    n = len(lift)
    vf = np.mean(np.atleast_1d(curve.voltage_factor(volts)))
    sigma_fit = curve.residual_N * curve.scale * vf * tilt_factor * float(cos_a.sum())
    sigma_spread = float(np.std(lift, ddof=1) / math.sqrt(n)) if n >= 2 else None
    sigma = math.hypot(sigma_fit, sigma_spread or 0.0)
    groups = tuple(MotorGroup(tuple(i + 1 for i in idx), cant, radius, float(cmd[:, list(idx)].mean()),
                              float(thrust[:, list(idx)].mean()),
                              float(tilt_factor * (thrust[:, list(idx)] @ cos_a[list(idx)]).mean()))
                   for idx, cant, radius in _groups(vehicle))
    return {"groups": groups, "motor_thrust_total_N": float(thrust.sum(axis=1).mean()),
            "motor_thrust_vertical_N": float(vertical.mean()), "wing_lift_N": float(lift.mean()),
            "wing_lift_sigma_N": sigma, "wing_lift_sigma_fit_N": sigma_fit,
            "wing_lift_sigma_spread_N": sigma_spread, "wing_lift_fraction": float(lift.mean() / W)}


def _window(log, i, j, yaw_u, amb, rate, has_col, vehicle, curve) -> SpinWindow:
    t = log.attitude_t_s
    ts, te = float(t[i]), float(t[j])
    sl = slice(i, j + 1)
    notes = []
    fit = np.polyfit(t[sl], yaw_u[sl], 1)[0] if j - i >= 1 else float("nan")
    col = float(np.mean(log.yaw_rate_rad_s[sl])) if has_col else None
    spin = col if has_col else float(fit)
    steps = np.abs(np.diff(yaw_u[sl]))
    max_step = float(steps.max()) if len(steps) else 0.0
    aliasing = bool(max_step > ALIAS_STEP_RAD or (len(amb[sl]) and amb[i + 1:j + 1].max(initial=0) > 0.75))
    if aliasing:
        notes.append(f"spin per attitude sample up to {max_step:.2f} rad ({max_step / math.pi:.2f} pi): "
                     "the unwrapped yaw may be aliased" + ("; the yaw-rate column is used" if has_col else ""))
    if has_col and math.isfinite(fit) and abs(col) > 0 and abs(fit - col) > 0.02 * abs(col):
        notes.append(f"yaw-rate column {col:.3f} and unwrapped yaw {fit:.3f} rad/s differ by "
                     f"{100 * abs(fit - col) / abs(col):.1f} %")
    roll, pitch = np.degrees(log.roll_rad[sl]), np.degrees(log.pitch_rad[sl])
    tilt = np.degrees(np.arccos(np.clip(np.cos(log.roll_rad[sl]) * np.cos(log.pitch_rad[sl]), -1, 1)))
    tilt_factor = float(np.mean(np.cos(log.roll_rad[sl]) * np.cos(log.pitch_rad[sl])))
    if te - ts < PAPER_WINDOW_S:
        notes.append(f"window {te - ts:.1f} s, shorter than the paper's {PAPER_WINDOW_S:g} s")
    sel = np.zeros(0, dtype=int)
    per_chan: tuple[float, ...] = ()
    cmd_mean = None
    if log.outputs.size:
        armed = np.any(np.nan_to_num(log.outputs) > 0, axis=1)
        sel = np.nonzero((log.output_t_s >= ts) & (log.output_t_s <= te) & armed)[0]
        if len(sel):
            c = log.outputs[sel]
            per_chan = tuple(float(x) for x in c.mean(axis=0))
            cmd_mean = float(c.mean())
    volts = None
    if len(log.voltage_V):
        inside = (log.voltage_t_s >= ts) & (log.voltage_t_s <= te)
        volts = float(log.voltage_V[inside].mean()) if inside.any() else \
            float(np.interp(0.5 * (ts + te), log.voltage_t_s, log.voltage_V))
    dz = accel = None
    if len(log.altitude_m) >= 2:
        za = _interp_or_nan(np.array([ts, te]), log.altitude_t_s, log.altitude_m)
        dz = float(za[1] - za[0])
        inside = (log.altitude_t_s >= ts) & (log.altitude_t_s <= te) & np.isfinite(log.altitude_m)
        if inside.sum() >= 3:
            accel = float(2 * np.polyfit(log.altitude_t_s[inside], log.altitude_m[inside], 2)[0])
    kw: dict = {}
    err = None
    if not len(sel):
        err = "no motor-output sample in the window"
    elif curve is None or vehicle is None:
        err = "no thrust-stand table" if curve is None else "no vehicle"
    else:
        try:
            kw = _lift(log, sel, tilt_factor, vehicle, curve)
        except InputError as e:
            if e.field == "vehicle":
                raise
            err = e.message
    if len(sel) == 1 and not err:
        notes.append("one motor-output sample in the window: no spread estimate (uncertainty from the fit only)")
    if dz is not None and abs(dz) > ALTITUDE_CHANGE_M:
        notes.append(f"altitude changed by {dz:+.2f} m over the window: not a level hover")
    if accel is not None and vehicle is not None and abs(accel) > 0.05:
        notes.append(f"mean vertical acceleration {accel:+.2f} m/s^2 from the altitude (m a = "
                     f"{vehicle.mass_kg * accel:+.2f} N not in the balance)")
    return SpinWindow(
        t_start_s=ts, t_end_s=te, n_attitude=j - i + 1, spin_rate_rad_s=float(spin),
        spin_rate_std_rad_s=float(np.std(rate[sl])), spin_source="yaw-rate column" if has_col else "unwrapped yaw",
        spin_rate_yaw_fit_rad_s=float(fit), spin_rate_column_rad_s=col, max_step_rad=max_step,
        aliasing=aliasing, roll_mean_deg=float(roll.mean()), roll_std_deg=float(roll.std()),
        pitch_mean_deg=float(pitch.mean()), pitch_std_deg=float(pitch.std()), tilt_max_deg=float(tilt.max()),
        n_outputs=int(len(sel)), command_mean=cmd_mean, command_per_channel=per_chan, voltage_mean_V=volts,
        altitude_change_m=dz, vertical_accel_m_s2=accel, thrust_error=err, notes=tuple(notes), **kw)


def analyze_log(log: FlightLog, vehicle=None, curve: ThrustCurve | None = None, *,
                min_spin_rad_s: float = DEFAULT_MIN_SPIN_RAD_S, band: float = DEFAULT_BAND,
                min_window_s: float = DEFAULT_MIN_WINDOW_S,
                max_tilt_deg: float = DEFAULT_MAX_TILT_DEG) -> LogAnalysis:
    """The :class:`LogAnalysis` of ``log`` (see the module docstring).

    ``vehicle`` (a :class:`~airfoil_tool.sim.vehicle.Vehicle`: mass, gravity, motor cants) and
    ``curve`` are needed for thrust and lift; without them the windows carry spin and attitude
    only. Output channel k of the log drives motor k of the vehicle.
    """
    for name, v, lo in (("min_spin_rad_s", min_spin_rad_s, 0.0), ("min_window_s", min_window_s, 0.0)):
        if not (math.isfinite(v) and v > lo):
            raise InputError(f"{v!r} must be a finite number > 0", field=name)
    if not (math.isfinite(band) and 0 < band < 1):
        raise InputError(f"{band!r} must be a fraction in (0, 1)", field="band")
    if not (math.isfinite(max_tilt_deg) and 0 < max_tilt_deg <= 90):
        raise InputError(f"{max_tilt_deg!r} deg must be in (0, 90]", field="max_tilt_deg")
    if vehicle is not None and log.outputs.size and log.n_channels != len(vehicle.motors):
        raise InputError(f"{log.name}: {log.n_channels} output channels ({', '.join(log.output_names)}) and "
                         f"{len(vehicle.motors)} motors on vehicle '{vehicle.name}'", field="vehicle")
    t = log.attitude_t_s
    has_col = log.yaw_rate_rad_s is not None
    yaw_u, amb = unwrap_yaw(t, log.yaw_rad, log.yaw_rate_rad_s if has_col else None)
    rate = log.yaw_rate_rad_s if has_col else rate_from_yaw(t, yaw_u)
    tilt = np.degrees(np.arccos(np.clip(np.cos(log.roll_rad) * np.cos(log.pitch_rad), -1, 1)))
    ok_all = (np.abs(rate) >= min_spin_rad_s) & (tilt <= max_tilt_deg)
    notes = list(log.notes)
    armed = armed_intervals(log)
    if not log.outputs.size:
        notes.append("no motor outputs: the whole log is searched for steady spin")
    elif not any(a[2] >= 0 for a in armed):
        notes.append("never armed (all motor outputs 0)")
    windows = []
    for start, end, _, _ in armed:
        inside = (t >= start) & (t <= end)
        i, j = longest_steady_run(rate, ok_all & inside, band)
        if j < i:
            continue
        if t[j] - t[i] < min_window_s:
            notes.append(f"armed {start:.1f}..{end:.1f} s: longest steady spin {t[j] - t[i]:.1f} s at "
                         f"{np.mean(rate[i:j + 1]):.2f} rad/s, shorter than {min_window_s:g} s")
            continue
        windows.append(_window(log, i, j, yaw_u, amb, rate, has_col, vehicle, curve))
    if not windows and armed and log.outputs.size and any(a[2] >= 0 for a in armed):
        peak = float(np.max(np.abs(rate))) if len(rate) else 0.0
        notes.append(f"no steady spin of at least {min_spin_rad_s:g} rad/s for {min_window_s:g} s "
                     f"(peak |yaw rate| {peak:.2f} rad/s)")
    return LogAnalysis(
        name=log.name, format=log.format, vehicle=vehicle.name if vehicle is not None else "",
        mass_kg=vehicle.mass_kg if vehicle is not None else None, duration_s=log.duration_s,
        attitude_rate_hz=mean_rate_hz(t), output_rate_hz=mean_rate_hz(log.output_t_s),
        yaw_source="yaw-rate column" if has_col else "unwrapped yaw",
        armed=tuple((a[0], a[1]) for a in armed if a[2] >= 0), windows=tuple(windows), notes=tuple(notes),
        yaw_unwrapped_rad=yaw_u, yaw_rate_rad_s=np.asarray(rate))


@dataclass(frozen=True)
class TrialSummary:
    """Mean and sample standard deviation (ddof 1; None for one trial) over trials (windows with a
    lift estimate; spin over every window)."""
    n_windows: int
    n_lift: int
    spin_rate_mean_rad_s: float | None
    spin_rate_std_rad_s: float | None
    command_mean: float | None
    command_std: float | None
    motor_thrust_mean_N: float | None
    motor_thrust_std_N: float | None
    wing_lift_mean_N: float | None
    wing_lift_std_N: float | None

    def to_dict(self) -> dict:
        d = dict(self.__dict__)
        for k in ("motor_thrust_mean_N", "motor_thrust_std_N", "wing_lift_mean_N", "wing_lift_std_N"):
            d[k.replace("_N", "_g")] = None if d[k] is None else d[k] / GRAM_FORCE_N
        return d


def summarize_trials(windows) -> TrialSummary:
    """The :class:`TrialSummary` of the windows (trials) given."""
    ws = list(windows)
    lifted = [w for w in ws if w.wing_lift_N is not None]

    def ms(vals):
        v = [x for x in vals if x is not None and math.isfinite(x)]
        if not v:
            return None, None
        return float(np.mean(v)), (float(np.std(v, ddof=1)) if len(v) >= 2 else None)

    s = ms([abs(w.spin_rate_rad_s) for w in ws])
    c = ms([w.command_mean for w in lifted])
    t = ms([w.motor_thrust_total_N for w in lifted])
    lift = ms([w.wing_lift_N for w in lifted])
    return TrialSummary(len(ws), len(lifted), *s, *c, *t, *lift)
