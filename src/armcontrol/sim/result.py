"""The result of a simulation: arrays at the sample instants, and saving / loading them (HDF5)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field, fields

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
    """Samples k = 0 … N of one run (all arrays have N+1 rows).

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
            f.attrs["format"] = FORMAT
            f.attrs["version"] = FORMAT_VERSION
            texts = [
                json.dumps(self.info, default=_jsonable),
                json.dumps(list(self.state_names)),
                json.dumps(list(self.plant_state_names)),
            ]
            for key, text in zip(TEXT_ATTRS, texts, strict=True):
                f.attrs[key] = text
            # strings live in HDF5's global heap, which has no checksum of its own
            f.attrs["text_crc32"] = np.uint32(_crc(texts))
            for name in ARRAYS + SUBSTEP_ARRAYS:
                value = getattr(self, name)
                if value is None:
                    continue
                value = np.asarray(value)
                filters = {}
                if value.size:  # HDF5 cannot chunk an empty array (nothing to check there)
                    rows = max(1, min(value.shape[0], CHUNK_BYTES // max(1, value[:1].nbytes)))
                    filters = dict(
                        chunks=(rows, *value.shape[1:]),
                        compression="gzip",
                        compression_opts=4,
                        shuffle=True,
                        fletcher32=True,
                    )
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


def digital_run_info(
    *, period, substeps, method, duration, controller, actuation, sensors, loop, plant=None
) -> dict:
    """The ``info`` of a digital run (the same keys whichever loop ran it)."""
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
