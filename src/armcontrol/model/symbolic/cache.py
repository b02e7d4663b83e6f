"""On-disk cache of symbolic derivations, keyed by a hash of the arm description.

Location: ``$ARMCONTROL_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/armcontrol/symbolic``, else
``~/.cache/armcontrol/symbolic``. Disable with ``ARMCONTROL_SYMBOLIC_CACHE=0`` (or ``off``,
``false``, ``no``) or the ``cache=False`` argument of
:func:`~armcontrol.model.symbolic.lagrange_euler`. Entries are pickles of sympy expressions;
the key includes the sympy version and a format number, and an entry that cannot be read is
ignored (and re-derived), never trusted half-way.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import tempfile
from pathlib import Path

import sympy as sp

#: Bump when the derivation or the stored fields change, so old entries are not reused.
FORMAT = 1
_OFF = {"0", "off", "false", "no"}


def enabled(cache: bool | None) -> bool:
    """Whether to use the cache: the argument if given, else the environment (default on)."""
    if cache is not None:
        return bool(cache)
    return os.environ.get("ARMCONTROL_SYMBOLIC_CACHE", "1").strip().lower() not in _OFF


def directory(cache_dir: str | os.PathLike | None = None) -> Path:
    """The cache directory (not created here)."""
    if cache_dir is not None:
        return Path(cache_dir)
    env = os.environ.get("ARMCONTROL_CACHE_DIR")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    root = Path(xdg) if xdg else Path.home() / ".cache"
    return root / "armcontrol" / "symbolic"


def entry_key(description_key: str, options: str) -> str:
    """The file stem for one derivation: description hash + options + versions."""
    text = f"{FORMAT}|{sp.__version__}|{options}|{description_key}"
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def load(key: str, cache_dir: str | os.PathLike | None = None) -> dict | None:
    """The stored fields for ``key``, or None (missing or unreadable)."""
    path = directory(cache_dir) / f"{key}.pickle"
    try:
        with path.open("rb") as fh:
            data = pickle.load(fh)
    except (
        OSError,
        pickle.UnpicklingError,
        EOFError,
        AttributeError,
        ImportError,
        TypeError,
        ValueError,
    ):
        return None
    return data if isinstance(data, dict) else None


def store(key: str, data: dict, cache_dir: str | os.PathLike | None = None) -> Path | None:
    """Write ``data`` atomically; a read-only or full disk only loses the cache (returns None)."""
    folder = directory(cache_dir)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{key}.", suffix=".tmp")
    except OSError:
        return None
    try:
        with os.fdopen(fd, "wb") as fh:
            pickle.dump(data, fh, protocol=pickle.HIGHEST_PROTOCOL)
        path = folder / f"{key}.pickle"
        os.replace(tmp, path)
        return path
    except (OSError, pickle.PicklingError):
        Path(tmp).unlink(missing_ok=True)
        return None
