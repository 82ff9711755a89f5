"""Motion and voltage profiles as data.

A motion profile is a chain of segments of constant acceleration, so that the
position, velocity and acceleration the FMU is fed are exact (a ramp is a
ramp, not a staircase): within a communication step the FMU follows
x + v*tau + a*tau^2/2, which is exactly the segment's polynomial as long as
no segment boundary falls inside the step.  The harness therefore puts every
boundary (``breakpoints``) on the communication grid.

A voltage profile is piecewise constant; its switch times are breakpoints too.
"""

from __future__ import annotations

import bisect
import csv
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np


@dataclass(frozen=True)
class Segment:
    """x(t) = x0 + v0 (t - t0) + a (t - t0)^2 / 2 for t0 <= t < t1."""

    t0: float
    t1: float
    x0: float
    v0: float
    a: float

    def state(self, t: float) -> tuple[float, float, float]:
        tau = t - self.t0
        return self.x0 + tau * (self.v0 + 0.5 * self.a * tau), self.v0 + self.a * tau, self.a

    @property
    def x1(self) -> float:
        return self.state(self.t1)[0]

    @property
    def v1(self) -> float:
        return self.state(self.t1)[1]


class MotionProfile:
    """Platform position x(t) built from holds, ramps, trapezoidal moves and jumps.

    >>> p = MotionProfile(0.014).move(0.036, v_max=0.8e-3, accel=0.8e-3).hold(5.0)
    """

    def __init__(self, x_start: float, t_start: float = 0.0) -> None:
        _require_finite("x_start", x_start)
        _require_finite("t_start", t_start)
        self.x_start = float(x_start)
        self.t_start = float(t_start)
        self.segments: list[Segment] = []
        self._t0s: list[float] = []  # segment start times, for bisection
        self._x = float(x_start)  # position at the end of the chain
        self._v = 0.0

    @property
    def end_time(self) -> float:
        return self.segments[-1].t1 if self.segments else self.t_start

    @property
    def end_position(self) -> float:
        return self._x

    def _append(self, duration: float, v0: float, a: float) -> "MotionProfile":
        if not (duration >= 0.0 and math.isfinite(duration)):
            raise ValueError(f"segment duration = {duration!r} s is out of range: allowed range is [0, inf)")
        if duration > 0.0:
            t0 = self.end_time
            seg = Segment(t0, t0 + duration, self._x, v0, a)
            self.segments.append(seg)
            self._t0s.append(seg.t0)
            self._x, self._v = seg.x1, seg.v1
        return self

    def hold(self, duration: float) -> "MotionProfile":
        """Stay where the profile is for `duration` seconds."""
        self._v = 0.0
        return self._append(duration, 0.0, 0.0)

    def ramp(self, to: float, speed: float) -> "MotionProfile":
        """Constant-velocity move to `to` at |speed| (m/s); the speed changes instantly."""
        _require_finite("to", to)
        if not (speed > 0.0 and math.isfinite(speed)):
            raise ValueError(f"speed = {speed!r} m/s is out of range: allowed range is (0, inf)")
        dist = to - self._x
        self._append(abs(dist) / speed, math.copysign(speed, dist) if dist else 0.0, 0.0)
        self._x, self._v = float(to), 0.0  # land exactly on the target
        return self

    def move(self, to: float, v_max: float, accel: float) -> "MotionProfile":
        """Trapezoidal velocity move (seed Fig. 16): accelerate at `accel`, cruise at
        `v_max`, decelerate to rest at `to`; triangular if the move is too short."""
        _require_finite("to", to)
        for name, value in (("v_max", v_max), ("accel", accel)):
            if not (value > 0.0 and math.isfinite(value)):
                raise ValueError(f"{name} = {value!r} is out of range: allowed range is (0, inf)")
        dist = to - self._x
        if dist == 0.0:
            return self
        sign = 1.0 if dist > 0 else -1.0
        d = abs(dist)
        t_acc = v_max / accel
        if accel * t_acc * t_acc > d:  # never reaches v_max
            t_acc = math.sqrt(d / accel)
            v_peak = accel * t_acc
            t_cruise = 0.0
        else:
            v_peak = v_max
            t_cruise = (d - accel * t_acc * t_acc) / v_max
        self._append(t_acc, 0.0, sign * accel)
        self._append(t_cruise, sign * v_peak, 0.0)
        self._append(t_acc, sign * v_peak, -sign * accel)
        self._x, self._v = float(to), 0.0
        return self

    def step(self, to: float) -> "MotionProfile":
        """Jump to `to` at the current end time (a discontinuity of x)."""
        _require_finite("to", to)
        self._x, self._v = float(to), 0.0
        return self

    @classmethod
    def from_samples(cls, t: Sequence[float], x: Sequence[float]) -> "MotionProfile":
        """Piecewise-linear motion through samples (t_i, x_i): exact constant
        velocity between samples, no acceleration."""
        t_arr, x_arr = np.asarray(t, float), np.asarray(x, float)
        if t_arr.ndim != 1 or t_arr.shape != x_arr.shape or t_arr.size < 2:
            raise ValueError("samples need matching 1-D time and position arrays with at least 2 points")
        if not (np.all(np.isfinite(t_arr)) and np.all(np.isfinite(x_arr))):
            raise ValueError("samples must be finite")
        if np.any(np.diff(t_arr) <= 0):
            raise ValueError("sample times must increase strictly")
        prof = cls(float(x_arr[0]), float(t_arr[0]))
        for i in range(t_arr.size - 1):
            dt = float(t_arr[i + 1] - t_arr[i])
            prof._x = float(x_arr[i])
            prof._append(dt, float(x_arr[i + 1] - x_arr[i]) / dt, 0.0)
        prof._x = float(x_arr[-1])
        return prof

    @classmethod
    def from_csv(cls, path: str | Path, time_column: str = "time", x_column: str = "x") -> "MotionProfile":
        t, x = _read_columns(path, (time_column, x_column))
        return cls.from_samples(t, x)

    def _segment_index(self, t: float) -> int:
        """Index of the last segment with t0 <= t, or -1."""
        return bisect.bisect_right(self._t0s, t) - 1 if self.segments else -1

    def state(self, t: float) -> tuple[float, float, float]:
        """(x, v, a) at t, right-continuous: at a boundary, the next segment's start."""
        i = self._segment_index(t)
        if i < 0:
            return (self.segments[0].x0 if self.segments else self.x_start), 0.0, 0.0
        seg = self.segments[i]
        if t < seg.t1:
            return seg.state(t)
        # after a segment's end: at rest where the chain goes on (a jump or the end)
        nxt = self.segments[i + 1].x0 if i + 1 < len(self.segments) else self._x
        return nxt, 0.0, 0.0

    def states(self, times: Sequence[float] | np.ndarray) -> np.ndarray:
        """(x, v, a) at each of the times, as `state` gives them (the same
        arithmetic, element by element, so the same bits), in one pass."""
        t = np.asarray(times, dtype=float)
        out = np.empty((t.size, 3))
        if not self.segments:
            out[:] = (self.x_start, 0.0, 0.0)
            return out
        segs = self.segments
        t0 = np.array(self._t0s)
        t1, x0, v0, a = (np.array([getattr(s, f) for s in segs]) for f in ("t1", "x0", "v0", "a"))
        # where the chain goes on after each segment's end (a jump or the end)
        nxt = np.array([segs[i + 1].x0 for i in range(len(segs) - 1)] + [self._x])
        i = np.searchsorted(t0, t, side="right") - 1
        k = np.maximum(i, 0)
        tau = t - t0[k]
        out[:, 0] = x0[k] + tau * (v0[k] + 0.5 * a[k] * tau)
        out[:, 1] = v0[k] + a[k] * tau
        out[:, 2] = a[k]
        after = (i >= 0) & (t >= t1[k])
        out[after] = np.column_stack((nxt[k[after]], np.zeros(int(after.sum())), np.zeros(int(after.sum()))))
        out[i < 0] = (segs[0].x0, 0.0, 0.0)
        return out

    def state_before(self, t: float) -> tuple[float, float, float]:
        """(x, v, a) at t-, the left limit: where a step that ends at t arrives."""
        i = bisect.bisect_left(self._t0s, t) - 1 if self.segments else -1
        if i >= 0 and t <= self.segments[i].t1:
            return self.segments[i].state(t)
        return self.state(t)

    def breakpoints(self) -> list[float]:
        pts = {self.t_start}
        for seg in self.segments:
            pts.add(seg.t0)
            pts.add(seg.t1)
        return sorted(pts)


class VoltageProfile:
    """Piecewise-constant source voltage: `initial` before the first switch."""

    def __init__(self, initial: float = 0.0) -> None:
        _require_finite("initial", initial)
        self.initial = float(initial)
        self.switches: list[tuple[float, float]] = []

    def set(self, t: float, volts: float) -> "VoltageProfile":
        """From time t on, the source gives `volts`."""
        _require_finite("t", t)
        _require_finite("volts", volts)
        if self.switches and t < self.switches[-1][0]:
            raise ValueError(f"voltage switch at t = {t} s comes before the previous one at {self.switches[-1][0]} s")
        self.switches.append((float(t), float(volts)))
        return self

    @classmethod
    def constant(cls, volts: float, t_on: float = 0.0, initial: float = 0.0) -> "VoltageProfile":
        return cls(initial).set(t_on, volts)

    @classmethod
    def square_wave(
        cls, high: float, period: float, cycles: int, duty: float = 0.5, low: float = 0.0, t_start: float = 0.0
    ) -> "VoltageProfile":
        if not (period > 0 and 0 < duty < 1 and cycles >= 1):
            raise ValueError(f"square wave needs period > 0 (got {period}), 0 < duty < 1 (got {duty}), cycles >= 1 (got {cycles})")
        prof = cls(low)
        for k in range(cycles):
            t0 = t_start + k * period
            prof.set(t0, high).set(t0 + duty * period, low)
        return prof

    @classmethod
    def from_csv(cls, path: str | Path, time_column: str = "time", column: str = "V_B") -> "VoltageProfile":
        """Sample-and-hold of a voltage column: each sample holds until the next."""
        t, v = _read_columns(path, (time_column, column))
        prof = cls(float(v[0]))
        last = v[0]
        for ti, vi in zip(t, v):
            if vi != last:
                prof.set(float(ti), float(vi))
                last = vi
        return prof

    def value(self, t: float) -> float:
        """V_B(t), right-continuous."""
        v = self.initial
        for ts, vs in self.switches:
            if ts <= t:
                v = vs
            else:
                break
        return v

    def values(self, times: Sequence[float] | np.ndarray) -> np.ndarray:
        """V_B at each of the times, as `value` gives it, in one pass."""
        t = np.asarray(times, dtype=float)
        levels = np.array([self.initial] + [v for _, v in self.switches])
        return levels[np.searchsorted(np.array([ts for ts, _ in self.switches]), t, side="right")]

    def value_before(self, t: float) -> float:
        """V_B(t-), the left limit."""
        v = self.initial
        for ts, vs in self.switches:
            if ts < t:
                v = vs
            else:
                break
        return v

    def breakpoints(self) -> list[float]:
        return [t for t, _ in self.switches]


def same_instant(a: float, b: float, dt: float) -> bool:
    """Two times that only rounding tells apart (the rule fmpy's master uses,
    math.isclose with rel_tol 1e-9, or within 1e-9 of the step)."""
    return math.isclose(a, b, rel_tol=1e-9) or abs(a - b) <= 1e-9 * dt


def communication_grid(t_start: float, t_end: float, dt: float, breakpoints: Iterable[float]) -> np.ndarray:
    """Regular grid t_start + k dt up to t_end, with every breakpoint inside
    added, so that no profile boundary falls inside a communication step.  A
    breakpoint that is the same instant as a regular point up to rounding does
    not add a point: the regular point stands for it (see evaluation_times)."""
    if not (dt > 0 and math.isfinite(dt)):
        raise ValueError(f"dt = {dt!r} s is out of range: allowed range is (0, inf)")
    if not (t_end > t_start):
        raise ValueError(f"t_end = {t_end} s must be after t_start = {t_start} s")
    n = int(math.floor((t_end - t_start) / dt + 1e-9))
    grid = list(t_start + dt * np.arange(n + 1))
    if not same_instant(grid[-1], t_end, dt):  # else the regular point stands for t_end
        grid.append(t_end)
    for b in sorted(set(breakpoints)):
        if not (t_start < b < t_end):
            continue
        i = bisect.bisect_left(grid, b)
        if any(0 <= j < len(grid) and same_instant(grid[j], b, dt) for j in (i - 1, i)):
            continue
        grid.insert(i, b)
    return np.asarray(grid)


def evaluation_times(grid: np.ndarray, breakpoints: Iterable[float], dt: float) -> np.ndarray:
    """Where to evaluate the profiles for the step that starts at each grid
    point: the grid time, or the breakpoint it stands for, so that a switch a
    hair after a regular point still takes effect at that point."""
    bps = sorted(set(breakpoints))
    out = np.array(grid, dtype=float)
    # a breakpoint can only be the same instant as the grid points beside it
    # (communication_grid keeps them further apart than rounding); the
    # latest of those that are wins, the profile being read after all of them
    for b in bps:
        i = int(np.searchsorted(grid, b))
        for k in (i - 1, i, i + 1):
            if 0 <= k < len(out) and same_instant(b, float(grid[k]), dt):
                out[k] = max(out[k], b)
    return out


def _require_finite(name: str, value: float) -> None:
    if not math.isfinite(value):
        raise ValueError(f"{name} = {value!r} is not a finite number")


def _read_columns(path: str | Path, names: Sequence[str]) -> list[np.ndarray]:
    with open(path, newline="") as fh:
        reader = csv.DictReader(fh)
        missing = [n for n in names if reader.fieldnames is None or n not in reader.fieldnames]
        if missing:
            raise ValueError(f"{path}: missing column(s) {missing}; header is {reader.fieldnames}")
        cols: list[list[float]] = [[] for _ in names]
        for row in reader:
            for col, n in zip(cols, names):
                col.append(float(row[n]))
    return [np.asarray(c) for c in cols]
