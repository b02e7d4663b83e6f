"""Independent oracles: the same arm built in Pinocchio from its DH / URDF description.

The conversion reads the Robot's *description* (DH fields, link inertias), never armcontrol's
compiled chain, so an error in armcontrol's compilation cannot cancel out.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from armcontrol.model import Robot


def _rz(t):
    return pin.SE3(pin.utils.rotate("z", t), np.zeros(3))


def _rx(t):
    return pin.SE3(pin.utils.rotate("x", t), np.zeros(3))


def _t(x, y, z):
    return pin.SE3(np.eye(3), np.array([x, y, z], dtype=float))


def to_pinocchio(robot: Robot) -> pin.Model:
    """A Pinocchio model of a DH robot: joint i about/along its z, link inertias re-expressed."""
    model = pin.Model()
    model.gravity.linear = np.array(robot.gravity)
    parent = 0
    prev_post = pin.SE3(robot.base[:3, :3].copy(), robot.base[:3, 3].copy())
    for i, L in enumerate(robot.links):
        if robot.convention == "standard":
            pre = _t(0, 0, L.d) * _rz(L.theta)
            post = _t(L.a, 0, 0) * _rx(L.alpha)
        elif robot.convention == "modified":
            pre = _rx(L.alpha) * _t(L.a, 0, 0) * _rz(L.theta) * _t(0, 0, L.d)
            post = pin.SE3.Identity()
        else:
            raise ValueError("to_pinocchio handles DH robots; URDF robots load with pin directly")
        placement = prev_post * pre
        joint = pin.JointModelRZ() if L.joint == "R" else pin.JointModelPZ()
        jid = model.addJoint(parent, joint, placement, f"j{i + 1}")
        # link inertia given in the link frame; the joint frame sees it through `post`
        Y = pin.Inertia(L.mass, np.array(L.com), np.array(L.inertia))
        model.appendBodyToJoint(jid, post.act(Y), pin.SE3.Identity())
        prev_post = post
        parent = jid
    return model
