"""How far an arm's hand trails a moving IK target: the figure the training world's
embodiment randomisation draws the weld's time constant against (``env.embodiment``)."""

from __future__ import annotations

import mujoco
import numpy as np

from vdemo.deploy.arm import Robot
from vdemo.deploy.tabletop import build_tabletop

AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "down": (0.0, 0.0, -1.0)}


def tracking_trail(rcfg, *, feedforward: bool, speed: float = 0.1, decision: float = 0.05,
                   decisions: int = 30, settle: int = 10) -> dict[str, tuple[float, float]]:
    """Per axis of ``AXES``: mean distance (m) from the EE site to its target, and the IK's own
    remaining error, once settled, while the target moves at ``speed`` m/s from the home pose
    with the orientation held (the skills' M_P is 5 mm per 0.05 s decision: 0.1 m/s)."""
    spec = build_tabletop(rcfg, [], (0.5, -0.3))
    model = spec.compile()
    data = mujoco.MjData(model)
    robot = Robot(rcfg, model, data, spec)
    robot.velocity_feedforward = feedforward
    substeps = max(1, round(decision / model.opt.timestep))
    out = {}
    for name, axis in AXES.items():  # each from the home pose
        robot.reset_home()
        mujoco.mj_step(model, data, 50)
        quat = data.xquat[robot.ids.ee_body].copy()
        target = robot.site_pose()[0]
        trail, ik = [], []
        for k in range(decisions):
            target = target + speed * decision * np.asarray(axis)
            err = robot.solve_ik(target, quat, decision)
            robot.step(substeps)
            if k >= settle:
                trail.append(np.linalg.norm(robot.site_pose()[0] - target))
                ik.append(err)
        out[name] = (float(np.mean(trail)), float(np.mean(ik)))
    return out
