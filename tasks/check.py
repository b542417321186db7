"""``tamp check FILE``: an independent dense check of every segment of a solution file.

It reads only the file (``stages.record.read_solution_file``) and checks, for every complete
solution (or the one ``--solution K`` names):

- **continuity**: each segment starts at the joint vector where the previous one ended
  (1e-6 rad or m), and a segment's states agree with its trajectory's ends;
- **limits**: positions within the joint limits; velocities and accelerations within the
  robot's limits (:data:`LIMIT_SLACK`, 0.5 %, for the timing's round-off);
- **collisions**: every trajectory sampled so densely that no robot point moves more than
  ``resolution`` m (default 5 mm) between samples (twice the chord's bound, for the bend of
  the interpolant), each sample checked by coal's exact distance alone
  (``CollisionChecker.is_valid_exact``, not the planner's compiled sphere and GJK filter),
  in the scene in force for that segment, with only the contacts that scene declares allowed.

Exit status 0 when everything holds, 1 with one line per violation otherwise, 2 for a file
that cannot be read.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["LIMIT_SLACK", "CheckReport", "check_solution_file", "main"]

#: Relative slack on the velocity and acceleration limits: toppra's discretisation overshoots
#: the acceleration limit by up to about 0.13 % between its grid points (measured on the task
#: specs' lowering motions).
LIMIT_SLACK = 5e-3


@dataclass
class CheckReport:
    """What :func:`check_solution_file` found: the violations (one line each), how many
    solutions, segments and states were checked."""

    violations: list[str] = field(default_factory=list)
    solutions: int = 0
    segments: int = 0
    states: int = 0

    def __bool__(self) -> bool:
        return not self.violations

    def to_dict(self) -> dict[str, Any]:
        return {
            "ok": not self.violations,
            "violations": self.violations,
            "solutions": self.solutions,
            "segments": self.segments,
            "states": self.states,
        }


def dense_positions(checker, joint_names, start_q, traj, resolution: float) -> np.ndarray:
    """Full joint vectors along ``traj`` at times so close that, by the checker's lever arms,
    no robot point moves more than ``resolution`` m between neighbours (2x the chord bound)."""
    robot = checker.robot
    idx = [robot.joint_index(j) for j in traj.joint_names]
    times = [0.0]
    base = np.asarray(start_q, dtype=float)
    for k in range(traj.num_samples - 1):
        a, b = base.copy(), base.copy()
        a[idx], b[idx] = traj.positions[k], traj.positions[k + 1]
        n = max(1, int(np.ceil(2.0 * checker.max_displacement(a, b) / resolution)))
        times.extend(np.linspace(traj.times[k], traj.times[k + 1], n + 1)[1:])
    P = traj.position(np.asarray(times))
    Q = np.repeat(base[None, :], len(P), axis=0)
    Q[:, idx] = P
    return Q


def check_solution_file(
    path: str | Path, *, solution: int | None = None, resolution: float = 0.005
) -> CheckReport:
    """Check the solution file at ``path`` (see the module docstring). Raises InputError for
    a file that cannot be read."""
    from stages.record import read_solution_file
    from tamp.core.collision import checker_for

    doc = read_solution_file(path)
    robot = doc.robot.load()
    report = CheckReport()
    chosen = list(doc.successes)
    if solution is not None:
        if not 0 <= solution < len(chosen):
            report.violations.append(f"no solution {solution}: the file has {len(chosen)}")
            return report
        chosen = [chosen[solution]]
    lower, upper = robot.lower, robot.upper
    for s_index, sol in enumerate(chosen):
        report.solutions += 1
        q = np.asarray(doc.initial_q, dtype=float).copy()
        for g_index, seg in enumerate(sol.segments):
            report.segments += 1
            where = f"solution {s_index}, segment {g_index} ({seg.stage_name})"
            if seg.start is not None:
                q_start = np.asarray(doc.state(seg.start).q, dtype=float)
                gap = float(np.max(np.abs(q_start - q)))
                if gap > 1e-6:
                    report.violations.append(
                        f"{where}: starts {gap:.2e} away from the previous end"
                    )
                q = q_start.copy()
            traj = seg.trajectory
            if traj is not None and traj.num_samples:
                idx = [robot.joint_index(j) for j in traj.joint_names]
                gap = float(np.max(np.abs(traj.positions[0] - q[idx])))
                if gap > 1e-6:
                    report.violations.append(
                        f"{where}: the trajectory starts {gap:.2e} away from the state"
                    )
                P = traj.positions
                lo, hi = lower[idx], upper[idx]
                if (P < lo - 1e-9).any() or (P > hi + 1e-9).any():
                    j = int(np.argmax(np.maximum(lo - P, P - hi).max(axis=0)))
                    report.violations.append(f"{where}: {traj.joint_names[j]} leaves its limits")
                if traj.velocities is not None:
                    over = np.abs(traj.velocities) > robot.max_velocity[idx] * (1 + LIMIT_SLACK)
                    if over.any():
                        j = int(np.argmax(over.any(axis=0)))
                        report.violations.append(f"{where}: {traj.joint_names[j]} is too fast")
                if traj.accelerations is not None:
                    limit = robot.max_acceleration[idx] * (1 + LIMIT_SLACK)
                    over = np.abs(traj.accelerations) > limit
                    if over.any():
                        j = int(np.argmax(over.any(axis=0)))
                        report.violations.append(
                            f"{where}: {traj.joint_names[j]} accelerates too hard"
                        )
                scene = doc.scene_of(seg.start) if seg.start is not None else doc.initial_scene
                checker = checker_for(robot, scene)
                Q = dense_positions(checker, traj.joint_names, q, traj, resolution)
                for k, qk in enumerate(Q):
                    report.states += 1
                    if not checker.is_valid_exact(qk):
                        pairs = checker.limit_violation(qk) or ", ".join(
                            f"{a} - {b}" for a, b in checker.colliding_pairs(qk)[:3]
                        )
                        report.violations.append(
                            f"{where}: in collision at sample {k} of {len(Q)}: "
                            f"{pairs or 'joint limits'}"
                        )
                        break
                q[idx] = P[-1]
            if seg.end is not None:
                q_end = np.asarray(doc.state(seg.end).q, dtype=float)
                gap = float(np.max(np.abs(q_end - q)))
                if gap > 1e-6:
                    report.violations.append(f"{where}: ends {gap:.2e} away from its end state")
                q = q_end.copy()
    return report


def main(argv: list[str]) -> int:
    """``tamp check FILE [--solution K] [--resolution M] [--json]``."""
    parser = argparse.ArgumentParser(prog="tamp check", description=__doc__.splitlines()[0])
    parser.add_argument("file", type=Path, help="solution file (JSON)")
    parser.add_argument("--solution", type=int, default=None, help="only this solution (0: best)")
    parser.add_argument("--resolution", type=float, default=0.005, help="m between checked states")
    parser.add_argument("--json", action="store_true", help="print the report as one JSON line")
    args = parser.parse_args(argv)
    if not args.resolution > 0:
        parser.error(f"--resolution must be > 0 m, got {args.resolution}")
    report = check_solution_file(args.file, solution=args.solution, resolution=args.resolution)
    if args.json:
        print(json.dumps(report.to_dict()))
    else:
        for line in report.violations:
            print(line)
        verdict = "ok" if report else f"{len(report.violations)} violation(s)"
        print(
            f"{args.file}: {verdict}: {report.solutions} solution(s), "
            f"{report.segments} segment(s), "
            f"{report.states} state(s) checked"
        )
    return 0 if report else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
