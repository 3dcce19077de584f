"""Choose the hand's yaw for a top grasp so that the open hand clears the neighbours.

A top-grasp policy trained on a lone cylinder keeps the yaw it starts with, and a cylinder
is symmetric about its axis, so the runtime is free to turn the hand about the vertical
before the skill starts. Seen from above, the open hand is a rectangle: long along the
closing axis (the Panda's palm is 0.2 m wide), narrow across it. Among neighbours in a
clear-and-place grid the default yaw can put the palm over a tall bottle or a finger on a
cylinder; this picks the yaw whose rectangle keeps the largest gap to every neighbour's
circle. Hand-written: no library plans grasps from a footprint this simple.
"""

from __future__ import annotations

import numpy as np


def footprint_clearance(closing_xy, neighbours, half_length: float, half_width: float) -> float:
    """Smallest gap between the hand rectangle (centred on the target, long side along
    ``closing_xy``) and the neighbours, each ``(dx, dy, radius)`` relative to the target;
    negative when one overlaps. No neighbours: infinite."""
    c = np.asarray(closing_xy, float) / np.linalg.norm(closing_xy)
    gaps = []
    for dx, dy, r in neighbours:
        along = abs(dx * c[0] + dy * c[1]) - half_length
        across = abs(dx * c[1] - dy * c[0]) - half_width
        outside = np.hypot(max(along, 0.0), max(across, 0.0))  # distance from the rectangle
        gaps.append((outside if outside > 0 else max(along, across)) - r)
    return min(gaps, default=float("inf"))


def clear_grasp_yaw(closing_xy, neighbours, half_length: float, half_width: float,
                    enough: float = 0.02, step_deg: float = 5.0) -> float:
    """Turn (rad, about the vertical, within +-90 deg: the hand is symmetric) that maximises
    the footprint's clearance; once clearance passes ``enough`` the smallest turn wins."""
    c0 = np.asarray(closing_xy, float)
    best, best_score = 0.0, -np.inf
    for deg in sorted(np.arange(-90.0, 90.0 + 1e-9, step_deg), key=abs):
        a = np.deg2rad(deg)
        c = np.array([np.cos(a) * c0[0] - np.sin(a) * c0[1], np.sin(a) * c0[0] + np.cos(a) * c0[1]])
        score = min(footprint_clearance(c, neighbours, half_length, half_width), enough)
        if score > best_score + 1e-9:
            best, best_score = a, score
    return float(best)
