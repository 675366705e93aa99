"""Figures of ``airfoil simulate --plot DIR`` (the paper's Figs. torque balance, lift budget, state
convergence and power budget)."""

from __future__ import annotations

from pathlib import Path

FIGURES = ("sim_torque.png", "sim_lift.png", "sim_convergence.png", "sim_power.png")


def write_figures(res, vehicle, folder, force: bool = False) -> list[Path]:
    """Write the four figures of a :class:`~airfoil_tool.sim.run.SimResult` into ``folder``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from airfoil_tool.fileio import atomic_path

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    h = res.history
    t = h["t_s"].to_numpy()
    s = res.steady
    title = f"{res.vehicle}, aero {res.aero}"
    figs = []

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t, h["motor_yaw_torque_Nm"], label="motor yaw torque", lw=2)
    ax.plot(t, h["motor_yaw_canted_Nm"], "--", label="  canted-thrust part")
    ax.plot(t, h["motor_yaw_reaction_Nm"], ":", label="  propeller reaction part")
    ax.plot(t, h["wing_drag_torque_Nm"], label="wing drag torque", lw=2)
    ax.plot(t, h["residual_torque_Nm"], color="0.5", lw=1, label="residual (motor - wing)")
    ax.set_xlabel("time (s)"); ax.set_ylabel("torque about z (N m)")
    ax.set_title(f"Torque balance ({title}): motor {s['motor_yaw_torque_Nm']:.3f}, "
                 f"wing {s['wing_drag_torque_Nm']:.3f} N m", fontsize=9)
    ax.grid(alpha=0.3); ax.legend(fontsize=8)
    figs.append((fig, "sim_torque.png"))

    fig, ax = plt.subplots(figsize=(7, 4))
    lift = h["wing_lift_N"].to_numpy()
    mot = h["motor_thrust_vertical_N"].to_numpy()
    ax.stackplot(t, lift, mot, labels=["wing lift", "motor thrust (vertical)"], alpha=0.8)
    ax.axhline(vehicle.weight_N, color="k", ls="--", lw=1, label=f"weight {vehicle.weight_N:.2f} N")
    ax.set_xlabel("time (s)"); ax.set_ylabel("vertical force (N)")
    ax.set_title(f"Vertical forces ({title}): wings {s['wing_lift_N']:.2f} N "
                 f"({100 * s['wing_lift_fraction']:.1f} % of weight)", fontsize=9)
    ax.grid(alpha=0.3); ax.legend(fontsize=8, loc="lower right")
    figs.append((fig, "sim_lift.png"))

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    a1.plot(t, h["yaw_rate_rad_s"])
    a1.axhline(s["yaw_rate_rad_s"], color="0.5", ls=":", lw=1)
    a1.set_ylabel("yaw rate (rad/s)"); a1.grid(alpha=0.3)
    a1.set_title(f"Convergence ({title}): {s['yaw_rate_rad_s']:.2f} rad/s, "
                 f"{s['altitude_m']:.3f} m", fontsize=9)
    a2.plot(t, h["z_m"], label="altitude")
    a2.axhline(vehicle.control.target_altitude_m, color="k", ls="--", lw=1, label="target")
    a2.set_xlabel("time (s)"); a2.set_ylabel("altitude (m)"); a2.grid(alpha=0.3)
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
    ax.set_ylabel("electrical power (W)")
    ax.set_title(f"Power budget ({title}): {100 * p['reduction']:.1f} % reduction", fontsize=9)
    ax.set_ylim(0, 1.2 * max(p["baseline_W"], p["total_W"]))
    ax.legend(fontsize=8)
    figs.append((fig, "sim_power.png"))

    out = []
    for fig, name in figs:
        fig.tight_layout()
        path = folder / name
        with atomic_path(path, force) as tmp:
            fig.savefig(tmp, dpi=110)
        plt.close(fig)
        out.append(path)
    return out
