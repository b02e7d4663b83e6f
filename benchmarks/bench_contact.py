"""Chapter 9's contact job beside the free-motion computed-torque job, in one run (issue 16).

The hybrid wall job: the two-link arm pressing on a wall under hybrid position/force control
(f_d = 10 N, y_d = 0.3 sin(2πt/4)), 10 s at 1 kHz, RK4 at 0.2 ms, on armcontrol's environment
(``ArmInContact``, the compiled loop) and on MuJoCo (its RK4, the law through its Python
method, the contact force from its solver); the free job is bench_closed_loop's row (a): the
PUMA 560 without friction under computed torque (K_p = 100, K_v = 20, q_d = q_n + 0.5
sin(2πt/5)). CPU time, the median of ``--repeats`` runs after a warm-up. Target: the contact
job's real-time factor ≥ 0.5× the free job's.

    python benchmarks/bench_contact.py [--repeats 3] [--seconds 10]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

from armcontrol.control.computed_torque import ComputedTorquePD
from armcontrol.examples import chapter9_setup as setup
from armcontrol.examples.ex_9_hybrid import PERIOD, hybrid, start, wall
from armcontrol.model.arms.puma560 import nominal_configuration, puma560
from armcontrol.sim import RigidArm, simulate
from armcontrol.sim.environments.mujoco_scene import simulate_mujoco
from armcontrol.sim.plants.arm_in_contact import ArmInContact
from armcontrol.trajectory import Sinusoid

TARGET_CONTACT_VS_FREE = 0.5


def cpu(fn, repeats: int) -> float:
    """Median CPU seconds of ``fn()`` over ``repeats`` runs, after one warm-up run."""
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return statistics.median(times)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=10.0)
    args = ap.parse_args(argv)
    T = args.seconds
    law = hybrid()
    # the task reference as a Sinusoid (sampled vectorised by the loops)
    ref = Sinusoid.create([10.0, 0.0], [0.0, 0.3], 4.0)
    plant = ArmInContact(setup.two_link_arm(), (wall(),))
    contact = cpu(lambda: simulate(plant, law, ref, T, q0=start(), period=PERIOD), args.repeats)
    robot = puma560(friction=False)
    ct = ComputedTorquePD.create(robot, 100.0, 20.0)
    free_ref = Sinusoid.create(nominal_configuration(), 0.5, 5.0)
    free = cpu(lambda: simulate(RigidArm(robot), ct, free_ref, T, period=PERIOD), args.repeats)
    mujoco = statistics.median(
        simulate_mujoco(setup.two_link_arm(), (wall(),), law, ref, T, q0=start(),
                        period=PERIOD).cpu_seconds
        for _ in range(args.repeats)
    )  # fmt: skip
    print(f"{T:g} s at 1 kHz, CPU time, median of {args.repeats}")
    print(f"{'job':58s} {'RTF':>7s} {'× free':>7s}")
    for name, c in (
        ("free motion: PUMA 560, computed torque (bench_closed_loop (a))", free),
        ("contact: two-link on a wall, hybrid, armcontrol's environment", contact),
        ("contact: the same on MuJoCo (Python-stepped)", mujoco),
    ):
        print(f"{name:58s} {T / c:7.1f} {free / c:7.2f}")
    ratio = free / contact
    verdict = "met" if ratio >= TARGET_CONTACT_VS_FREE else "MISSED"
    print(f"contact RTF ≥ {TARGET_CONTACT_VS_FREE}× free (issue 16): {ratio:.2f} {verdict}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
