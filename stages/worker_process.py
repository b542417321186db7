"""The program of a stage worker process: ``python -m stages.worker_process FD_IN FD_OUT``.

Started by :class:`stages.worker_pool.WorkerPool`. It reads messages from the pipe ``FD_IN``
and answers on ``FD_OUT`` (pickled tuples, :mod:`multiprocessing.connection` framing):

- ``("robot", config_path)``: load the robot and warm its kernels; answers ``("ready",
  config_path, error or None)``;
- ``("priority", name)``: run the jobs from the next one on at this scheduling priority
  (:func:`lower_priority`; loading and warming a robot stays at the normal one);
- ``("scene", scene_id, value)``: keep a scene (:func:`stages.worker_pool.scene_to_value`);
- ``("job", job_id, MotionJob, scene_id)``: run it; answers ``("done", job_id, result)`` or
  ``("error", job_id, "ExceptionType: message")``, each with the job's CPU seconds last;
- ``("stop",)``, or the pool's end of the pipe closing: exit.
"""

from __future__ import annotations

import pickle
import sys
import time
from multiprocessing.connection import Connection
from typing import Any

__all__ = ["lower_priority", "serve"]


def lower_priority(name: str) -> str:
    """Lower this process's scheduling priority to ``name`` and return what was set:
    ``"idle"`` is Linux's SCHED_IDLE (the process runs only on CPU time that no process of
    normal priority wants, and waking it never takes a core from one); where the system has
    no SCHED_IDLE, the lowest nice value (``"nice"``); ``"normal"`` changes nothing. A process
    cannot raise its priority again (without privileges), so this is done once."""
    import os

    if name != "idle":
        return "normal"
    policy = getattr(os, "SCHED_IDLE", None)
    if policy is not None:
        try:
            os.sched_setscheduler(0, policy, os.sched_param(0))
            return "idle"
        except OSError:
            pass
    try:
        os.nice(19)
        return "nice"
    except OSError:
        return "normal"


def serve(inbox: Connection, outbox: Connection) -> None:
    """Answer the pool's messages until it says stop or goes away."""
    from stages.worker_pool import run_motion_job, scene_from_value
    from tamp.core.robot_model import load_robot
    from tamp.core.scene import Scene
    from tamp.warmup import warm_up

    robots: dict[str, Any] = {}
    scenes: dict[int, Scene] = {}
    priority: str | None = None  # to set before the next job
    while True:
        try:
            message = inbox.recv()
        except (EOFError, OSError):
            return
        kind = message[0]
        if kind == "stop":
            return
        if kind == "robot":
            key = message[1]
            try:
                robot = robots[key] = load_robot(key)
                warm_up(robot)
                outbox.send(("ready", key, None))
            except Exception as error:  # reported to the pool, which raises it there
                outbox.send(("ready", key, f"{type(error).__name__}: {error}"))
        elif kind == "priority":
            priority = message[1]
        elif kind == "scene":
            scenes[message[1]] = scene_from_value(message[2])
        elif kind == "job":
            job_id, job, scene_id = message[1], message[2], message[3]
            if priority is not None:
                lower_priority(priority)
                priority = None
            t0 = time.process_time()
            try:
                result = run_motion_job(job, robots[job.robot], scenes[scene_id])
            except Exception as error:  # a failure of the job, not of the worker
                cpu = time.process_time() - t0
                outbox.send(("error", job_id, f"{type(error).__name__}: {error}", cpu))
            else:
                cpu = time.process_time() - t0
                try:  # (plain pickle, as the pool sends jobs: see WorkerPool.submit)
                    outbox.send_bytes(pickle.dumps(("done", job_id, result, cpu), protocol=5))
                except Exception as error:  # e.g. a result that cannot be pickled
                    outbox.send(("error", job_id, f"cannot send the result: {error}", cpu))


def main(argv: list[str]) -> int:
    """Entry point: the two pipe file descriptors."""
    if len(argv) != 2:
        sys.stderr.write("usage: python -m stages.worker_process FD_IN FD_OUT\n")
        return 2
    serve(Connection(int(argv[0]), writable=False), Connection(int(argv[1]), readable=False))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
