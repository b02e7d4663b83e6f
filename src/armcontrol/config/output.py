"""A run's output folder: checked before any work, owned by one run at a time, written whole.

:class:`OutputFolder` is what :func:`~armcontrol.config.run_job` writes through:

* :meth:`OutputFolder.open` checks the location before the simulation starts (a name, not
  under a regular file, a folder this user can create and write, none of the file names taken
  by a folder, room on the disk for the result) and takes the folder's lock (``flock`` on the
  folder itself, released by the kernel if the process dies), so a second run into the same
  folder is refused at once instead of mixing its files with the first's;
* when the run has its results, :meth:`~OutputFolder.clear_previous` removes the files a
  previous run listed in its ``config.toml`` (figures it drew that this run does not), so the
  folder holds one run's files; ``config.toml`` is written first, listing what follows;
* every file is written under a temporary hidden name (``.STEM.part-PID.SUFFIX``) and
  :meth:`~OutputFolder.commit` renames it when it is complete;
* :meth:`~OutputFolder.close` removes temporary files left by a failure or an abort (a second
  Ctrl-C) and releases the lock: a file in the folder is either complete or absent.
"""

from __future__ import annotations

import os
import shutil
import tomllib
from pathlib import Path
from typing import Literal

#: Name of the configuration, written first: it lists the run's other files.
CONFIG_NAME = "config.toml"
#: Marks a file being written: ``.STEM.part-PID.SUFFIX``.
_PART = ".part-"


class OutputError(Exception):
    """An output location that cannot take the run's files.

    ``busy`` is true when another run holds the folder (a later attempt may succeed); else the
    location itself is unusable (a bad name, a file in the way, no permission, no room).
    """

    def __init__(self, message: str, *, busy: bool = False):
        super().__init__(message)
        self.busy = busy


def _nearest_existing(path: Path) -> Path:
    p = path
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def check_location(folder, names=(), need_bytes: int = 0) -> Path:
    """The folder as a Path after checking, without creating anything, that it can be made and
    written; :class:`OutputError` (the reason, naming the path) otherwise."""
    text = os.fspath(folder) if not isinstance(folder, str) else folder
    if not str(text).strip():
        raise OutputError(
            "the output folder is an empty name (it would write into the current folder); "
            "name a folder, e.g. --out results"
        )
    folder = Path(text).expanduser()
    existing = _nearest_existing(folder.absolute())
    if not existing.is_dir():
        raise OutputError(
            f"output folder {folder}: {existing} is a file, not a folder, so no folder can be "
            "made under it"
        )
    if not os.access(existing, os.W_OK | os.X_OK):
        what = "the folder" if existing == folder.absolute() else f"{existing}"
        raise OutputError(f"output folder {folder}: no permission to write in {what}")
    if folder.is_dir():
        for name in names:
            target = folder / name
            if target.is_dir():
                raise OutputError(
                    f"output folder {folder}: {name} would be a file, but {target} is a folder"
                )
    if need_bytes:
        free = shutil.disk_usage(existing).free
        if free < need_bytes:
            from ..sim.budget import size_text

            raise OutputError(
                f"output folder {folder}: the result may need up to {size_text(need_bytes)}, "
                f"the disk has {size_text(free)} free"
            )
    return folder


class OutputFolder:
    """The folder of one run (see the module docstring); a context manager.

    Parameters
    ----------
    folder : path-like
    names : sequence of str
        The files the run will write (checked: none may be a folder).
    need_bytes : int
        Disk space the run's files may need (0: not checked).
    """

    def __init__(self, folder, names, need_bytes: int = 0):
        self.names = list(dict.fromkeys(names))
        self.need_bytes = need_bytes
        self.folder = check_location(folder, self.names, need_bytes)
        self._fd: int | None = None
        self._parts: dict[str, Path] = {}

    def open(self) -> OutputFolder:
        """Create the folder (and its parents), prove it writable, take its lock."""
        import fcntl

        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputError(
                f"output folder {self.folder}: cannot be created ({exc.strerror or exc})"
            ) from None
        if not self.folder.is_dir():
            raise OutputError(f"output folder {self.folder}: exists and is not a folder")
        try:
            fd = os.open(self.folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
        except OSError as exc:
            raise OutputError(
                f"output folder {self.folder}: cannot be opened ({exc.strerror or exc})"
            ) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            raise OutputError(
                f"output folder {self.folder} is in use by another armcontrol run (it holds "
                "the folder's lock); wait for it to finish or choose another folder",
                busy=True,
            ) from None
        self._fd = fd
        for left in self.folder.glob(f".*{_PART}*"):  # parts of a run that was killed
            try:
                left.unlink()
            except OSError:
                pass
        probe = self.part(".probe")
        try:
            probe.write_bytes(b"")
        except OSError as exc:
            self.close()
            raise OutputError(
                f"output folder {self.folder}: cannot write in it ({exc.strerror or exc})"
            ) from None
        self.discard(".probe")
        return self

    def __enter__(self) -> OutputFolder:
        return self.open()

    def __exit__(self, *exc) -> Literal[False]:
        self.close()
        return False

    # --- writing ---------------------------------------------------------------------------
    def part(self, name: str) -> Path:
        """The temporary path under which ``name`` is written until :meth:`commit`."""
        stem, dot, suffix = name.rpartition(".")
        stem, suffix = (stem, f".{suffix}") if dot and stem else (name, "")
        path = self.folder / f".{stem}{_PART}{os.getpid()}{suffix}"  # the suffix kept
        self._parts[name] = path
        return path

    def discard(self, name: str) -> None:
        path = self._parts.pop(name, None)
        if path is not None:
            try:
                path.unlink()
            except FileNotFoundError:
                pass

    def clear_previous(self) -> None:
        """Remove the files the previous run in this folder listed in its ``config.toml``
        (and that ``config.toml``): from here on the folder holds this run's files only."""
        for name in self._previous_files() | {CONFIG_NAME}:
            try:
                (self.folder / name).unlink()
            except (FileNotFoundError, IsADirectoryError, PermissionError):
                pass

    def commit(self, name: str) -> Path:
        """Rename the written part of ``name`` to its name (it is complete); the final path."""
        final = self.folder / name
        os.replace(self._parts.pop(name), final)
        return final

    def _previous_files(self) -> set[str]:
        """The files the folder's current ``config.toml`` says its run wrote (none if it has
        no readable one)."""
        from .schema import FIGURES

        try:
            out = tomllib.loads((self.folder / CONFIG_NAME).read_text("utf-8"))["outputs"]
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError, KeyError, TypeError):
            return set()
        names: set[str] = set()
        if not isinstance(out, dict):
            return names
        for key in ("result", "summary"):
            if isinstance(out.get(key), str) and "/" not in out[key]:
                names.add(out[key])
        figures = out.get("figures", [])
        if isinstance(figures, list):
            names.update(f"{f}.png" for f in figures if f in FIGURES)
        return names

    def close(self) -> None:
        """Remove the parts not committed (a failure, an abort) — with any other temporary file
        of this process (a result being streamed) — and release the lock."""
        for name in list(self._parts):
            self.discard(name)
        if self._fd is not None:
            mine = f"{_PART}{os.getpid()}"
            for left in [*self.folder.glob(f".*{mine}"), *self.folder.glob(f".*{mine}.*")]:
                try:
                    left.unlink()
                except OSError:
                    pass
        if self._fd is not None:
            try:
                os.close(self._fd)  # closing the descriptor releases the flock
            finally:
                self._fd = None
