"""Public names of a package imported on first use (PEP 562), one mechanism for every package.

:func:`lazy_attributes` returns the module-level ``__getattr__`` and ``__dir__`` a package
assigns, so that ``import origami.sim.scene`` does not import the model builder, or ``origami
dof`` the energy modules.

>>> getattr_, dir_ = lazy_attributes("origami", {"PatternError": "origami.errors"},
...                                  modules={"tol": "origami.tolerances"})
>>> getattr_("PatternError").__name__, getattr_("tol").__name__
('PatternError', 'origami.tolerances')
>>> getattr_("nothing")
Traceback (most recent call last):
...
AttributeError: module 'origami' has no attribute 'nothing'
"""

from __future__ import annotations

import importlib
import importlib.util
import sys

__all__ = ["lazy_attributes"]


def lazy_attributes(package: str, names: dict, *, modules: dict | None = None,
                    submodules: bool = False):
    """``(__getattr__, __dir__)`` for ``package``.

    Parameters
    ----------
    package : str
        The package's ``__name__``; a resolved value is stored in its namespace, so later
        look-ups do not come back here.
    names : dict
        Public name -> the module that defines it (``getattr(module, name)``).
    modules : dict, optional
        Public name -> a module that *is* the value (``origami.library``).
    submodules : bool
        Also resolve ``package.<name>`` submodules not imported yet.
    """
    modules = modules or {}

    def __getattr__(name: str):
        if name in names:
            value = getattr(importlib.import_module(names[name]), name)
        elif name in modules:
            value = importlib.import_module(modules[name])
        elif submodules and importlib.util.find_spec(f"{package}.{name}") is not None:
            return importlib.import_module(f"{package}.{name}")
        else:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        setattr(sys.modules[package], name, value)
        return value

    def __dir__() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(names) | set(modules))

    return __getattr__, __dir__
