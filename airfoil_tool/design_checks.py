"""Design-point checks: does the flown design meet the point it was designed for?

The simulator's checks (:mod:`airfoil_tool.sim.checks`) judge a hover on its own (settled, spin
band, altitude, thrust limits). These judge the design chain: the wing is designed at a spin rate
omega_d (pitch built from the inflow there, Sec. "Wing Planform Design for Spinning Hover") and
then flown on the vehicle (Sec. "MuJoCo Simulation"), which settles where the motor yaw torque
balances the wing drag torque. The design is consistent only when the two agree:

===============  ==============================================================================
design_spin      |omega_flown - omega_d| / omega_d <= ``[checks] spin_tolerance``
design_lift      |L_flown - L_built| / L_built <= ``[checks] lift_tolerance``; L_built is the
                 planform's as-built BEM thrust of all wings at omega_d (pitch held,
                 ``totals["as_built"]``), L_flown the simulated steady wing lift
design_alpha     max over stations of |alpha_built - alpha_design| <= ``[checks]
                 alpha_tolerance_deg`` [deg]; alpha_built is the angle of attack the built wing
                 meets at omega_d (``alpha_built_deg`` of the wing table). Stations limited by the
                 twist rule (``[planform] twist_limit_F``) hold their pitch instead of alpha* and
                 are left out unless ``[checks] alpha_twist_limited``; the check says how far
                 below alpha* they fly
spin_match       the spin-matching loop converged (or stopped on a cycle and kept the better of
                 the two designs); fails when it ran out of passes, or when the kept design, matched
                 by its trim, flies more than the loop's tolerance away from its trimmed spin rate
===============  ==============================================================================

Each check is a :class:`DesignCheck` with its number, limit and one sentence that says what was
compared and, when it fails, why. Nothing here prints or writes.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Sequence

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from airfoil_tool.planform import Planform


@dataclass(frozen=True)
class Tolerances:
    """The limits of the design-point checks (the ``[checks]`` section of a design file).

    spin: relative spin-rate difference [-]; lift: relative wing-lift difference [-];
    alpha_deg: angle-of-attack difference [deg]; alpha_twist_limited: also check the
    twist-limited stations.
    """

    spin: float = 0.02
    lift: float = 0.05
    alpha_deg: float = 0.5
    alpha_twist_limited: bool = False

    @classmethod
    def from_config(cls, checks: dict) -> "Tolerances":
        """From the ``[checks]`` section of a :class:`~airfoil_tool.designcfg.DesignConfig`."""
        return cls(spin=float(checks["spin_tolerance"]), lift=float(checks["lift_tolerance"]),
                   alpha_deg=float(checks["alpha_tolerance_deg"]),
                   alpha_twist_limited=bool(checks["alpha_twist_limited"]))


@dataclass(frozen=True)
class DesignCheck:
    """One design-point check: ``value`` against ``limit`` (both in ``unit``; ``"-"`` is a
    relative difference), ``key`` the design-file key of the limit, ``text`` what was compared."""

    name: str
    ok: bool
    value: float
    limit: float
    unit: str
    key: str
    text: str

    def to_dict(self) -> dict:
        return asdict(self)


#: how a spin-matching pass found the spin rate its wing reaches: solved by the trim
#: (:func:`airfoil_tool.trim.trim`, the torque balance without time stepping) or flown (the time-stepped
#: simulation, :func:`airfoil_tool.sim.run.simulate`)
SPIN_METHODS = ("trim", "flight")


@dataclass(frozen=True)
class SpinPass:
    """One pass of the spin-matching loop: the wing designed at ``design_omega_rad_s`` reaches
    ``reached_omega_rad_s`` on the vehicle [rad/s], where the motor yaw torque balances its drag
    torque; ``method`` says how that rate was found (:data:`SPIN_METHODS`: ``trim``, the equilibrium
    solved directly, or ``flight``, the steady state of a flight) and ``reason`` why a pass was
    flown rather than trimmed (empty for a trimmed pass)."""

    design_omega_rad_s: float
    reached_omega_rad_s: float
    method: str = "trim"
    reason: str = ""

    @property
    def residual_rad_s(self) -> float:
        """reached - design [rad/s]."""
        return self.reached_omega_rad_s - self.design_omega_rad_s

    @property
    def verb(self) -> str:
        """``trimmed at`` or ``flies at``: how the pass met its spin rate, for sentences."""
        return "trimmed at" if self.method == "trim" else "flies at"


#: outcomes of the spin-matching loop
SPIN_MATCH_STATUS = ("converged", "cycle", "not converged")


@dataclass(frozen=True)
class SpinMatch:
    """The spin-matching loop: its passes, the one whose design is kept, and how it ended.

    ``status``: ``converged`` (a pass reaches a spin rate within ``tol_rad_s`` of its design spin),
    ``cycle`` (the reached spin jumps across the design spin between two designs closer than
    ``tol_rad_s``: no design reaches its own spin rate, the loop would alternate between them, and
    the one with the smaller difference is kept) or ``not converged`` (``max_passes`` used up; the
    pass with the smallest difference is kept). ``flown_omega_rad_s``: the steady spin of the kept
    design's own flight [rad/s] (the time-stepped run the design-point checks judge), None until it
    has flown; for a trimmed pass it is the second, independent measure of the pass's spin rate.
    """

    passes: tuple[SpinPass, ...]
    kept: int
    status: str
    tol_rad_s: float
    max_passes: int
    partner: int | None = None     # the other design of a cycle
    flown_omega_rad_s: float | None = None

    @property
    def converged(self) -> bool:
        """True unless the loop ran out of passes."""
        return self.status != "not converged"

    @property
    def kept_pass(self) -> SpinPass:
        return self.passes[self.kept]

    @property
    def methods(self) -> str:
        """How the passes met their spin rates, in words: ``trim``, ``flight`` or ``trim and flight``."""
        used = [m for m in SPIN_METHODS if any(p.method == m for p in self.passes)]
        return " and ".join(used)

    def describe(self) -> str:
        """One sentence: how the loop ended and which pass it kept (and, once it has flown, where
        the kept design's flight settles)."""
        k = self.passes[self.kept]
        keep = (f"pass {self.kept + 1}: designed at {k.design_omega_rad_s:.3f} rad/s, {k.verb} "
                f"{k.reached_omega_rad_s:.3f} rad/s")
        if self.flown_omega_rad_s is not None and k.method != "flight":
            keep += f", flown at {self.flown_omega_rad_s:.3f} rad/s"
        n = len(self.passes)
        if self.status == "converged":
            return (f"converged in {n} pass{'es' if n > 1 else ''} (reached and design spin within "
                    f"{self.tol_rad_s:g} rad/s, by {self.methods}); kept {keep}")
        if self.status == "cycle":
            o = self.passes[self.partner] if self.partner is not None else k
            return (f"stopped on a cycle after {n} passes: the reached spin jumps across the design "
                    f"spin between the designs at {min(k.design_omega_rad_s, o.design_omega_rad_s):.3f} and "
                    f"{max(k.design_omega_rad_s, o.design_omega_rad_s):.3f} rad/s (the foil chosen at "
                    f"some stations changes there), so no design reaches its own spin rate; kept the "
                    f"better of the two, {keep} ({k.residual_rad_s:+.3f} against "
                    f"{o.residual_rad_s:+.3f} rad/s)")
        return (f"did not converge in {n} passes (reached and design spin still differ by more than "
                f"{self.tol_rad_s:g} rad/s, by {self.methods}); kept the closest, {keep}")

    def to_dict(self) -> dict:
        return {"status": self.status, "kept_pass": self.kept + 1, "tol_rad_s": self.tol_rad_s,
                "passes": [{"design_omega_rad_s": p.design_omega_rad_s,
                            "reached_omega_rad_s": p.reached_omega_rad_s, "method": p.method,
                            "reason": p.reason} for p in self.passes],
                "flown_omega_rad_s": self.flown_omega_rad_s,
                "text": self.describe()}


def _rel(a: float, b: float) -> float:
    return (a - b) / b if b else float("nan")


def built_lift_N(pf: "Planform") -> float:
    """The planform's as-built wing lift [N] (BEM thrust of all wings, pitch held, at the design
    spin rate); the design (alpha-held) thrust when no station is twist-limited."""
    ab = pf.totals.get("as_built")
    return float(ab["thrust_N"]) if ab else float(pf.totals["thrust_N"])


def design_point_checks(pf: "Planform", flown_steady: dict, tol: Tolerances,
                        spin_match: SpinMatch | None = None, *, flown_label: str = "flown",
                        open_chain_hint: str = "") -> tuple[DesignCheck, ...]:
    """The design-point checks of the module docstring.

    pf: the designed :class:`~airfoil_tool.planform.Planform`; flown_steady: the ``steady`` dict
    of the simulation that flies it (:attr:`airfoil_tool.sim.run.SimResult.steady`);
    spin_match: the loop, when it ran; flown_label: the run's name in the texts;
    open_chain_hint: appended to a failed spin check when the loop did not run (how to run it).
    """
    out: list[DesignCheck] = []
    om_d = float(pf.totals["omega_rad_s"])
    om_f = float(flown_steady["yaw_rate_rad_s"])
    d = _rel(om_f, om_d)
    ok = abs(d) <= tol.spin
    text = (f"{flown_label} spins at {om_f:.3f} rad/s, the wing is designed at {om_d:.3f} rad/s: "
            f"{100 * d:+.1f} % (tolerance {100 * tol.spin:g} %)")
    if not ok:
        if spin_match is None:
            text += ("; the wing was designed at a given spin rate and never flown there: motor yaw "
                     "torque balances its drag torque at another spin rate" + open_chain_hint)
        else:
            text += f"; the spin-matching loop {spin_match.describe()}"
    out.append(DesignCheck("design_spin", ok, d, tol.spin, "-", "[checks] spin_tolerance", text))

    lb = built_lift_N(pf)
    lf = float(flown_steady["wing_lift_N"])
    d = _rel(lf, lb)
    ok = abs(d) <= tol.lift
    text = (f"{flown_label} wings lift {lf:.3f} N, the planform as built {lb:.3f} N at "
            f"{om_d:.3f} rad/s: {100 * d:+.1f} % (tolerance {100 * tol.lift:g} %)")
    if not ok:
        spin_d = _rel(om_f, om_d)
        text += (f"; lift goes with the spin rate squared, and the flown spin differs by "
                 f"{100 * spin_d:+.1f} % ({100 * ((1 + spin_d) ** 2 - 1):+.1f} % in lift)"
                 if abs(spin_d) > tol.spin else
                 "; at nearly the design spin rate, so the flown blade elements (count, interpolated "
                 "pitch, axial velocity) load the wing differently from the planform's stations")
    out.append(DesignCheck("design_lift", ok, d, tol.lift, "-", "[checks] lift_tolerance", text))

    out.append(_alpha_check(pf, tol))
    if spin_match is not None:
        out.append(_spin_match_check(spin_match))
    return tuple(out)


def _spin_match_check(m: SpinMatch) -> DesignCheck:
    """The loop converged, and a kept design matched by its trim flies where it trimmed (within the
    loop's tolerance): else the trim did not stand in for the flight and the match is not real."""
    text = "spin-matching loop " + m.describe()
    k = m.kept_pass
    off = (m.flown_omega_rad_s - k.reached_omega_rad_s
           if k.method == "trim" and m.flown_omega_rad_s is not None else 0.0)
    agrees = abs(off) <= m.tol_rad_s
    if not agrees:
        text += (f"; but the kept design's flight settles {off:+.3f} rad/s from its trim, more than "
                 f"{m.tol_rad_s:g} rad/s, so the trim does not stand in for this vehicle's flight and "
                 "the kept design does not fly at its matched spin rate")
    return DesignCheck("spin_match", m.converged and agrees, float(len(m.passes)), float(m.max_passes),
                       "passes", "[planform] match_spin", text)


def _alpha_check(pf: "Planform", tol: Tolerances) -> DesignCheck:
    t = pf.table
    r = np.asarray(t["r_m"], dtype=float)
    a = np.asarray(t["alpha_deg"], dtype=float)
    ab = np.asarray(t["alpha_built_deg"], dtype=float) if "alpha_built_deg" in t.columns else np.full(r.size, np.nan)
    lim = (np.asarray(t["twist_limited"], dtype=bool) if "twist_limited" in t.columns else np.zeros(r.size, bool))
    diff = ab - a
    held = ~lim if not tol.alpha_twist_limited else np.ones(r.size, bool)
    key = "[checks] alpha_tolerance_deg"
    if not np.isfinite(diff).all():
        return DesignCheck("design_alpha", False, float("nan"), tol.alpha_deg, "deg", key,
                           "the planform has no as-built solution, so the angle of attack the built "
                           "wing meets is unknown")
    if held.any():
        i = int(np.argmax(np.where(held, np.abs(diff), -1.0)))
        worst = float(abs(diff[i]))
    else:
        i, worst = 0, 0.0
    ok = worst <= tol.alpha_deg
    n = int(held.sum())
    text = (f"as built, the {n} station{'s' if n != 1 else ''} "
            f"{'checked' if tol.alpha_twist_limited else 'that hold alpha*'} meet their design alpha "
            f"within {worst:.3f} deg (tolerance {tol.alpha_deg:g} deg)")
    if not ok:
        text += (f"; the worst is r = {r[i]:.4g} m: designed for {a[i]:.2f} deg, meets "
                 f"{ab[i]:.2f} deg")
    if lim.any() and not tol.alpha_twist_limited:
        dl = diff[lim]
        text += (f"; the {int(lim.sum())} twist-limited stations (r = {_span(r[lim])} m) hold their "
                 f"pitch instead and fly {_deg_span(-dl)} deg below alpha* by the twist rule "
                 "([planform] twist_limit_F; [checks] alpha_twist_limited = true checks them too)")
    return DesignCheck("design_alpha", ok, worst, tol.alpha_deg, "deg", key, text)


def _span(xs: Sequence[float]) -> str:
    xs = sorted(float(x) for x in xs)
    return ", ".join(f"{x:.4g}" for x in xs)


def _deg_span(xs) -> str:
    xs = [float(x) for x in xs if math.isfinite(float(x))]
    if not xs:
        return "-"
    lo, hi = min(xs), max(xs)
    return f"{lo:.1f}" if abs(hi - lo) < 0.05 else f"{lo:.1f} to {hi:.1f}"
