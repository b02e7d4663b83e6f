"""The jobs of bench_closed_loop's row (h): one controller per family on the PUMA 560 job.

Each is the computed-torque job's arm, reference, sample period and RK4 (see
bench_closed_loop.py), with the controller of its family; each is timed beside the
computed-torque row in one process. Gains are chosen so that every law is stable at T = 1 ms on
the PUMA's light wrist (M_66 ≈ 4e-5 kg m²): a gain that multiplies a velocity error is scaled
by M̂(q_n) where the law does not already multiply by M̂. The arm-with-motors job drives
``MotorDrivenArm`` (voltages; inductance neglected) with computed torque on the arm-plus-motor
model, written as a user's kernel.
"""

from __future__ import annotations

import numpy as np
from numba import njit

import armcontrol.model as am
from armcontrol.control import ComputedTorquePID, LawController, pack
from armcontrol.control.adaptive import LinearParametrisation, PassivityBasedAdaptive, SlotineLi
from armcontrol.control.computed_torque import model_torque
from armcontrol.control.neural import TwoLayerNN
from armcontrol.control.pd_gravity import PDGravity
from armcontrol.control.reduced_computation import DesiredCompensation, RepetitiveControl
from armcontrol.control.robust import BoundingFunction, SlotineSlidingMode, SpongSaturation
from armcontrol.control.triple_step import RigidArmForm, TripleStep
from armcontrol.model.actuators import ArmWithMotors, DCMotors
from armcontrol.model.arms.puma560 import nominal_configuration
from armcontrol.model.kernels import CHAIN_WIDTH, gravity_torque
from armcontrol.sim import RigidArm
from armcontrol.sim.plants import MotorDrivenArm
from armcontrol.sim.plants.motor_driven_arm import equivalent_chain

PAYLOAD = 2.0  # kg, for the adaptive jobs (unknown to the controller)
#: PUMA drive data (Corke's Robotics Toolbox): K_T/R_a etc. of a typical PUMA motor
PUMA_MOTORS = DCMotors(torque_constant=0.2, back_emf=0.2, resistance=1.6, damping=1e-3)


@njit(cache=True)
def pd_gravity_kernel(t, period, measured, reference, state, params, work):
    """A user's PD + gravity: τ = K_p e + K_v ė + G(q) with diagonal gains (params: K_p (n),
    K_v (n), the model chain)."""
    n = measured.q.shape[0]
    kp = params[:n]
    kv = params[n : 2 * n]
    chain = params[2 * n :].reshape((n + 1, CHAIN_WIDTH))
    tau = np.empty(n)
    gravity_torque(chain, measured.q, tau)
    for i in range(n):
        tau[i] += kp[i] * (reference[0, i] - measured.q[i]) + kv[i] * (
            reference[1, i] - measured.qd[i]
        )
    return tau, state


@njit(cache=True)
def computed_voltage_kernel(t, period, measured, reference, state, params, work):
    """Computed torque on the arm-plus-motor model, in volts: v = K'⁻¹[M_tot(q)(q̈_d + K_v ė
    + K_p e) + N_tot(q, q̇)] (params: K_p, K_v (scalars), K' (n), the equivalent chain)."""
    n = measured.q.shape[0]
    kp, kv = params[0], params[1]
    gain = params[2 : 2 + n]
    chain = params[2 + n :].reshape((n + 1, CHAIN_WIDTH))
    acc = np.empty(n)
    for i in range(n):
        acc[i] = (
            reference[2, i]
            + kv * (reference[1, i] - measured.qd[i])
            + kp * (reference[0, i] - measured.q[i])
        )
    tau = np.empty(n)
    model_torque(chain, measured.q, measured.qd, acc, tau)
    for i in range(n):
        tau[i] /= gain[i]
    return tau, state


def target(name: str) -> tuple[float, int]:
    """(least RTF ratio to the computed-torque job, the issue that sets it) of a family row:
    0.6 for every family (issues 10, 15), 0.33 for the neural network (issue 15)."""
    if "NN" in name:
        return 0.33, 15
    return 0.6, 15 if ("DCAL" in name or "repetitive" in name) else 10


def wrist_scale(robot: am.Robot) -> np.ndarray:
    """diag M(q_n): per-joint inertia, for gains on velocities where the law does not multiply
    by M̂."""
    return np.diag(am.inertia(robot, nominal_configuration()))


def jobs(robot: am.Robot, kp: float, kv: float):
    """[(name, plant, controller)], the family rows; ``robot`` is the exact model."""
    m = wrist_scale(robot)
    M = am.inertia(robot, nominal_configuration())
    kv_sl = 10.0 * am.inertia(robot, nominal_configuration())
    payload_plant = RigidArm(robot.with_payload(PAYLOAD))
    motors = ArmWithMotors(robot, PUMA_MOTORS)
    chain = equivalent_chain(
        robot, motors.reflected_inertia, motors.reflected_damping,
        np.abs(motors.gear) * motors.motors.coulomb,
    )  # fmt: skip
    return [
        ("CT-PID (ch. 4), K_i = 50", RigidArm(robot),
         ComputedTorquePID.create(robot, kp, kv, 50.0)),
        ("sliding mode, saturation (ch. 5, thm 5.3-2)", RigidArm(robot),
         SlotineSlidingMode.create(robot, 10.0, 10.0 * m, "saturation", width=1.0)),
        ("Spong saturation type (ch. 5, thm 5.3-4)", RigidArm(robot),
         SpongSaturation.create(robot, kp * m, kv * m, BoundingFunction(1e-4, 1e-4), 0.05,
                                q=np.eye(2 * robot.n))),
        ("passivity-based adaptive (ch. 6), payload", payload_plant,
         PassivityBasedAdaptive.create(LinearParametrisation.payload(robot), 10.0, kv_sl, 2.0,
                                       theta0=[0.0])),
        ("Slotine–Li (ch. 6), payload", payload_plant,
         SlotineLi.create(LinearParametrisation.payload(robot), 10.0, kv_sl, 2.0, theta0=[0.0])),
        ("triple step, three literal parts (Yu et al.)", RigidArm(robot),
         TripleStep.create(RigidArmForm(robot))),
        ("PD + gravity, built in (ch. 4)", RigidArm(robot),
         PDGravity.create(robot, kp * m, kv * m)),
        ("PD + gravity, a user's numba kernel", RigidArm(robot),
         LawController.create(pd_gravity_kernel, pack(kp * m, kv * m, robot.kin.chain),
                              n=robot.n, name="pd_gravity_kernel")),
        ("arm with DC motors (voltages), computed torque", MotorDrivenArm(motors),
         LawController.create(computed_voltage_kernel,
                              pack(kp, kv, motors.input_gain, chain), n=robot.n)),
        ("DCAL (ch. 7, table 7.2.1), payload", payload_plant,
         DesiredCompensation.create(LinearParametrisation.payload(robot), 20.0 * M, 400.0 * M,
                                    5.0, 2.0, lam=10.0, theta0=[0.0])),
        ("repetitive control (ch. 7, table 7.2.2), 5 s period", RigidArm(robot),
         RepetitiveControl.create(robot.n, 5.0, 1e-3, 20.0 * M, 400.0 * M, 0.0,
                                  100.0 * m, lam=10.0)),
        ("two-layer NN, 10 hidden (ch. 8, thm 8.5-1)", RigidArm(robot),
         TwoLayerNN.create(robot.n, 10, 5.0, 20.0 * m, 50.0, 10.0, 0.01, 0.005 * m, 10.0,
                           H=5 * m, seed=1)),
    ]  # fmt: skip
