"""Actuator controls over time: a scene signal evaluated at many times at once.

:func:`signal_values` gives ``signal(t)`` for a whole block of step times;
:class:`origami.sim.simulation.Simulation` uses it to set the controls of the steps it
advances (the same values, to the last bit, as calling the signal before every step).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

__all__ = ["signal_values"]


def signal_values(signal: Callable[[float], float], times: np.ndarray) -> np.ndarray:
    """``signal(t)`` for every ``t`` in ``times``, vectorised for the scene's signal kinds.

    The same arithmetic as :meth:`origami.sim.scene.signals.Signal.__call__` (so the same
    values to the last bit; a test compares them), array-wise for ``constant``, ``ramp`` and
    ``piecewise``; ``sine`` evaluates :func:`math.sin` per time (NumPy's ``sin`` may differ
    in the last bit); anything else (library callables) is called once per time.

    Parameters
    ----------
    signal : callable(t) -> float
        A :class:`~origami.sim.scene.signals.Signal` or any callable.
    times : (n,) float

    Returns
    -------
    (n,) float

    Examples
    --------
    >>> from origami.sim.scene.signals import Signal
    >>> ramp = Signal("ramp", {"from": 0.0, "to": 1.0, "start": 1.0, "end": 3.0})
    >>> signal_values(ramp, np.array([0.0, 2.0, 4.0])).tolist()
    [0.0, 0.5, 1.0]
    """
    t = np.asarray(times, dtype=float)
    kind = getattr(signal, "kind", None)
    p = getattr(signal, "params", None)
    if kind == "constant":
        return np.full(t.shape, float(p.get("value", 0.0)))
    if kind == "ramp":
        t0, t1 = float(p.get("start", 0.0)), float(p["end"])
        a, b = float(p.get("from", 0.0)), float(p["to"])
        with np.errstate(divide="ignore", invalid="ignore"):
            mid = a + (b - a) * (t - t0) / (t1 - t0)
        return np.where(t <= t0, a, np.where(t >= t1, b, mid))
    if kind == "piecewise":
        times_p, values = p["times"], p["values"]
        if p.get("interp", "linear") == "step":
            k = np.searchsorted(times_p, t, side="right") - 1
            return np.asarray(values, dtype=float)[np.maximum(k, 0)]
        return np.interp(t, times_p, values).astype(float)
    if kind == "sine":
        start = float(p.get("start", 0.0))
        off = float(p.get("offset", 0.0))
        w = 2.0 * math.pi * float(p["frequency"])
        amp, ph = float(p["amplitude"]), math.radians(float(p.get("phase", 0.0)))
        arg = w * (t - start) + ph
        out = off + amp * np.fromiter(map(math.sin, arg.tolist()), dtype=float, count=len(t))
        return np.where(t < start, off, out)
    return np.fromiter((float(signal(float(x))) for x in t.tolist()), dtype=float,
                       count=len(t))
