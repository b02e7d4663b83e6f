"""Figures of a Result: axes, lines and labels, PNG files, and a diverged run's partial result."""

from __future__ import annotations

import subprocess
import sys
import warnings

import numpy as np
import pytest

from armcontrol.control.base import Controller, tracking_error
from armcontrol.control.pd import PD
from armcontrol.model.arms import get
from armcontrol.sim import Actuation, RigidArm, SimulationError, figures, simulate
from armcontrol.sim.result import Result
from armcontrol.trajectory import Sinusoid

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


class PDWithIntegral(Controller):
    """τ = K_p e + K_v ė + K_i z, ż = e: a controller with a named internal state."""

    def __init__(self, n: int, kp: float, kv: float, ki: float):
        self.n, self.kp, self.kv, self.ki = n, kp, kv, ki

    def state_size(self) -> int:
        return self.n

    def torque(self, t, measurement, reference, state):
        e, ed = tracking_error(measurement, reference)
        return self.kp * e + self.kv * ed + self.ki * state

    def state_rate(self, t, measurement, reference, state):
        return tracking_error(measurement, reference)[0]

    def state_names(self) -> list[str]:
        return [f"∫e{i + 1}" for i in range(self.n)]


@pytest.fixture(scope="module")
def robot():
    return get("two_link")


@pytest.fixture(scope="module")
def run(robot):
    """Digital PD + integral on the planar arm, torque saturated at 40 N m."""
    ref = Sinusoid.create(np.array([0.3, -0.2]), 0.5, 2.0)
    return simulate(
        RigidArm(robot),
        PDWithIntegral(2, 400.0, 40.0, 200.0),
        ref,
        1.0,
        q0=np.array([0.0, 0.0]),
        period=2e-3,
        actuation=Actuation(torque_limit=40.0),
    )


def synthetic(n: int, rows: int = 50) -> Result:
    t = np.linspace(0.0, 1.0, rows)
    q = np.sin(t[:, None] * np.arange(1, n + 1))
    z = np.zeros((rows, n))
    return Result(
        t=t,
        state=np.hstack([q, z]),
        q=q,
        qd=z,
        q_measured=q,
        qd_measured=z,
        q_ref=q + 0.01,
        qd_ref=z,
        qdd_ref=z,
        torque=q,
        torque_commanded=q,
        controller_state=np.zeros((rows, 0)),
        info={"status": "completed", "controller": "none"},
    )


def lines(ax) -> list[str]:
    return [line.get_label() for line in ax.get_lines()]


def test_joint_tracking_has_one_axes_per_joint_with_actual_and_reference(run, robot):
    fig = figures.joint_tracking(run, robot)
    assert len(fig.axes) == 2
    for i, ax in enumerate(fig.axes):
        assert lines(ax) == ["q (actual)", "q_d (reference)"]
        assert ax.get_ylabel() == f"q{i + 1} [rad]"
        np.testing.assert_array_equal(ax.get_lines()[1].get_ydata(), run.q_ref[:, i])
    assert fig.axes[-1].get_xlabel() == "t [s]"
    assert "PDWithIntegral" in fig._suptitle.get_text()


@pytest.mark.parametrize("n", [1, 3, 5, 6])
def test_joint_grid_keeps_exactly_n_axes(n):
    fig = figures.joint_tracking(synthetic(n))
    assert len(fig.axes) == n
    assert all(len(ax.get_lines()) == 2 for ax in fig.axes)
    assert all(ax.get_ylabel().endswith("[rad or m]") for ax in fig.axes)
    assert sum(ax.get_xlabel() == "t [s]" for ax in fig.axes) == min(n, 1 if n <= 3 else 2)


def test_tracking_errors_linear_and_log(run):
    fig = figures.tracking_errors(run)
    (ax,) = fig.axes
    assert lines(ax) == ["joint 1", "joint 2"]
    np.testing.assert_array_equal(ax.get_lines()[1].get_ydata(), run.error[:, 1])
    assert ax.get_yscale() == "linear"
    fig = figures.tracking_errors(run, log=True)
    (ax,) = fig.axes
    assert ax.get_yscale() == "log" and ax.get_ylabel().startswith("|e|")
    np.testing.assert_array_equal(ax.get_lines()[0].get_ydata(), np.abs(run.error[:, 0]))
    exact = synthetic(2)
    exact.q_ref = exact.q.copy()  # zero error: nothing to show on a log scale
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert figures.tracking_errors(exact, log=True).axes[0].get_yscale() == "linear"


def test_torques_show_commanded_where_saturation_cut_it(run, robot):
    assert np.max(np.abs(run.torque_commanded)) > 40.0  # the limit was active
    fig = figures.torques(run, robot)
    assert len(fig.axes) == 2
    for i, ax in enumerate(fig.axes):
        assert lines(ax) == ["applied", "commanded"]
        assert ax.get_ylabel() == f"τ{i + 1} [N m]"
        assert np.max(np.abs(ax.get_lines()[0].get_ydata())) <= 40.0
    unsaturated = figures.torques(synthetic(2))
    assert [len(ax.get_lines()) for ax in unsaturated.axes] == [1, 1]


def test_controller_states_are_labelled_with_state_names(run):
    assert run.state_names == ["∫e1", "∫e2"]
    fig = figures.controller_states(run)
    (ax,) = fig.axes
    assert lines(ax) == ["∫e1", "∫e2"]
    np.testing.assert_array_equal(ax.get_lines()[1].get_ydata(), run.controller_state[:, 1])
    fig = figures.controller_states(run, names=["∫e2"])
    assert lines(fig.axes[0]) == ["∫e2"]
    with pytest.raises(ValueError, match="unknown state names"):
        figures.controller_states(run, names=["theta"])
    with pytest.raises(ValueError, match="no internal state"):
        figures.controller_states(synthetic(2))


def test_end_effector_path_of_a_planar_arm_is_drawn_in_its_plane(run, robot):
    fig = figures.end_effector_path(run, robot)
    (ax,) = fig.axes
    assert ax.name == "rectilinear"  # the two-link arm moves in z = 0: no 3-D axes
    assert lines(ax) == ["actual", "reference"]
    x, y = ax.get_lines()[1].get_data()
    tip = run.end_effector_reference(robot)[:, :3, 3]
    np.testing.assert_allclose(np.column_stack([x, y]), tip[:, :2])
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x [m]", "y [m]")
    assert "in the plane z = 0 m" in fig._suptitle.get_text().replace("\n", " ")
    with pytest.raises(ValueError, match="joints"):
        figures.end_effector_path(synthetic(3), robot)


def test_end_effector_path_of_a_spatial_arm_is_3d():
    arm = get("cylindrical")
    result = synthetic(arm.n)
    fig = figures.end_effector_path(result, arm)
    (ax,) = fig.axes
    assert ax.name == "3d" and lines(ax) == ["actual", "reference"]
    x, y, z = ax.get_lines()[1].get_data_3d()
    tip = result.end_effector_reference(arm)[:, :3, 3]
    np.testing.assert_allclose(np.column_stack([x, y, z]), tip)
    assert (ax.get_xlabel(), ax.get_zlabel()) == ("x [m]", "z [m]")


def test_end_effector_path_from_given_positions_is_the_same_figure(run, robot, tmp_path):
    """The command line passes the tool positions it computed (a figure worker then loads no
    kinematics kernel): the PNG is the same as when the figure computes them itself."""
    from matplotlib.image import imread

    given = (run.end_effector(robot)[:, :3, 3], run.end_effector_reference(robot)[:, :3, 3])
    figures.end_effector_path(run, robot, path=tmp_path / "computed.png")
    figures.end_effector_path(run, robot, path=tmp_path / "given.png", positions=given)
    np.testing.assert_array_equal(imread(tmp_path / "computed.png"), imread(tmp_path / "given.png"))
    with pytest.raises(ValueError, match="positions must be two"):
        figures.end_effector_path(run, robot, positions=(given[0][:-1], given[1]))


def test_figure_shares_balance_the_drawing_cost():
    """Figures are split between the drawing processes by their cost (6 axes > 1 axes > 3-D
    path), every figure exactly once."""
    from armcontrol.config.run import _shares

    tasks = [(name,) for name in ("tracking", "errors", "torques", "end_effector")]
    shares = _shares(tasks, 2)
    assert sorted(i for share in shares for i in share) == [0, 1, 2, 3]
    assert [sorted(tasks[i][0] for i in share) for share in shares] == [
        ["errors", "tracking"],
        ["end_effector", "torques"],
    ]
    assert _shares(tasks[:1], 2) == [[0]]
    assert [sorted(share) for share in _shares(tasks, 1)] == [[0, 1, 2, 3]]


@pytest.mark.slow
def test_save_all_writes_readable_pngs(run, robot, tmp_path):
    paths = figures.save_all(run, tmp_path / "figs", robot)
    names = [p.name for p in paths]
    assert names == ["tracking.png", "errors.png", "torques.png", "states.png", "end_effector.png"]
    for p in paths:
        data = p.read_bytes()
        assert data[:8] == PNG_MAGIC and len(data) > 20_000
    bare = figures.save_all(synthetic(2), tmp_path / "bare")
    assert [p.name for p in bare] == ["tracking.png", "errors.png", "torques.png"]


def test_single_figure_saved_to_path(tmp_path):
    path = tmp_path / "sub" / "e.png"
    figures.tracking_errors(synthetic(2), path=path, dpi=60)
    assert path.read_bytes()[:8] == PNG_MAGIC


@pytest.mark.slow
def test_a_diverged_run_is_saved_loaded_and_plotted(robot, tmp_path):
    ref = Sinusoid.create(np.zeros(2), 0.5, 5.0)
    with pytest.raises(SimulationError) as info:
        simulate(
            RigidArm(robot),
            PD.create(2, -100.0, 5.0, allow_unstable=True),
            ref,
            5.0,
            q0=np.array([0.1, 0.0]),
            period=1e-3,
            state_bound=50.0,
        )
    partial = info.value.result
    assert not partial.completed and 1 < len(partial) < 5001
    partial.save(tmp_path / "diverged.h5")
    loaded = Result.load(tmp_path / "diverged.h5")
    paths = figures.save_all(loaded, tmp_path / "diverged", robot)
    assert len(paths) == 4  # PD has no internal state
    assert all(p.stat().st_size > 20_000 for p in paths)
    assert "stopped" in figures.joint_tracking(loaded)._suptitle.get_text()


@pytest.mark.slow
def test_non_finite_samples_still_plot(robot, tmp_path):
    r = synthetic(2)
    r.q[-3:] = [np.inf, np.nan]
    r.torque[-1] = np.nan
    paths = figures.save_all(r, tmp_path, robot)
    assert len(paths) == 4


def test_bad_input_is_refused(robot):
    with pytest.raises(TypeError, match="Result"):
        figures.joint_tracking({"q": 1})
    with pytest.raises(ValueError, match="joints"):
        figures.torques(synthetic(3), robot)


@pytest.mark.slow
def test_matplotlib_is_lazy_and_pyplot_never_used():
    # a separate interpreter, so that other tests' imports do not count
    script = (
        "import sys, tempfile, numpy as np\n"
        "import armcontrol, armcontrol.sim.figures, armcontrol.sim.metrics\n"
        "print('matplotlib' in sys.modules)\n"
        "from armcontrol.sim import figures\n"
        "from armcontrol.sim.result import Result\n"
        "t = np.linspace(0, 1, 20); q = np.sin(t)[:, None]; z = np.zeros((20, 0))\n"
        "r = Result(t, np.hstack([q, q]), q, q, q, q, q, q, q, q, q, z)\n"
        "figures.save_all(r, tempfile.mkdtemp())\n"
        "print('matplotlib' in sys.modules, 'matplotlib.pyplot' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "True", "False"]


@pytest.mark.slow
def test_plant_states_beyond_q_and_qd_are_plotted_with_their_names(tmp_path):
    """An electrically driven arm's currents get their own figure; the input is in volts."""
    from armcontrol.control import PD
    from armcontrol.model.actuators import DCMotors, ThirdOrderArmWithMotors
    from armcontrol.model.arms import get
    from armcontrol.sim import simulate
    from armcontrol.sim.figures import extra_plant_states, plant_states, save_all
    from armcontrol.sim.plants import ElectricallyDrivenArm
    from armcontrol.trajectory import Sinusoid

    arm = get("two_link")
    motors = DCMotors(torque_constant=0.2, back_emf=0.2, resistance=2.0, inductance=0.01)
    plant = ElectricallyDrivenArm(ThirdOrderArmWithMotors(arm, motors))
    ref = Sinusoid.create([0.4, 0.9], amplitude=0.3, period=2.0)
    res = simulate(plant, PD.create(2, 50.0, 5.0), ref, 0.2, period=1e-3)
    assert extra_plant_states(res) == {"I": [4, 5]}
    fig = plant_states(res)
    ax = fig.axes[0]
    assert [line.get_label() for line in ax.get_lines()] == ["I1", "I2"]
    assert ax.get_ylabel() == "I [A]"
    names = [p.name for p in save_all(res, tmp_path)]
    assert "plant_states.png" in names
    from armcontrol.sim.figures import torques

    assert torques(res).axes[0].get_ylabel() == "v1 [V]"


def test_a_long_run_is_decimated_for_plotting_keeping_every_peak():
    rows = 200_001
    long = synthetic(2, rows)
    rng = np.random.default_rng(0)
    long.q[:, 0] += 0.01 * rng.standard_normal(rows)
    spike = 123_457
    long.q[spike, 1] = 5.0  # one sample far above the rest
    fig = figures.joint_tracking(long)
    for i, ax in enumerate(fig.axes):
        t, q = ax.get_lines()[0].get_data()
        assert len(q) <= 3 * figures.PLOT_POINTS + 1 < rows  # decimated
        assert q.max() == long.q[:, i].max() and q.min() == long.q[:, i].min()
        assert t[0] == long.t[0] and t[-1] == long.t[-1]
        assert np.all(np.diff(t) > 0)
    assert spike in np.searchsorted(long.t, fig.axes[1].get_lines()[0].get_data()[0])
    short = synthetic(2, 500)  # a short run is drawn sample for sample
    np.testing.assert_array_equal(
        figures.joint_tracking(short).axes[0].get_lines()[0].get_ydata(), short.q[:, 0]
    )


def test_a_long_status_title_is_wrapped_not_cut():
    result = synthetic(2)
    result.info["status"] = "stopped at t = 0.123 s: " + " ".join(
        ["the state left state_bound"] * 6
    )
    fig = figures.joint_tracking(result)
    title = fig._suptitle.get_text()
    assert "\n" in title and title.replace("\n", " ").endswith("state_bound)")
    width = max(len(line) for line in title.splitlines())
    assert width <= fig.get_figwidth() * 9.5


def test_the_controller_state_axis_names_its_units(run):
    assert "[SI unit" in figures.controller_states(run).axes[0].get_ylabel()


def test_inside_write_errors_a_figure_that_cannot_be_written_is_recorded(tmp_path):
    (tmp_path / "file").write_text("x")
    blocked = tmp_path / "file" / "e.png"
    with pytest.raises(OSError):
        figures.tracking_errors(synthetic(2), path=blocked)
    with figures.write_errors() as failed:
        figures.tracking_errors(synthetic(2), path=blocked)
    assert list(failed) == [str(blocked)]
