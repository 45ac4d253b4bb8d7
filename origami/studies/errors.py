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

    Parameters
    ----------
    message : str
        What is wrong and what was expected.
    key : str, optional
        The key path of the offending value (``parameters.kp.range``, ``optimize.budget``,
        ``metrics[1]``; a CLI option such as ``--workers``).
    source : str, optional
        The study file (or results folder) it came from.

    Attributes
    ----------
    key, source : str or None
    detail : str
        The message without the source and key prefixes (for re-raising under another key).
    """

    def __init__(self, message: str, *, key: str | None = None, source: str | None = None):
        super().__init__(message, key=key, source=source)
