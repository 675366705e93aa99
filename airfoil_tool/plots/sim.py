"""Simulation figures (the paper's Figs. torque balance, lift budget, state convergence and power
budget).

:func:`write_figures` writes the four figures of one run (``airfoil simulate --plots DIR``);
:func:`plot_runs` draws several runs on shared axes (spin rate, altitude, wing lift, torques,
electrical power against time, and the steady power budget), the comparison of a design's runs.
Units are written ``[unit]``. Files are written atomically and never overwrite without ``force``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping

import numpy as np

from airfoil_tool.errors import InputError
from airfoil_tool.plots.layout import Margins

FIGURES = ("sim_torque.png", "sim_lift.png", "sim_convergence.png", "sim_power.png")


#: margins of the runs figure: y tick labels of up to 6 characters beside the y labels, the torque
#: panel's time label and the next row's titles between the rows, two-line run names under the bars
RUNS_MARGINS = Margins(left_in=0.85, right_in=0.2, bottom_in=0.62, top_in=0.7, wspace_in=0.85, hspace_in=0.85)


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def write_figures(res, vehicle, folder, force: bool = False) -> list[Path]:
    """Write the four figures of a :class:`~airfoil_tool.sim.run.SimResult` into ``folder``."""
    from airfoil_tool.fileio import atomic_path
    from airfoil_tool.plots.figures import write_figure

    plt = _pyplot()
    folder = Path(folder)
    try:
        folder.mkdir(exist_ok=True)
    except FileNotFoundError:
        raise InputError("its parent folder does not exist (missing folders are not created)",
                         path=folder) from None
    except OSError as e:
        from airfoil_tool.fileio import os_problem

        raise os_problem(e, folder, "cannot make the folder") from None
    h = res.records
    t = np.asarray(h["t_s"])
    s = res.steady
    title = f"{res.vehicle}, aero {res.aero}"
    figs = []

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t, h["motor_yaw_torque_Nm"], label="motor yaw torque", lw=2)
    ax.plot(t, h["motor_yaw_canted_Nm"], "--", label="  canted-thrust part")
    ax.plot(t, h["motor_yaw_reaction_Nm"], ":", label="  propeller reaction part")
    ax.plot(t, h["wing_drag_torque_Nm"], label="wing drag torque", lw=2)
    ax.plot(t, h["residual_torque_Nm"], color="0.5", lw=1, label="residual (motor - wing)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("torque about z [N m]")
    ax.set_title(f"Torque balance ({title}): motor {s['motor_yaw_torque_Nm']:.3f}, "
                 f"wing {s['wing_drag_torque_Nm']:.3f} N m", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    figs.append((fig, "sim_torque.png"))

    fig, ax = plt.subplots(figsize=(7, 4))
    lift = np.asarray(h["wing_lift_N"])
    mot = np.asarray(h["motor_thrust_vertical_N"])
    ax.stackplot(t, lift, mot, labels=["wing lift", "motor thrust (vertical)"], alpha=0.8)
    ax.axhline(vehicle.weight_N, color="k", ls="--", lw=1, label=f"weight {vehicle.weight_N:.2f} N")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("vertical force [N]")
    ax.set_title(f"Vertical forces ({title}): wings {s['wing_lift_N']:.2f} N "
                 f"({100 * s['wing_lift_fraction']:.1f} % of weight)", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    figs.append((fig, "sim_lift.png"))

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    a1.plot(t, h["yaw_rate_rad_s"])
    a1.axhline(s["yaw_rate_rad_s"], color="0.5", ls=":", lw=1)
    a1.set_ylabel("yaw rate [rad/s]")
    a1.grid(alpha=0.3)
    a1.set_title(f"Convergence ({title}): {s['yaw_rate_rad_s']:.2f} rad/s, "
                 f"{s['altitude_m']:.3f} m", fontsize=9)
    a2.plot(t, h["z_m"], label="altitude")
    a2.axhline(vehicle.control.target_altitude_m, color="k", ls="--", lw=1, label="target")
    a2.set_xlabel("time [s]")
    a2.set_ylabel("altitude [m]")
    a2.grid(alpha=0.3)
    a2.legend(fontsize=8)
    figs.append((fig, "sim_convergence.png"))

    p = s["power"]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.bar(["spinning"], [p["thrust_W"]], label="P_thrust")
    ax.bar(["spinning"], [p["yaw_W"]], bottom=[p["thrust_W"]], label="P_yaw")
    ax.bar(["motor-only baseline"], [p["baseline_W"]], color="0.6", label="P_baseline")
    ax.text(0, p["total_W"], f"{p['total_W']:.1f} W\n(P_wing {p['wing_W']:.1f} W inside P_yaw)",
            ha="center", va="bottom", fontsize=8)
    ax.text(1, p["baseline_W"], f"{p['baseline_W']:.1f} W", ha="center", va="bottom", fontsize=8)
    ax.set_ylabel("electrical power [W]")
    ax.set_title(f"Power budget ({title}): {100 * p['reduction']:.1f} % reduction", fontsize=9)
    ax.set_ylim(0, 1.2 * max(p["baseline_W"], p["total_W"]))
    ax.legend(fontsize=8)
    figs.append((fig, "sim_power.png"))

    out = []
    try:
        for fig, name in figs:
            fig.tight_layout()
            path = folder / name
            with atomic_path(path, force) as tmp:
                write_figure(fig, tmp, path.suffix, dpi=110)
            out.append(path)
    finally:
        for fig, _ in figs:
            plt.close(fig)
    return out


def power_history(res, vehicle) -> np.ndarray:
    """Electrical power [W] at every record of ``res.records``: the paper's budget
    (:func:`airfoil_tool.sim.power.power_terms`) of the instantaneous thrust, torques and spin."""
    from airfoil_tool.sim.power import power_terms

    h = res.records
    cols = [np.asarray(h[c], dtype=float) for c in ("motor_thrust_total_N", "motor_yaw_torque_Nm",
                                           "wing_drag_torque_Nm", "yaw_rate_rad_s")]
    return power_terms(*cols, vehicle.prop_area_m2, vehicle.air.rho_kg_m3, vehicle.motor_efficiency)["total_W"]


def plot_runs(results: Mapping[str, object], vehicle, path, force: bool = False,
              design_omega_rad_s: float | None = None, title: str | None = None) -> Path:
    """The runs of ``results`` (label -> SimResult) of one ``vehicle`` on shared axes.

    Panels: spin rate [rad/s] (with ``design_omega_rad_s``, the wing's design spin rate, when
    given), altitude [m] with its target, wing lift [N] with the weight, motor yaw torque and wing
    drag torque [N m], electrical power [W] with the motor-only baseline, all against time [s];
    and the steady power budget per run (P_thrust + P_yaw against the baseline). Each run has one
    colour (:func:`airfoil_tool.plots.palette.run_color`) in every panel. Each time series is drawn
    thinned to what a panel shows (:func:`airfoil_tool.plots.series.thin_line`: ends and extremes
    kept); the layout is fixed (:data:`RUNS_MARGINS`).
    """
    from airfoil_tool.plots.figures import check_figure_path, save_figure
    from airfoil_tool.plots.layout import fig_y, fixed_subplots, share_time_axes
    from airfoil_tool.plots.palette import run_color
    from airfoil_tool.plots.series import thin_line

    check_figure_path(path, force)
    _pyplot()
    fig, axs = fixed_subplots(3, 2, figsize=(12.0, 10.5), margins=RUNS_MARGINS)
    (a_w, a_z), (a_l, a_q), (a_p, a_b) = axs
    share_time_axes(a_p, a_w, a_l)        # one time axis per column, labelled under its last panel
    share_time_axes(a_q, a_z)
    labels = list(results)
    for i, label in enumerate(labels):
        r = results[label]
        h = r.records
        t = np.asarray(h["t_s"])
        s = r.steady
        col = run_color(label, i)
        a_w.plot(*thin_line(t, h["yaw_rate_rad_s"]), color=col, lw=1.6,
                 label=f"{label}: {s['yaw_rate_rad_s']:.3f} rad/s")
        a_z.plot(*thin_line(t, h["z_m"]), color=col, lw=1.6, label=f"{label}: {s['altitude_m']:.3f} m")
        a_l.plot(*thin_line(t, h["wing_lift_N"]), color=col, lw=1.6, label=f"{label}: {s['wing_lift_N']:.2f} N")
        a_q.plot(*thin_line(t, h["motor_yaw_torque_Nm"]), color=col, lw=1.6)
        a_q.plot(*thin_line(t, h["wing_drag_torque_Nm"]), color=col, lw=1.0, ls="--")
        a_p.plot(*thin_line(t, power_history(r, vehicle)), color=col, lw=1.6,
                 label=f"{label}: {s['power']['total_W']:.1f} W")
        p = s["power"]
        a_b.bar([i], [p["thrust_W"]], color=col, alpha=0.9)
        a_b.bar([i], [p["yaw_W"]], bottom=[p["thrust_W"]], color=col, alpha=0.45, hatch="//",
                edgecolor="white")
        a_b.text(i, p["total_W"], f"{p['total_W']:.1f} W\n-{100 * p['reduction']:.1f} %", ha="center",
                 va="bottom", fontsize=8)
    first = next(iter(results.values()), None)
    if first is not None:
        base = first.steady["power"]["baseline_W"]
        a_p.axhline(base, color="0.4", ls=":", lw=1, label=f"motor-only baseline {base:.1f} W")
        a_b.axhline(base, color="0.4", ls=":", lw=1, label=f"motor-only baseline {base:.1f} W")
    if design_omega_rad_s is not None:
        a_w.axhline(design_omega_rad_s, color="k", ls="--", lw=0.9,
                    label=f"design spin rate {design_omega_rad_s:.3f} rad/s")
    a_z.axhline(vehicle.control.target_altitude_m, color="k", ls="--", lw=0.9,
                label=f"target {vehicle.control.target_altitude_m:g} m")
    a_l.axhline(vehicle.weight_N, color="k", ls="--", lw=0.9, label=f"weight {vehicle.weight_N:.2f} N")
    a_q.plot([], [], color="0.3", lw=1.6, label="motor yaw torque")
    a_q.plot([], [], color="0.3", lw=1.0, ls="--", label="wing drag torque")
    a_w.set(ylabel="spin rate [rad/s]", title="Spin rate")
    a_z.set(ylabel="altitude [m]", title="Altitude")
    a_l.set(ylabel="wing lift [N]", title="Wing lift")
    a_q.set(ylabel="torque about z [N m]", title="Torque balance")
    a_p.set(ylabel="electrical power [W]", title="Electrical power (paper's budget)", xlabel="time [s]")
    a_q.set_xlabel("time [s]")
    a_b.set_xticks(range(len(labels)))
    a_b.set_xticklabels([lb.replace(", ", ",\n") for lb in labels], fontsize=8)
    a_b.set(ylabel="electrical power [W]", title="Steady power: P_thrust (solid) + P_yaw (hatched)")
    if first is not None:
        a_b.set_ylim(0, 1.25 * max(max(r.steady["power"]["total_W"] for r in results.values()),
                                   first.steady["power"]["baseline_W"]))
    for ax in axs.flat:
        ax.grid(alpha=0.3)
    # spin, altitude and lift rise from zero to a plateau, torque and power fall from their start-up
    # peak: those corners stay clear (a fixed corner instead of "best", which searches every point)
    for ax, loc in ((a_w, "lower right"), (a_z, "lower right"), (a_l, "lower right"), (a_q, "upper right"),
                    (a_p, "upper right"), (a_b, "best")):
        ax.legend(fontsize=7.5, loc=loc)
    fig.suptitle(title or f"Simulated runs on {vehicle.name} (steady state: mean of the last 15 %)",
                 fontsize=11, y=fig_y(fig, 0.18), va="top")
    return save_figure(fig, path, force=force, dpi=110)
