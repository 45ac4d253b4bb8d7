"""Exceptions raised by the package.

Every error names the offending element (file, index, key path, step) and what was
expected, so that a researcher can fix the input without reading a traceback.  All derive
from :class:`OrigamiError`, whose message is one line ``"<source>: <where>: <what>"``; the
parts stay available as attributes (``source``, ``key``, ``element``, ``detail``) so a
caller (the CLI, the GUI's HTTP answers, a study report) can show or map them.

=========================  ==================================================  ===========
class                      raised for                                          where
=========================  ==================================================  ===========
:class:`OrigamiError`      base; ``key`` = document key path, ``element`` =    all
                           pattern element (``"edge 12"``), ``source`` = file
:class:`PatternError`      malformed crease pattern file or arrays             ``element``
:class:`SceneError`        a wrong value in a scene document, or a scene file  ``key``
                           that cannot be read (``source``)
:class:`KinematicsError`   a kinematic computation without a trustworthy       --
                           answer
:class:`SimulationError`   an unstable or failed run                           ``step``
=========================  ==================================================  ===========

Other stages subclass these (a study error is a :class:`SceneError` whose ``key`` is the
study's key path; a GUI request error may subclass :class:`OrigamiError` and add its HTTP
status).  Give ``key`` as a key path such as ``joints[2].axis``; the message then reads
``joints[2].axis: <what>``.

Examples
--------
>>> str(OrigamiError("must be > 0, got -1", key="sim.duration", source="a.toml"))
'a.toml: sim.duration: must be > 0, got -1'
>>> e = SceneError("must be > 0", key="material.young")
>>> (e.key, e.detail, isinstance(e, ValueError))
('material.young', 'must be > 0', True)
"""

from __future__ import annotations

__all__ = ["KinematicsError", "OrigamiError", "PatternError", "SceneError",
           "SimulationError"]


class OrigamiError(Exception):
    """Base class of every error this package raises on purpose.

    Parameters
    ----------
    message : str
        What is wrong and what was expected (one line).
    key : str, optional
        Key path of the offending value in a document (``"actuators[0].kp"``).
    source : str, optional
        The file (or other origin) the input came from.
    element : str, optional
        The offending element of a pattern or model (``"vertex 3"``).

    Attributes
    ----------
    detail : str
        ``message`` alone, without the source and location prefixes.
    """

    def __init__(self, message: str = "", *, key: str | None = None,
                 source: str | None = None, element: str | None = None):
        self.key = key
        self.source = source
        self.element = element
        self.detail = " ".join(str(message).split())  # one line, whatever the input
        parts = [p for p in (source, key, element) if p]
        super().__init__(": ".join([*parts, self.detail]))


class PatternError(OrigamiError, ValueError):
    """A crease pattern (file or arrays) is malformed or cannot be represented.

    Takes the parameters of :class:`OrigamiError`; ``element`` names the offending part
    (``"edge 12"``, ``"vertex 3"``) and ``source`` the file.

    Examples
    --------
    >>> str(PatternError("coordinate is NaN", source="a.fold", element="vertex 3"))
    'a.fold: vertex 3: coordinate is NaN'
    """


class SceneError(OrigamiError, ValueError):
    """A scene description has a wrong value; the message names the key path and range.

    Takes the parameters of :class:`OrigamiError`; ``key`` is the key path.
    """


class KinematicsError(OrigamiError, ValueError):
    """A kinematic computation cannot give a trustworthy answer for this input."""


class SimulationError(OrigamiError, RuntimeError):
    """A simulation went unstable or failed; the message names step, time and a remedy."""

    def __init__(self, message: str, *, step: int | None = None, time: float | None = None):
        self.step = step
        self.time = time
        where = []
        if step is not None:
            where.append(f"step {step}")
        if time is not None:
            where.append(f"t={time:.6g} s")
        super().__init__(message, element=", ".join(where) or None)
