"""The result of a simulation: arrays at the sample instants, and saving / loading them (HDF5)."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

ARRAYS = (
    "t",
    "state",
    "q",
    "qd",
    "q_measured",
    "qd_measured",
    "q_ref",
    "qd_ref",
    "qdd_ref",
    "torque",
    "torque_commanded",
    "controller_state",
)
#: Present when a digital run logs every integration step (``log_substeps``).
SUBSTEP_ARRAYS = ("t_substeps", "state_substeps")
#: The ``format`` attribute of a result file, and the layout version :meth:`Result.save` writes.
FORMAT = "armcontrol.sim.Result"
FORMAT_VERSION = 1
#: Bytes per HDF5 chunk of a dataset (each chunk is compressed and checksummed on its own).
CHUNK_BYTES = 1 << 18
_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


class ResultFileError(ValueError):
    """A result file that cannot be read back as it was written; names the file and why."""

    def __init__(self, path, problem: str):
        self.path = str(path)
        self.problem = problem
        super().__init__(f"{path}: {problem}")


TEXT_ATTRS = ("info", "state_names", "plant_state_names")


def _crc(texts) -> int:
    import zlib

    data = "\0".join(str(t) for t in texts).encode("utf-8", "surrogateescape")
    return zlib.crc32(data) & 0xFFFFFFFF


def _check_file(path) -> None:
    """Refuse what is not an HDF5 file at all, before h5py's messages would."""
    import os

    try:
        size = os.path.getsize(path)
        with open(path, "rb") as fh:
            head = fh.read(8)
    except FileNotFoundError:
        raise ResultFileError(path, "no such file") from None
    except IsADirectoryError:
        raise ResultFileError(path, "is a folder, not a result file") from None
    except OSError as exc:
        raise ResultFileError(path, f"cannot be read ({exc.strerror or exc})") from None
    if size == 0:
        raise ResultFileError(path, "is empty (a run that did not finish writing it?)")
    if head != _HDF5_SIGNATURE:
        import h5py

        if not h5py.is_hdf5(path):  # (its signature may follow a user block)
            raise ResultFileError(
                path,
                "is not an HDF5 file (not an armcontrol result, or its first bytes are damaged)",
            )


@dataclass(eq=False)
class Result:
    """Samples k = 0 … N of one run (all arrays have N+1 rows; a digital run with an
    ``output_interval`` of k periods keeps samples 0, k, 2k, … and its last, and says so in
    ``info["logged_every"]``).

    ``torque`` is the torque (or, for an electrically driven plant, the voltage) applied over
    [t_k, t_{k+1}) (after delay, rate limit and saturation), ``torque_commanded`` what the
    controller asked for at t_k. ``state`` is the plant's whole state, labelled by
    ``plant_state_names`` (motor angles, currents, … beyond q, q̇). With ``log_substeps`` a
    digital run also keeps the state at every integration step (``t_substeps``,
    ``state_substeps``, app. B's TRESP output). ``info`` holds the settings and the run's
    status ("completed" or "stopped: …").
    """

    t: np.ndarray
    state: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_measured: np.ndarray
    qd_measured: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    qdd_ref: np.ndarray
    torque: np.ndarray
    torque_commanded: np.ndarray
    controller_state: np.ndarray
    state_names: list[str] = field(default_factory=list)
    info: dict = field(default_factory=dict)
    plant_state_names: list[str] = field(default_factory=list)
    t_substeps: np.ndarray | None = None
    state_substeps: np.ndarray | None = None

    @property
    def error(self) -> np.ndarray:
        """e = q_d − q at the samples (book (4.29))."""
        return self.q_ref - self.q

    @property
    def error_rate(self) -> np.ndarray:
        return self.qd_ref - self.qd

    @property
    def completed(self) -> bool:
        return self.info.get("status") == "completed"

    def __len__(self) -> int:
        return self.t.shape[0]

    def width(self, name: str) -> int:
        """Columns of the array ``name`` (e.g. ``width("q")`` = n joints)."""
        return getattr(self, name).shape[1]

    def end_effector(self, robot) -> np.ndarray:
        """Tool poses fkine(q(t_k)), shape (N+1, 4, 4), along the run."""
        from ..model.kinematics import fkine_path

        return fkine_path(robot, self.q)

    def end_effector_reference(self, robot) -> np.ndarray:
        """Tool poses fkine(q_d(t_k)), shape (N+1, 4, 4), along the reference."""
        from ..model.kinematics import fkine_path

        return fkine_path(robot, self.q_ref)

    # --- files --------------------------------------------------------------------------------
    def save(self, path) -> None:
        """Write an HDF5 file: one dataset per array, with units; settings as attributes.

        Datasets are chunked, compressed (shuffle + gzip) and checksummed (HDF5's Fletcher-32
        filter); the file uses the HDF5 1.10 format, whose metadata carry checksums too, so
        :meth:`load` refuses a damaged file instead of returning altered numbers. ``version``
        (:data:`FORMAT_VERSION`) names the layout of datasets and attributes.
        """
        import h5py

        with h5py.File(path, "w", libver=("v110", "v110")) as f:  # checksummed; HDF5 >= 1.10
            _write_attrs(f, self.info, self.state_names, self.plant_state_names)
            for name in ARRAYS + SUBSTEP_ARRAYS:
                value = getattr(self, name)
                if value is None:
                    continue
                value = np.asarray(value)
                filters = _filters(value.shape) if value.size else {}  # (none if empty)
                d = f.create_dataset(name, data=value, **filters)
                d.attrs["description"] = _DESCRIPTIONS[name]

    @classmethod
    def load(cls, path) -> Result:
        """Read a file written by :meth:`save`.

        Raises
        ------
        ResultFileError
            A missing, empty, truncated, damaged (a checksum fails) or foreign file, or one
            without a dataset; the message names the file and what is wrong.
        """
        try:
            return cls._load(path)
        except ResultFileError:
            raise
        except Exception as exc:  # h5py's OSError / KeyError, a JSON or shape problem
            raise ResultFileError(path, f"is damaged (reading it failed: {exc})") from None

    @classmethod
    def _load(cls, path) -> Result:
        import h5py

        _check_file(path)
        try:
            f = h5py.File(path, "r")
        except OSError as exc:
            raise ResultFileError(path, f"is damaged or truncated (HDF5: {exc})") from None
        with f:
            if f.attrs.get("format") != FORMAT:
                raise ResultFileError(
                    path,
                    "is an HDF5 file but not an armcontrol result file (or its header is damaged)",
                )
            version = int(f.attrs.get("version", 0))
            if not 1 <= version <= FORMAT_VERSION:
                raise ResultFileError(
                    path,
                    f"has format version {version}; this armcontrol reads versions 1 to "
                    f"{FORMAT_VERSION} (a newer armcontrol wrote it?)",
                )
            for name in ARRAYS:
                if name not in f:
                    raise ResultFileError(
                        path, f"lacks the dataset {name!r} (damaged, or not a complete result)"
                    )
            names = [n for n in ARRAYS + SUBSTEP_ARRAYS if n in f]
            arrays = {}
            for name in names:
                try:
                    arrays[name] = np.array(f[name])
                except OSError as exc:
                    raise ResultFileError(
                        path, f"dataset {name!r} is damaged (HDF5: {exc})"
                    ) from None
            try:
                texts = [f.attrs.get(key, "[]") for key in TEXT_ATTRS]
                crc = f.attrs.get("text_crc32")
                if crc is not None and int(crc) != _crc(texts):
                    raise ValueError("the checksum of info and state names does not match")
                info, state_names, plant_names = (json.loads(text) for text in texts)
            except (KeyError, OSError, ValueError, TypeError) as exc:
                raise ResultFileError(path, f"has damaged attributes ({exc})") from None
        rows = {arrays[name].shape[0] if arrays[name].ndim else -1 for name in ARRAYS}
        if len(rows) != 1 or not isinstance(info, dict):
            raise ResultFileError(path, "is damaged (its datasets disagree in length)")
        return cls(**arrays, state_names=state_names, info=info, plant_state_names=plant_names)

    def slice(self, stop: int) -> Result:
        """The first ``stop`` samples."""
        kw = {f.name: getattr(self, f.name) for f in fields(self)}
        for name in ARRAYS:
            kw[name] = kw[name][:stop]
        kw["state_names"] = list(self.state_names)
        kw["plant_state_names"] = list(self.plant_state_names)
        kw["info"] = dict(self.info)
        if self.t_substeps is not None and self.state_substeps is not None:
            substeps = int(self.info["substeps"])
            rows = max(0, (stop - 1) * substeps) + 1
            kw["t_substeps"] = self.t_substeps[:rows]
            kw["state_substeps"] = self.state_substeps[:rows]
        return Result(**kw)


def _filters(shape, rows_hint: int | None = None) -> dict:
    """Chunked, shuffled, gzip-compressed and Fletcher-32-checksummed: how every dataset of a
    result file is stored (chunks of about :data:`CHUNK_BYTES`)."""
    row_bytes = 8 * max(1, int(np.prod(shape[1:], dtype=np.int64)))
    total = shape[0] if rows_hint is None else rows_hint
    rows = max(1, min(max(1, total), CHUNK_BYTES // row_bytes))
    return dict(
        chunks=(rows, *shape[1:]),
        compression="gzip",
        compression_opts=4,
        shuffle=True,
        fletcher32=True,
    )


def _write_attrs(f, info, state_names, plant_state_names) -> None:
    """The format, version, info and names of a result file, with their checksum."""
    f.attrs["format"] = FORMAT
    f.attrs["version"] = FORMAT_VERSION
    texts = [
        json.dumps(info, default=_jsonable),
        json.dumps(list(state_names)),
        json.dumps(list(plant_state_names)),
    ]
    for key, text in zip(TEXT_ATTRS, texts, strict=True):
        f.attrs[key] = text
    # strings live in HDF5's global heap, which has no checksum of its own
    f.attrs["text_crc32"] = np.uint32(_crc(texts))


def digital_run_info(
    *,
    period,
    substeps,
    method,
    duration,
    controller,
    actuation,
    sensors,
    loop,
    plant=None,
    every=1,
) -> dict:
    """The ``info`` of a digital run (the same keys whichever loop ran it); a run that keeps
    every ``every``-th sample (``every`` > 1) also has ``output_interval`` = every·T."""
    extra = {} if every == 1 else dict(output_interval=every * period)
    return dict(
        plant=type(plant).__name__ if plant is not None else None,
        input=getattr(plant, "input_name", "torque"),
        mode="digital",
        period=period,
        substeps=substeps,
        method=method,
        duration=duration,
        controller=type(controller).__name__,
        delay=actuation.delay,
        torque_limit=actuation.torque_limit,
        rate_limit=actuation.rate_limit,
        sensors=repr(sensors),
        loop=loop,
        **extra,
        status="completed",
    )


_DESCRIPTIONS = {
    "t": "sample instants [s]",
    "state": "plant state vector at the samples",
    "q": "joint positions [rad or m]",
    "qd": "joint velocities [rad/s or m/s]",
    "q_measured": "positions seen by the controller (after quantization and noise)",
    "qd_measured": "velocities seen by the controller (measured or estimated)",
    "q_ref": "reference positions q_d",
    "qd_ref": "reference velocities",
    "qdd_ref": "reference accelerations",
    "torque": "torque applied over [t_k, t_k+1) [N m or N]",
    "torque_commanded": "torque computed by the controller at t_k",
    "controller_state": "controller internal state",
    "t_substeps": "the instants of every integration step [s]",
    "state_substeps": "plant state at every integration step",
}


def _jsonable(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return str(value)


# --- streaming: a result file written while the run goes on ----------------------------------
#: Rows a :class:`ResultWriter` gathers before it appends them to the file (a power of two:
#: its datasets' chunks are powers of two up to it, so each write fills whole chunks).
WRITE_ROWS = 8192


def temporary_name(path) -> Path:
    """The hidden name a file is written under until it is complete: ``.STEM.part-PID.SUFFIX``
    beside it (the pattern :mod:`armcontrol.config.output` removes when a run was killed)."""
    path = Path(path)
    return path.with_name(f".{path.stem}.part-{os.getpid()}{path.suffix}")


class _Appender:
    """Datasets of one file that grow together by appended rows, gathered :data:`WRITE_ROWS`
    at a time so that each write fills whole chunks (the chunks are powers of two up to it)."""

    def __init__(self, f, widths: dict):
        for name, shape in widths.items():
            filters = _filters((0, *shape), rows_hint=1 << 30)
            rows = 1 << (filters["chunks"][0].bit_length() - 1)  # whole chunks per write
            filters["chunks"] = (min(rows, WRITE_ROWS), *shape)
            d = f.create_dataset(
                name, shape=(0, *shape), maxshape=(None, *shape), dtype="f8", **filters
            )  # fmt: skip
            d.attrs["description"] = _DESCRIPTIONS[name]
        self.file = f
        self.buffer = {name: np.empty((WRITE_ROWS, *shape)) for name, shape in widths.items()}
        self.pending = 0
        self.written = 0

    def append(self, rows: dict, count: int) -> None:
        """``count`` rows of each array (copied) at the end."""
        done = 0
        while done < count:
            take = min(count - done, WRITE_ROWS - self.pending)
            for name, buffer in self.buffer.items():
                buffer[self.pending : self.pending + take] = rows[name][done:][:take]
            self.pending += take
            done += take
            if self.pending == WRITE_ROWS:
                self.flush()

    def flush(self) -> None:
        if not self.pending:
            return
        for name, buffer in self.buffer.items():
            d = self.file[name]
            d.resize(self.written + self.pending, axis=0)
            d[self.written :] = buffer[: self.pending]
        self.written += self.pending
        self.pending = 0


class ResultWriter:
    """Writes a run's result file while it runs, in the layout of :meth:`Result.save`.

    The datasets grow by appended rows (chunked, gzip, Fletcher-32, as :meth:`Result.save`
    writes them); the file is written under :func:`temporary_name` and renamed to ``path`` by
    :meth:`close`, with the run's final ``info`` (a diverged or interrupted run included); an
    abandoned run (:meth:`abandon`: an error, an abort) leaves no file. Memory: a buffer of
    :data:`WRITE_ROWS` rows (and one of the integration steps with ``log_substeps``).
    """

    def __init__(self, path):
        self.path = Path(path)
        self.part = temporary_name(self.path)
        self.file: Any = None  # the open h5py.File between start() and close()
        self.samples: Any = None  # the _Appender of the sample arrays
        self.steps: Any = None  # the _Appender of state_substeps (log_substeps)

    @property
    def rows(self) -> int:
        """Samples appended so far."""
        return 0 if self.samples is None else self.samples.written + self.samples.pending

    def start(
        self, n: int, m: int, p: int, state_names, plant, info: dict, substeps: int = 0
    ) -> None:
        """Create the file and its empty datasets (``info`` with status "running"); with
        ``substeps`` > 0 also the plant state at every integration step
        (:meth:`append_steps`)."""
        import h5py

        self.state_names = list(state_names)
        self.plant_state_names = list(plant.state_names()) if plant is not None else []
        widths = dict(t=(), state=(m,), controller_state=(p,))
        shapes = {name: widths.get(name, (n,)) for name in ARRAYS}
        f = h5py.File(self.part, "w", libver=("v110", "v110"))
        self.file = f
        _write_attrs(f, {**info, "status": "running"}, self.state_names, self.plant_state_names)
        # HDF5 cannot chunk an empty row: such a dataset is written (rows, 0) when closing
        self.empty = {name: shape for name, shape in shapes.items() if 0 in shape}
        self.samples = _Appender(f, {k: v for k, v in shapes.items() if k not in self.empty})
        self.substeps = int(substeps)
        if self.substeps:
            self.steps = _Appender(f, {"state_substeps": (m,)})

    def append(self, rows: dict) -> None:
        """Rows (one array per name of :data:`ARRAYS`, equal lengths; copied) at the end."""
        self.samples.append(rows, rows["t"].shape[0])

    def append_steps(self, states: np.ndarray) -> None:
        """Rows of ``state_substeps`` (the state at t = 0, then after every integration step,
        in order) at the end; those beyond the last sample's are dropped by :meth:`close`."""
        self.steps.append({"state_substeps": states}, states.shape[0])

    def _flush(self) -> None:
        for appender in (self.samples, self.steps):
            if appender is not None:
                appender.flush()

    def close(self, info: dict) -> StoredResult:
        """Write what is pending and the final ``info``, close, rename to ``path``; the result,
        read from the file as needed."""
        self._flush()
        f = self.file
        for name, shape in self.empty.items():
            d = f.create_dataset(name, shape=(self.rows, *shape), dtype="f8")
            d.attrs["description"] = _DESCRIPTIONS[name]
        if self.steps is not None:
            self._close_steps(f, float(info["period"]))
        _write_attrs(f, info, self.state_names, self.plant_state_names)
        f.close()
        self.file = None
        os.replace(self.part, self.path)
        return StoredResult(self.path, info, self.state_names, self.plant_state_names, self.rows,
                            substeps=self.steps is not None)  # fmt: skip

    def _close_steps(self, f, T: float) -> None:
        """``state_substeps`` cut to the steps before the last sample ((rows − 1)·substeps + 1
        rows, as :func:`~armcontrol.sim.loop_parts.log_result` keeps them) and
        ``t_substeps``, their instants, written a block at a time."""
        s = self.substeps
        keep = max(0, self.rows - 1) * s + 1
        states = f["state_substeps"]
        states.resize(min(keep, states.shape[0]), axis=0)
        keep = states.shape[0]
        d = f.create_dataset("t_substeps", shape=(keep,), dtype="f8", **_filters((keep,)))
        d.attrs["description"] = _DESCRIPTIONS["t_substeps"]
        block = WRITE_ROWS * 128
        for first in range(0, keep, block):
            steps = np.arange(max(first, 1), min(keep, first + block))
            t = T * (steps // s) + (steps % s) * (T / s)
            d[first : first + block] = np.concatenate([[0.0], t]) if first == 0 else t

    def abandon(self) -> None:
        """Close and remove the unfinished file."""
        if self.file is not None:
            try:
                self.file.close()
            except Exception:  # closing what failed must not hide why it failed
                pass
            self.file = None
        try:
            self.part.unlink()
        except FileNotFoundError:
            pass


class StoredResult(Result):
    """A :class:`Result` whose arrays stay in its file until one is used (a streamed run's).

    Each array is read (and kept) on first use, so a figure or a metric loads only the arrays
    it needs; :meth:`forget` drops them again. ``path`` is the file; pickling keeps only the
    path and the small attributes (figure workers read what they draw).
    """

    def __init__(self, path, info, state_names, plant_state_names, rows, substeps=False):
        d = self.__dict__
        d.update(path=Path(path), info=info, state_names=list(state_names))
        d.update(plant_state_names=list(plant_state_names), rows=int(rows))
        d.update(lazy=ARRAYS + SUBSTEP_ARRAYS if substeps else ARRAYS)

    def _steps(self, name: str):
        """A substep array (read on first use), or None: the run did not log them."""
        if name in self.__dict__ or name not in self.__dict__.get("lazy", ()):
            return self.__dict__.get(name)
        return self.__getattr__(name)

    # (Result's dataclass defaults None would hide them from __getattr__)
    t_substeps = property(lambda self: self._steps("t_substeps"))
    state_substeps = property(lambda self: self._steps("state_substeps"))

    def __getattr__(self, name):
        if name in self.__dict__.get("lazy", ARRAYS):
            value = self.read(name)
            self.__dict__[name] = value
            return value
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def read(self, name: str, rows=slice(None)) -> np.ndarray:
        """Dataset ``name`` (rows ``rows``) from the file, not kept."""
        import h5py

        try:
            with h5py.File(self.path, "r") as f:
                return np.array(f[name][rows])
        except (OSError, KeyError) as exc:
            raise ResultFileError(self.path, f"dataset {name!r} cannot be read ({exc})") from None

    def width(self, name: str) -> int:
        """Columns of the array ``name``, from the file (the array is not read)."""
        import h5py

        if name in self.__dict__:
            return self.__dict__[name].shape[1]
        with h5py.File(self.path, "r") as f:
            return f[name].shape[1]

    def forget(self) -> None:
        """Drop the arrays read so far."""
        for name in self.lazy:
            self.__dict__.pop(name, None)

    def __len__(self) -> int:
        return self.rows

    def __repr__(self) -> str:
        return f"StoredResult({str(self.path)!r}, {self.rows} samples, {self.info.get('status')})"

    def __getstate__(self):
        return {k: v for k, v in self.__dict__.items() if k not in self.lazy}

    def __setstate__(self, state):
        self.__dict__.update(state)

    def save(self, path) -> None:
        """Its own file: rewrite the info and names in place; another: copy it there."""
        import shutil

        import h5py

        path = Path(path)
        if not (path.exists() and os.path.samefile(path, self.path)):
            shutil.copyfile(self.path, path)
        with h5py.File(path, "r+") as f:
            _write_attrs(f, self.info, self.state_names, self.plant_state_names)

    def moved(self, path) -> None:
        """The file was renamed to ``path``."""
        self.__dict__["path"] = Path(path)
