"""Hardware interfaces: what the servo loop reads (state) and writes (commands), ros2_control's
split into state and command interfaces. One file per backend:

- ``simulated``: armcontrol's own plant, stepped one servo period per cycle (backend a);
- ``mujoco_robot``: MuJoCo as an independent physics engine (backend b);
- ``remote``: a robot in another process reached over a loopback socket (backend c): the
  client; ``socket_robot`` the robot's side (its clock, plant, watchdog, fault injection),
  started by :mod:`armcontrol.platform.robot_server`; ``protocol`` the packets.
"""

from .interface import (
    CommandRejected,
    HardwareFault,
    HardwareInterface,
    LinkLost,
    StateSample,
)

__all__ = ["CommandRejected", "HardwareFault", "HardwareInterface", "LinkLost", "StateSample"]
