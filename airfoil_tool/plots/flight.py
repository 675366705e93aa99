"""Flight-log figures in the style of the paper's Fig. "hist": roll and pitch, yaw rate and motor
commands against time, one figure per log, the steady-spin windows shaded.

:func:`plot_flight` draws one log's figure into a file; :func:`write_flight_figures` writes one
``flight_<log stem>.png`` per log into a folder. Units are written ``[unit]``. Files are written
atomically and never overwrite without ``force``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def figure_name(log_name: str) -> str:
    """The file name of a log's figure: ``flight_<stem>.png`` (characters outside
    ``[A-Za-z0-9._-]`` as ``_``)."""
    stem = Path(log_name).stem or "log"
    return "flight_" + "".join(c if c.isalnum() or c in "._-" else "_" for c in stem) + ".png"


def plot_flight(log, analysis, path, force: bool = False) -> Path:
    """Draw ``log`` (:class:`~airfoil_tool.flight.log.FlightLog`) with its ``analysis``
    (:class:`~airfoil_tool.flight.analysis.LogAnalysis`) into ``path`` (.png, .svg or .pdf)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from airfoil_tool.flight.stand import GRAM_FORCE_N
    from airfoil_tool.plots.figures import check_figure_path, save_figure

    check_figure_path(path, force)
    t = log.attitude_t_s
    fig, (a1, a2, a3) = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    a1.plot(t, np.degrees(log.roll_rad), lw=1, label="roll")
    a1.plot(t, np.degrees(log.pitch_rad), lw=1, label="pitch")
    a1.set_ylabel("attitude [deg]")
    a1.legend(fontsize=8, loc="upper left")
    if log.yaw_rate_rad_s is not None:
        a2.plot(t, log.yaw_rate_rad_s, lw=1.2, label="yaw-rate column")
    if analysis.yaw_rate_rad_s is not None and log.yaw_rate_rad_s is None:
        a2.plot(t, analysis.yaw_rate_rad_s, lw=1.2, label="from unwrapped yaw")
    a2.set_ylabel("yaw rate [rad/s]")
    a2.legend(fontsize=8, loc="upper left")
    if log.outputs.size:
        for k, name in enumerate(log.output_names):
            a3.plot(log.output_t_s, log.outputs[:, k], "o-", ms=3, lw=0.8, label=name.replace(" Output", ""))
        a3.legend(fontsize=7, loc="upper left", ncol=min(4, log.n_channels))
    else:
        a3.text(0.5, 0.5, "no motor outputs in this log", ha="center", va="center", transform=a3.transAxes)
    a3.set_ylabel("motor command [-]")
    a3.set_xlabel("time [s]")
    for ax in (a1, a2, a3):
        ax.grid(alpha=0.3)
        for w in analysis.windows:
            ax.axvspan(w.t_start_s, w.t_end_s, color="tab:green", alpha=0.12, lw=0)
    parts = []
    for w in analysis.windows:
        s = f"{w.spin_rate_rad_s:.2f} rad/s"
        if w.wing_lift_N is not None:
            s += f", lift {w.wing_lift_N / GRAM_FORCE_N:.0f} +- {w.wing_lift_sigma_N / GRAM_FORCE_N:.0f} g"
        parts.append(s)
    veh = f", {analysis.vehicle}" if analysis.vehicle else ""
    title = f"{log.name}{veh}: " + ("; ".join(parts) if parts else "no steady-spin window")
    a1.set_title(title, fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path, force)


def write_flight_figures(pairs, folder, force: bool = False) -> list[Path]:
    """One figure per ``(log, analysis)`` of ``pairs`` into ``folder`` (created when missing);
    every target is checked before the first is drawn."""
    from airfoil_tool.plots.figures import check_figure_path

    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        from airfoil_tool.errors import InputError

        raise InputError("is a file, not a folder", field="path")
    names = [figure_name(log.name) for log, _ in pairs]
    seen: dict[str, int] = {}
    for i, n in enumerate(names):
        if n in seen:
            seen[n] += 1
            names[i] = n[:-4] + f"_{seen[n]}.png"
        else:
            seen[n] = 1
    for n in names:
        check_figure_path(folder / n, force)
    folder.mkdir(parents=True, exist_ok=True)
    return [plot_flight(log, a, folder / n, force) for (log, a), n in zip(pairs, names)]
