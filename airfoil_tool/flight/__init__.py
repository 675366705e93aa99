"""Flight logs of the hardware (``airfoil flight``): readers, thrust stand, analysis, synthetic logs.

Public API::

    read_log(path, max_bytes=None) -> FlightLog            MAVLink CSV export or PX4 ULog, by content
    write_log(log, path, force=False) -> Path              .csv (MAVLink CSV schema) or .ulg
    read_thrust_stand(path, degree=2, stand_voltage_V=None, scale=1.0) -> ThrustCurve
    analyze_log(log, vehicle=None, curve=None, *, min_spin_rad_s=1.0, band=0.10,
                min_window_s=3.0, max_tilt_deg=15.0) -> LogAnalysis (armed intervals, SpinWindow per trial)
    summarize_trials(windows) -> TrialSummary               mean and std over trials
    log_from_sim(result, curve, **kw) -> FlightLog          a simulated flight in the telemetry's schema
    write_sim_log(result, curve, path, force=False, **kw) -> Path

Modules: :mod:`~airfoil_tool.flight.log` (the in-memory log), :mod:`~airfoil_tool.flight.mavlink_csv`
and :mod:`~airfoil_tool.flight.ulog` (the two file formats), :mod:`~airfoil_tool.flight.logfile`
(read/write by content/extension), :mod:`~airfoil_tool.flight.stand` (command to thrust),
:mod:`~airfoil_tool.flight.analysis` (windows, spin, lift), :mod:`~airfoil_tool.flight.synthetic`
(logs from the simulator). Reading ULog files needs pyulog (the ``flight`` extra); writing them
does not.
"""

from airfoil_tool.flight.analysis import LogAnalysis, SpinWindow, TrialSummary, analyze_log, summarize_trials  # noqa: F401
from airfoil_tool.flight.log import FlightLog  # noqa: F401
from airfoil_tool.flight.logfile import read_log, write_log  # noqa: F401
from airfoil_tool.flight.stand import ThrustCurve, read_thrust_stand  # noqa: F401
from airfoil_tool.flight.synthetic import LogNoise, LogRates, log_from_history, log_from_sim, write_sim_log  # noqa: F401
