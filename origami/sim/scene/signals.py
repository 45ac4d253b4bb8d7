"""Control signals u(t) of actuators, and the declaration of their parameters.

:data:`SIGNAL_PARAMS` is the one declaration of each signal type's keys (read by the scene
parser, writer, docs table and JSON Schema); :class:`Signal` evaluates a signal.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np

from origami.errors import SceneError
from origami.sim.scene.fields import Meta

__all__ = ["SIGNAL_PARAMS", "Signal"]


def _n(doc: str, unit: str = "", **kw) -> Meta:
    return Meta(kind="number", doc=doc, unit=unit, **kw)


#: Keys of each signal type: ``{type: {key: Meta}}`` (``required`` keys have no default).
SIGNAL_PARAMS: dict[str, dict[str, Meta]] = {
    "constant": {"value": _n("the constant control", missing=0.0, label="signal value")},
    "ramp": {
        "from": _n("control before start", missing=0.0, label="ramp start value"),
        "to": _n("control after end", required=True, label="ramp end value"),
        "start": _n("ramp start time", "s", lo=0.0, missing=0.0, label="ramp start time"),
        "end": _n("ramp end time (> start)", "s", required=True, label="ramp end time"),
    },
    "piecewise": {
        "times": Meta(kind="vector", size=0, lo=0.0, required=True, unit="s",
                      doc="strictly increasing knot times", label="knot times"),
        "values": Meta(kind="vector", size=0, required=True, doc="control at each knot",
                       label="knot values"),
        "interp": Meta(kind="choice", choices=("linear", "step"), missing="linear",
                       doc="interpolation between knots", label="interpolation"),
    },
    "sine": {
        "amplitude": _n("amplitude", required=True, label="sine amplitude"),
        "frequency": _n("frequency", "Hz", lo=0.0, required=True, label="sine frequency"),
        "phase": _n("phase", "deg", missing=0.0, label="sine phase"),
        "offset": _n("offset (also the control before start)", missing=0.0,
                     label="sine offset"),
        "start": _n("start time", "s", lo=0.0, missing=0.0, label="sine start time"),
    },
}


@dataclasses.dataclass(frozen=True)
class Signal:
    """A control signal u(t).

    Parameters
    ----------
    kind : {"constant", "ramp", "piecewise", "sine", "callable"}
    params : dict
        ``value``; ``from, to, start, end``; ``times, values, interp``;
        ``amplitude, frequency, phase (deg), offset, start`` (see :data:`SIGNAL_PARAMS`).
    func : callable, optional
        For ``kind="callable"`` (library use only): ``func(t) -> float``.

    Examples
    --------
    >>> Signal("ramp", {"from": 0.0, "to": 1.0, "start": 1.0, "end": 3.0})(2.0)
    0.5
    >>> Signal("piecewise", {"times": [0, 1], "values": [0, 2], "interp": "linear"})(0.25)
    0.5
    >>> round(Signal("sine", {"amplitude": 2.0, "frequency": 0.25})(1.0), 12)
    2.0
    """

    kind: str
    params: dict = dataclasses.field(default_factory=dict)
    func: Callable[[float], float] | None = dataclasses.field(default=None, compare=False)

    def __call__(self, t: float) -> float:
        p = self.params
        if self.kind == "constant":
            return float(p.get("value", 0.0))
        if self.kind == "ramp":
            t0, t1 = float(p.get("start", 0.0)), float(p["end"])
            a, b = float(p.get("from", 0.0)), float(p["to"])
            if t <= t0:
                return a
            if t >= t1:
                return b
            return a + (b - a) * (t - t0) / (t1 - t0)
        if self.kind == "piecewise":
            times, values = p["times"], p["values"]
            if p.get("interp", "linear") == "step":
                k = int(np.searchsorted(times, t, side="right")) - 1
                return float(values[max(k, 0)])
            return float(np.interp(t, times, values))
        if self.kind == "sine":
            start = float(p.get("start", 0.0))
            if t < start:
                return float(p.get("offset", 0.0))
            w = 2.0 * math.pi * float(p["frequency"])
            return float(p.get("offset", 0.0)) + float(p["amplitude"]) * math.sin(
                w * (t - start) + math.radians(float(p.get("phase", 0.0))))
        if self.kind == "callable":
            return float(self.func(t))
        raise SceneError(f"unknown signal type {self.kind!r}")
