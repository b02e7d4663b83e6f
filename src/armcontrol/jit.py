"""Compiled kernels: numba with an on-disk cache that can never be stale.

Every kernel of the package is decorated with :func:`kernel` (``numba.njit`` with
``cache=True``, ``nogil=True`` by default). numba keys a cached kernel on the content of its
own file only, so a caller in ``control/`` whose callee in ``model/kernels.py`` was edited would
load the old machine code. :class:`DependencyCacheLocator` replaces numba's key by a digest of
the kernel's file *and of every armcontrol module it imports, transitively* (read from the
import statements), so editing any file a kernel can reach invalidates it
(``tests/test_jit.py`` edits a callee in a copy of the package and sees the new result).

The caches live in ``$ARMCONTROL_CACHE_DIR/numba`` if that is set, else
``$XDG_CACHE_HOME/armcontrol/numba`` (``~/.cache/armcontrol/numba``): a pip-installed package
in a read-only site-packages can write there. The locator also serves a user's file that
imports armcontrol, so a user's kernel that calls the package's kernels is recompiled when the
package changes.
"""

from __future__ import annotations

import ast
import hashlib
import os
from functools import cache
from pathlib import Path

from numba import njit
from numba.core import caching

PACKAGE_DIR = Path(__file__).resolve().parent
_DEFAULTS = dict(cache=True, nogil=True)


def cache_root() -> Path:
    """``$ARMCONTROL_CACHE_DIR``, else ``$XDG_CACHE_HOME/armcontrol``, else ~/.cache/armcontrol."""
    env = os.environ.get("ARMCONTROL_CACHE_DIR")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "armcontrol"


def kernel(fn=None, *, signature=None, **options):
    """``numba.njit`` with the package's defaults (``cache=True``, ``nogil=True``).

    Use as ``@kernel`` or ``@kernel(inline="always", fastmath=...)``; ``signature`` compiles
    eagerly for that one signature (a loop that takes kernels as first-class functions).
    """
    opts = {**_DEFAULTS, **options}
    args = () if signature is None else (signature,)
    if fn is None:
        return lambda f: njit(*args, **opts)(f)
    return njit(*args, **opts)(fn)


# --- the dependency closure -------------------------------------------------------------------
def _module_name(path: Path) -> str | None:
    """The dotted name of a file inside the package (None outside it)."""
    try:
        rel = path.resolve().relative_to(PACKAGE_DIR)
    except ValueError:
        return None
    parts = list(rel.with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(["armcontrol", *parts])


def _module_file(name: str) -> Path | None:
    """The file of an armcontrol module name (None if it is not one)."""
    parts = name.split(".")
    if parts[0] != "armcontrol":
        return None
    base = PACKAGE_DIR.joinpath(*parts[1:])
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


@cache
def _imports(path: Path, mtime: float, size: int) -> tuple[str, ...]:
    """The armcontrol modules whose names the import statements of ``path`` bind.

    ``from X import Y`` binds module X.Y if there is one, else a name defined (or re-exported)
    by X; ``import X`` binds X. Relative imports are resolved against the file's package.
    Parent packages run on import but bind nothing a kernel can call, so they are not listed.
    What the file's text says is read from :class:`_ImportIndex` when that text was parsed
    before (parsing the ~40 files a kernel reaches costs ~0.1 s of every run); whether X.Y is a
    module is looked up now.
    """
    try:
        data = path.read_bytes()
    except OSError:
        return ()
    names, pairs = _INDEX.statements(path, data)
    found = set(names)
    found.update(sub if _module_file(sub) is not None else mod for sub, mod in pairs)
    return tuple(sorted(m for m in found if m.split(".")[0] == "armcontrol"))


def _statements(path: Path, data: bytes) -> tuple[list[str], list[list[str]]]:
    """What the import statements of ``path`` (text ``data``) name: the modules they bind for
    certain, and the (X.Y, X) pairs of ``from X import Y`` (X.Y if it is a module, else X)."""
    try:
        tree = ast.parse(data)
    except (SyntaxError, ValueError):
        return [], []
    own = _module_name(path)
    package = None
    if own is not None:
        package = own if path.name == "__init__.py" else own.rpartition(".")[0]
    names: set[str] = set()
    pairs: set[tuple[str, str]] = set()
    for node in _module_level(tree.body):
        if _is_lazy_table(node) and package is not None:  # armcontrol.lazy's name → module
            for value in node.value.values:
                if isinstance(value, ast.Constant) and isinstance(value.value, str):
                    names.add(_resolve(value.value, package))
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                if package is None:
                    continue
                parts = package.split(".")
                base = ".".join(parts[: len(parts) - node.level + 1])
                mod = f"{base}.{node.module}" if node.module else base
            else:
                mod = node.module or ""
            pairs.update((f"{mod}.{a.name}", mod) for a in node.names)
    return sorted(names), [list(pair) for pair in sorted(pairs)]


class _ImportIndex:
    """:func:`_statements` of each file, kept in ``imports.json`` beside the kernels' caches
    and keyed by the file's path and the digest of its text (an edited file is parsed again).
    Loaded once per process, written when a file was parsed; a damaged or unwritable index is
    only slower."""

    VERSION = 1

    def __init__(self):
        self.entries: dict | None = None
        self.location: Path | None = None
        self.changed = False

    def _load(self) -> dict:
        import json

        location = cache_root() / "numba" / "imports.json"
        if self.entries is None or location != self.location:
            self.location, self.entries = location, {}
            try:
                data = json.loads(location.read_text(encoding="utf-8"))
                if data.get("version") == self.VERSION:
                    self.entries = dict(data["files"])
            except (OSError, ValueError, KeyError, TypeError, AttributeError):
                pass
        return self.entries

    def statements(self, path: Path, data: bytes):
        entries = self._load()
        key = str(path)
        digest = hashlib.sha256(data).hexdigest()
        entry = entries.get(key)
        if isinstance(entry, list) and len(entry) == 3 and entry[0] == digest:
            return entry[1], [tuple(pair) for pair in entry[2]]
        names, pairs = _statements(path, data)
        entries[key] = [digest, names, pairs]
        self.changed = True
        return names, [tuple(pair) for pair in pairs]

    def save(self) -> None:
        """Write the index if a file was parsed since it was read."""
        import json
        import tempfile

        if not self.changed or self.location is None:  # (changed: a location was read)
            return
        self.changed = False
        text = json.dumps({"version": self.VERSION, "files": self.entries})
        tmp = None
        try:
            self.location.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=self.location.parent, prefix=".imports-")
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(text)
            os.replace(tmp, self.location)  # another process's index: whole, or replaced
        except OSError:
            if tmp is not None:
                Path(tmp).unlink(missing_ok=True)


_INDEX = _ImportIndex()


def _module_level(body):
    """The statements that run at import (a kernel's globals are bound there; numba refuses
    import statements inside a kernel), descending into if / try / with blocks."""
    for node in body:
        yield node
        for name in ("body", "orelse", "finalbody", "handlers"):
            inner = getattr(node, name, None)
            if isinstance(inner, list) and not isinstance(
                node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef
            ):
                yield from _module_level(inner)


def _is_lazy_table(node) -> bool:
    return (
        isinstance(node, ast.Assign)
        and len(node.targets) == 1
        and isinstance(node.targets[0], ast.Name)
        and node.targets[0].id == "_LAZY"
        and isinstance(node.value, ast.Dict)
    )


def _resolve(relative: str, package: str) -> str:
    """ ".module" or "..pkg.module" against ``package``."""
    level = len(relative) - len(relative.lstrip("."))
    parts = package.split(".")
    base = ".".join(parts[: len(parts) - level + 1])
    rest = relative[level:]
    return f"{base}.{rest}" if rest else base


def _stat_key(path: Path):
    st = path.stat()
    return path, st.st_mtime, st.st_size


@cache
def _digest(path: Path, mtime: float, size: int) -> bytes:
    return hashlib.sha256(path.read_bytes()).digest()


def dependency_files(path) -> list[Path]:
    """``path`` and every armcontrol file it imports, transitively (sorted)."""
    start = Path(path).resolve()
    seen: set[Path] = set()
    todo = [start]
    while todo:
        p = todo.pop()
        if p in seen or not p.is_file():
            continue
        seen.add(p)
        for name in _imports(*_stat_key(p)):
            f = _module_file(name)
            if f is not None and f not in seen:
                todo.append(f.resolve())
    _INDEX.save()
    return sorted(seen)


def dependency_stamp(path) -> str:
    """The digest of ``path`` and of every armcontrol file it reaches by imports."""
    h = hashlib.sha256()
    for f in dependency_files(path):
        h.update(str(f).encode())
        h.update(_digest(*_stat_key(f)))
    return h.hexdigest()


class _Stamp:
    """A source stamp computed when numba first compares or stores it (reading the closure of
    a file costs ~10 ms; at import only the kernels a job uses should pay it)."""

    def __init__(self, path: str):
        self.path = path
        self._value: str | None = None

    @property
    def value(self) -> str:
        if self._value is None:
            self._value = _stamp_of(self.path)
        return self._value

    def __eq__(self, other):
        return self.value == (other.value if isinstance(other, _Stamp) else other)

    def __ne__(self, other):
        return not self == other

    def __hash__(self):
        return hash(self.value)

    def __reduce__(self):  # numba pickles the stamp into its index: store the digest itself
        return (str, (self.value,))


_STAMPS: dict[str, str] = {}


def _stamp_of(path: str) -> str:
    """:func:`dependency_stamp`, once per file and process (a process does not reload the
    Python functions of an edited file either)."""
    stamp = _STAMPS.get(path)
    if stamp is None:
        stamp = _STAMPS[path] = dependency_stamp(path)
    return stamp


def _uses_armcontrol(path: Path) -> bool:
    if _module_name(path) is not None:
        return True
    uses = any(m.startswith("armcontrol") for m in _imports(*_stat_key(path)))
    _INDEX.save()
    return uses


class DependencyCacheLocator(caching._CacheLocator):
    """numba cache locator: cache under :func:`cache_root`/numba, stamp = the digest of the
    kernel's file and every armcontrol module it imports (:func:`dependency_stamp`)."""

    def __init__(self, py_func, py_file):
        self._py_file = str(Path(py_file).resolve())
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = str(
            cache_root() / "numba" / self.get_suitable_cache_subpath(self._py_file)
        )

    def get_cache_path(self):
        return self._cache_path

    def get_source_stamp(self):
        return _Stamp(self._py_file)

    def get_disambiguator(self):
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        path = Path(py_file)
        if not path.is_file() or not _uses_armcontrol(path):
            return None
        self = cls(py_func, py_file)
        try:
            self.ensure_cache_path()
        except OSError:
            return None
        return self


def _install() -> None:
    classes = caching.CacheImpl._locator_classes
    if DependencyCacheLocator not in classes:
        classes.insert(0, DependencyCacheLocator)


_install()


class compile_notice:
    """A context manager that says on stderr what is being prepared when it takes long.

    If the block is still running after ``after`` seconds (a first run compiles; a later run
    loads the disk cache, usually well under a second), one line says so, and when the block
    ends a second line says whether it compiled (numba's cache misses of the ``kernels`` given)
    or loaded from the cache, and how long it took. Nothing is printed for a quick block.
    """

    def __init__(self, what: str, after: float = 1.0, kernels=()):
        self.what = what
        self.after = after
        self.kernels = kernels
        self._printed = False

    def _say(self):
        import sys

        self._printed = True
        print(
            f"armcontrol: preparing {self.what} (compiled on first use, cached for later runs)…",
            file=sys.stderr,
            flush=True,
        )

    def __enter__(self):
        import threading
        import time

        self._t0 = time.perf_counter()
        self._timer = threading.Timer(self.after, self._say)
        self._timer.daemon = True
        self._timer.start()
        return self

    def _compiled(self) -> bool:
        for k in self.kernels:
            stats = getattr(k, "stats", None)
            if stats is not None and sum(stats.cache_misses.values()):
                return True
        return not self.kernels

    def __exit__(self, *exc):
        import sys
        import time

        self._timer.cancel()
        if self._printed:
            dt = time.perf_counter() - self._t0
            how = "compiled" if self._compiled() else "loaded from the cache"
            print(f"armcontrol: {how} {self.what} in {dt:.1f} s", file=sys.stderr, flush=True)
        return False


class compile_elsewhere:
    """Run ``prepare`` (a function that compiles kernels into the disk cache) in a forked
    process while this one compiles something else, then wait for it.

    numba compiles under the GIL, one function at a time; on a first run the simulator's law,
    its plant and its loop are independent compilations, so a second core halves the wait. The
    child only fills the cache; this process then loads what it compiled (milliseconds). Does
    nothing (``prepare`` is run here by the caller afterwards) where ``fork`` is unavailable or
    when ``needed`` is false (the kernels are already loaded in this process).
    """

    def __init__(self, prepare, needed: bool = True):
        self.prepare = prepare
        self.process = None
        if not needed:
            return
        import multiprocessing
        import os

        if (os.cpu_count() or 1) < 2 or "fork" not in multiprocessing.get_all_start_methods():
            return
        self.process = multiprocessing.get_context("fork").Process(
            target=_run_quietly, args=(prepare,), daemon=True
        )
        self.process.start()

    def join(self) -> None:
        if self.process is not None:
            self.process.join()
            self.process = None


def _run_quietly(prepare) -> None:
    try:
        prepare()
    except BaseException:  # the parent compiles it again and reports any error itself
        pass


def in_disk_cache(dispatcher, signature) -> bool:
    """Whether numba's disk cache holds ``dispatcher``'s machine code for ``signature`` (so that
    compiling it only loads it). Reads numba's cache index (internal API; False if it moved)."""
    try:  # numba keys a compile(signature) on the signature as given
        cache = dispatcher._cache
        key = cache._index_key(signature, dispatcher.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except Exception:
        return False
