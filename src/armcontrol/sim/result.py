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
        """Write an HDF5 file: one dataset per array, with units; settings as attributes."""
        import h5py

        with h5py.File(path, "w") as f:
            f.attrs["format"] = "armcontrol.sim.Result"
            f.attrs["version"] = 1
            f.attrs["info"] = json.dumps(self.info, default=_jsonable)
            f.attrs["state_names"] = json.dumps(list(self.state_names))
            f.attrs["plant_state_names"] = json.dumps(list(self.plant_state_names))
            for name in ARRAYS + SUBSTEP_ARRAYS:
                value = getattr(self, name)
                if value is None:
                    continue
                d = f.create_dataset(name, data=value)
                d.attrs["description"] = _DESCRIPTIONS[name]

    @classmethod
    def load(cls, path) -> Result:
        import h5py

        with h5py.File(path, "r") as f:
            if f.attrs.get("format") != "armcontrol.sim.Result":
                raise ValueError(f"{path} is not an armcontrol result file")
            arrays = {name: np.array(f[name]) for name in ARRAYS}
            arrays.update({name: np.array(f[name]) for name in SUBSTEP_ARRAYS if name in f})
            info = json.loads(f.attrs["info"])
            names = json.loads(f.attrs["state_names"])
            plant_names = json.loads(f.attrs.get("plant_state_names", "[]"))
        return cls(**arrays, state_names=names, info=info, plant_state_names=plant_names)

    def slice(self, stop: int) -> Result:
        """The first ``stop`` samples."""
        kw = {f.name: getattr(self, f.name) for f in fields(self)}
        for name in ARRAYS:
            kw[name] = kw[name][:stop]
        kw["state_names"] = list(self.state_names)
        kw["plant_state_names"] = list(self.plant_state_names)
        kw["info"] = dict(self.info)
        if self.t_substeps is not None:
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
