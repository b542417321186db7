"""pybullet, imported and connected without writing to the process's standard output.

pybullet's C code prints to the C-level stdout: a banner when the module is imported, and every
connection option when a client starts with options. Our command-line tools promise that their
last stdout line is a JSON object, so that text is sent to stderr (the banner) or dropped (the
option echo). A DIRECT client is started with a 1x1 pixel software renderer: the default
framebuffer costs more than half of the connection time, and the trials never render.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
from collections.abc import Iterator, Sequence
from types import ModuleType

import numpy as np

__all__ = ["apply_finger_contact", "connect_direct", "gear_fingers", "pybullet"]

_libc = ctypes.CDLL(None)


@contextlib.contextmanager
def _c_stdout_to(fd: int) -> Iterator[None]:
    """Point file descriptor 1 at ``fd`` while the block runs, flushing C and Python buffers on
    both sides so nothing written before or inside the block lands in the wrong place."""
    with contextlib.suppress(Exception):
        sys.stdout.flush()
    _libc.fflush(None)
    saved = os.dup(1)
    try:
        os.dup2(fd, 1)
        yield
    finally:
        _libc.fflush(None)
        os.dup2(saved, 1)
        os.close(saved)


def _import() -> ModuleType:
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    try:
        with _c_stdout_to(2):
            import pybullet as module
    except OSError:  # no usable descriptors (an embedded interpreter): import as is
        import pybullet as module
    return module


pybullet = _import()

_devnull = os.open(os.devnull, os.O_WRONLY)


def connect_direct() -> int:
    """Start a new DIRECT pybullet client and return its id."""
    with _c_stdout_to(_devnull):
        client = pybullet.connect(pybullet.DIRECT, options="--width=1 --height=1")
    if client < 0:
        raise RuntimeError("pybullet could not start a DIRECT client")
    return client


def gear_fingers(
    body: int,
    fingers: list[int],
    open_values: Sequence[float],
    closed_values: Sequence[float],
    *,
    max_force: float,
    client: int,
) -> None:
    """Couple every finger joint of ``body`` to the first with a gear constraint, in the
    ratio of their travels (open - closed, m): pybullet ignores URDF ``<mimic>``, and two
    squeezing motors alone leave the pair free to slide sideways together, so a held object
    walks to one finger's limit. ``max_force`` (N) caps the coupling."""
    travel = np.asarray(open_values, dtype=float) - np.asarray(closed_values, dtype=float)
    for joint, ratio in zip(fingers[1:], travel[1:] / travel[0], strict=True):
        gear = pybullet.createConstraint(
            body,
            fingers[0],
            body,
            joint,
            pybullet.JOINT_GEAR,
            [1.0, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            physicsClientId=client,
        )
        pybullet.changeConstraint(
            gear, gearRatio=-float(ratio), maxForce=max_force, erp=0.8, physicsClientId=client
        )


def apply_finger_contact(
    body: int, links: Sequence[int], contact: dict[str, float], *, client: int
) -> None:
    """Give the finger ``links`` of ``body`` the pad ``contact`` of the robot config
    (``lateral_friction``, ``spinning_friction``, ``stiffness`` in N/m with ``damping`` in
    N s/m; what it leaves out keeps the URDF's values), and anchor their friction: without an
    anchor pybullet's friction lets a steadily loaded contact creep, and a held object slides
    out of pads that should hold it (the Panda's URDF asks for the anchor itself)."""
    options: dict[str, float] = {"frictionAnchor": 1}
    if "lateral_friction" in contact:
        options["lateralFriction"] = contact["lateral_friction"]
    if "spinning_friction" in contact:
        options["spinningFriction"] = contact["spinning_friction"]
    if "stiffness" in contact:
        options["contactStiffness"] = contact["stiffness"]
        options["contactDamping"] = contact["damping"]
    for link in links:
        pybullet.changeDynamics(body, link, physicsClientId=client, **options)
