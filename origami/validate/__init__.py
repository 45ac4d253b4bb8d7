"""The simulator checked against ideal-origami theory (``origami validate``).

Cases drive a sheet in MuJoCo and compare fold angles, strain, flatness, soft modes and fold
energy with :mod:`origami.kinematics`; :mod:`origami.validate.extreme` covers stiff and
extreme parameters.  Layout: :mod:`~origami.validate.settings` (what a run changes in its
scene), :mod:`~origami.validate.harness` (the spring drive), one module per case family
(:mod:`~origami.validate.degree4`, :mod:`~origami.validate.miura`,
:mod:`~origami.validate.waterbomb`, :mod:`~origami.validate.twist`,
:mod:`~origami.validate.selffold`, :mod:`~origami.validate.softmodes`), the registry
:mod:`~origami.validate.cases` (how to add a family), :mod:`~origami.validate.compare` and
:mod:`~origami.validate.report`.
"""

from origami.validate import cases as _cases
from origami.validate.cases import *  # noqa: F403 (the registry's public names)
from origami.validate.report import to_json, to_markdown

__all__ = [*_cases.__all__, "to_json", "to_markdown"]
