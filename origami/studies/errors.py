"""The error a study raises: :class:`StudyError`, naming the file and the key path.

>>> str(StudyError("must be > 0, got -1", key="parameters.kp.range[0]", source="s.json"))
's.json: parameters.kp.range[0]: must be > 0, got -1'
>>> e = StudyError("unknown key", key="bogus"); (e.key, e.detail)
('bogus', 'unknown key')
"""

from __future__ import annotations

from origami.errors import OrigamiError

__all__ = ["StudyError"]


class StudyError(OrigamiError, ValueError):
    """A study description (or a study's results folder) has a wrong value.

    Constructed as :class:`~origami.errors.OrigamiError` is: ``message``, ``key`` (the key
    path of the offending value: ``parameters.kp.range``, ``optimize.budget``,
    ``metrics[1]``; a CLI option such as ``--workers``) and ``source`` (the study file or
    results folder).

    Attributes
    ----------
    key, source : str or None
    detail : str
        The message without the source and key prefixes (for re-raising under another key).
    """
