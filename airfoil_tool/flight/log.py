"""A flight log in memory: the streams the analysis reads, whatever file they came from.

:class:`FlightLog` holds, on one time axis (seconds from the first message of the file):

* attitude: roll, pitch, yaw [rad] and, when the file has it, the yaw rate [rad/s];
* motor outputs: one column per output channel, in the file's command units (DSHOT-like, 0 when
  disarmed);
* battery voltage [V] and altitude [m, up] when the file has them.

The MAVLink CSV schema (:mod:`airfoil_tool.flight.mavlink_csv`) and PX4 ULog files
(:mod:`airfoil_tool.flight.ulog`) are read into it, and :mod:`airfoil_tool.flight.synthetic`
builds one from a simulated flight. ``time_resolution_s`` is 1 for files whose timestamps are
whole seconds (their attitude times are then reconstructed, see :func:`spread_whole_seconds`),
0 otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: the log formats
FORMATS = ("mavlink-csv", "ulog")


def _array(x) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class FlightLog:
    """The streams of one flight log (SI units; times in seconds from ``t0_unix_s``).

    ``outputs`` has one row per motor-output sample and one column per channel (``output_names``,
    e.g. ``"Servo1 Output"``). Empty arrays mean the file has no such stream.
    """

    name: str
    format: str
    t0_unix_s: float
    attitude_t_s: np.ndarray
    roll_rad: np.ndarray
    pitch_rad: np.ndarray
    yaw_rad: np.ndarray
    yaw_rate_rad_s: np.ndarray | None = None
    output_t_s: np.ndarray = field(default_factory=lambda: _array([]))
    outputs: np.ndarray = field(default_factory=lambda: _array(np.zeros((0, 0))))
    output_names: tuple[str, ...] = ()
    voltage_t_s: np.ndarray = field(default_factory=lambda: _array([]))
    voltage_V: np.ndarray = field(default_factory=lambda: _array([]))
    altitude_t_s: np.ndarray = field(default_factory=lambda: _array([]))
    altitude_m: np.ndarray = field(default_factory=lambda: _array([]))
    time_resolution_s: float = 0.0
    notes: tuple[str, ...] = ()

    def __post_init__(self):
        for k in ("attitude_t_s", "roll_rad", "pitch_rad", "yaw_rad", "output_t_s", "voltage_t_s",
                  "voltage_V", "altitude_t_s", "altitude_m"):
            object.__setattr__(self, k, _array(getattr(self, k)))
        if self.yaw_rate_rad_s is not None:
            object.__setattr__(self, "yaw_rate_rad_s", _array(self.yaw_rate_rad_s))
        out = _array(self.outputs)
        if out.ndim != 2:
            out = _array(out.reshape(len(self.output_t_s), -1) if out.size else np.zeros((0, 0)))
        object.__setattr__(self, "outputs", out)
        n = len(self.attitude_t_s)
        if not (len(self.roll_rad) == len(self.pitch_rad) == len(self.yaw_rad) == n):
            raise ValueError("attitude arrays differ in length")
        if self.yaw_rate_rad_s is not None and len(self.yaw_rate_rad_s) != n:
            raise ValueError("yaw rate and attitude times differ in length")
        if out.size and out.shape != (len(self.output_t_s), len(self.output_names)):
            raise ValueError("outputs do not match output_t_s x output_names")

    @property
    def duration_s(self) -> float:
        """Span of the attitude stream [s]."""
        t = self.attitude_t_s
        return float(t[-1] - t[0]) if len(t) > 1 else 0.0

    @property
    def n_channels(self) -> int:
        return len(self.output_names)


def mean_rate_hz(t_s: np.ndarray) -> float:
    """Samples per second of a stream, (n - 1) / span of its times (NaN for fewer than two
    samples or a zero span)."""
    t = np.asarray(t_s, float)
    if len(t) < 2 or not t[-1] > t[0]:
        return float("nan")
    return float((len(t) - 1) / (t[-1] - t[0]))


def spread_whole_seconds(t_s: np.ndarray) -> np.ndarray:
    """Times of samples stamped with whole seconds, spread evenly inside each second.

    The ``n`` samples stamped ``T`` get ``T + (j + 0.5) / n``, ``j = 0..n-1``: at about 4 Hz the
    reconstructed time of a sample is off by at most about 0.1 s, and the mean over a window
    is unbiased (a whole-second stamp is the floor of the true time).
    """
    t = np.asarray(t_s, float)
    out = t.copy()
    if not len(t):
        return out
    start = 0
    for i in range(1, len(t) + 1):
        if i == len(t) or t[i] != t[start]:
            n = i - start
            out[start:i] = t[start] + (np.arange(n) + 0.5) / n
            start = i
    return out
