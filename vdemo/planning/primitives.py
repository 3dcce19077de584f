"""Predefined primitives named by the skill specs (``callable: module:function``).

They run against an execution runtime (``vdemo.deploy.runtime.Runtime``), which provides
``move_to(location)`` and ``open_gripper(obj)``, each returning ``(success, reason)``: the
primitives themselves hold no robot knowledge, so any runtime implementing those two calls
can execute them.
"""

from __future__ import annotations

from typing import Protocol


class PrimitiveRuntime(Protocol):
    def move_to(self, location: str) -> tuple[bool, str]: ...

    def open_gripper(self, obj: str) -> tuple[bool, str]: ...


PRIMITIVES = ("move", "release")  # the callables a skill spec may name (``vdemo.planning.primitives:<name>``)


def move(runtime: PrimitiveRuntime, loc1: str, loc2: str) -> tuple[bool, str]:
    """move(loc1, loc2): the end effector goes from loc1 (where it is) to loc2."""
    return runtime.move_to(loc2)


def release(runtime: PrimitiveRuntime, obj: str) -> tuple[bool, str]:
    """release(obj): open the gripper where the robot is and let obj go."""
    return runtime.open_gripper(obj)
