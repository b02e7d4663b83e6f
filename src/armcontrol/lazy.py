"""Packages whose names load their module on first use (PEP 562), so that importing one
controller or one trajectory does not import every family and scipy submodule behind it.

A package's ``__init__`` holds a literal ``_LAZY = {name: ".module", ...}`` and calls
:func:`lazy_exports`; :mod:`armcontrol.jit` reads that literal to key numba caches on the
modules a name can come from.
"""

from __future__ import annotations

import importlib


def lazy_exports(package: str, exports: dict[str, str]):
    """(__getattr__, __dir__) for ``package``: ``package.name`` imports ``exports[name]``."""

    def __getattr__(name: str):
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module, package), name)
        globals_of(package)[name] = value
        return value

    def __dir__():
        return sorted(set(globals_of(package)) | set(exports))

    return __getattr__, __dir__


def globals_of(package: str) -> dict:
    import sys

    return sys.modules[package].__dict__
