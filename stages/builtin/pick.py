"""Pick: approach an object, grasp it (allow contact, close, attach) and lift it."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from stages.builtin._common import as_names
from stages.builtin.generate_grasp_pose import GenerateGraspPose
from stages.builtin.modify_scene import ModifyScene
from stages.builtin.pick_place_base import GRASP_PROPERTIES, PickPlaceBase
from stages.solvers import CartesianPlanner, Solver
from stages.stage import Stage
from tamp.core.robot_model import RobotModel
from tamp.errors import InputError

__all__ = ["GRASP_PROPERTIES", "Pick"]


class Pick(PickPlaceBase):
    """Picks up ``object`` (MTC's Pick): a serial container of

    1. ``approach object``: :class:`MoveRelative` along the tool's approach axis
       (``approach_direction`` in the tool frame, default the end effector's
       ``approach_axis`` from the robot config) by
       ``approach_min_distance`` to ``approach_max_distance`` m; planned backwards from the
       grasp, so it ends there;
    2. ``grasp pose IK``: :class:`ComputeIK` around the grasp generator (default a
       :class:`GenerateGraspPose` for ``object`` that monitors ``monitored``, with
       ``grasp_options``), up to ``max_ik_solutions`` per grasp;
    3. ``allow contact``: the object may touch the end effector's links and the ``support``
       surfaces (the table it stands on);
    4. ``close gripper``: :class:`Gripper` closing to the grasp's contact positions;
    5. ``attach object``: the object hangs from the end effector's parent link;
    6. ``lift object``: :class:`MoveRelative` along ``lift_direction`` (world, default up) by
       ``lift_min_distance`` to ``lift_max_distance`` m;
    7. ``forbid support contact`` (only with ``support``): collisions with the support count
       again.

    Every stage forwards :data:`GRASP_PROPERTIES`, so the chosen ``grasp`` (a
    :class:`GraspChoice`) reaches the pick's end state and the place after it. The children
    are attributes (``approach``, ``grasp_ik``, ``generator``, ``allow_contact``, ``close``,
    ``attach``, ``lift``, ``forbid_support``), to configure further; a Connect belongs
    before the pick (from the monitored stage's end to the approach's start).
    """

    kind = "pick"

    def __init__(
        self,
        name: str = "pick",
        *,
        object: str,
        monitored: Stage | None = None,
        grasp_generator: Stage | None = None,
        grasp_options: Mapping[str, Any] | None = None,
        support: str | Sequence[str] | None = None,
        approach_direction: Sequence[float] | None = None,
        approach_min_distance: float = 0.05,
        approach_max_distance: float = 0.1,
        lift_direction: Sequence[float] = (0.0, 0.0, 1.0),
        lift_min_distance: float = 0.05,
        lift_max_distance: float = 0.1,
        max_ik_solutions: int = 4,
        min_solution_distance: float = 0.1,
        cartesian: CartesianPlanner | None = None,
        gripper_solver: Solver | None = None,
        robot: RobotModel | None = None,
        eef: str | None = None,
        **options: Any,
    ) -> None:
        super().__init__(
            name,
            object=object,
            cartesian=cartesian,
            gripper_solver=gripper_solver,
            robot=robot,
            eef=eef,
            **options,
        )
        supports = () if support is None else as_names(support, "support")
        fwd = GRASP_PROPERTIES
        self.approach = self._axis_move(
            "approach object", approach_direction, 1.0, approach_min_distance, approach_max_distance
        )
        if grasp_generator is None:
            grasp_generator = GenerateGraspPose(
                "generate grasp pose", monitored, object=object, **dict(grasp_options or {})
            )
        elif grasp_options:
            raise InputError(f"Pick {name!r}: grasp_options go with the default generator only")
        self.generator = grasp_generator
        self.grasp_ik = self._ik(
            "grasp pose IK", grasp_generator, max_ik_solutions, min_solution_distance
        )
        self.allow_contact = ModifyScene("allow contact", forwarded_properties=fwd)
        self.allow_contact.allow_collisions(object)  # the end effector's links
        if supports:
            self.allow_contact.allow_collisions(object, supports)
        self.close = self._gripper("close gripper", "close")
        self.attach = ModifyScene("attach object", forwarded_properties=fwd).attach(object)
        self.lift = self._move(
            "lift object", lift_direction, "world", lift_min_distance, lift_max_distance
        )
        self.forbid_support: ModifyScene | None = None
        stages: list[Stage] = [
            self.approach,
            self.grasp_ik,
            self.allow_contact,
            self.close,
            self.attach,
            self.lift,
        ]
        if supports:
            self.forbid_support = ModifyScene("forbid support contact", forwarded_properties=fwd)
            self.forbid_support.forbid_collisions(object, supports)
            stages.append(self.forbid_support)
        self.add(*stages)

    def set_approach_motion(
        self,
        direction: Sequence[float],
        min_distance: float,
        max_distance: float,
        *,
        reference: str = "frame",
    ) -> Pick:
        """The approach: ``direction`` in the tool frame (``reference="frame"``) or the world,
        between ``min_distance`` and ``max_distance`` m (MTC's setApproachMotion)."""
        self._set_motion(self.approach, direction, min_distance, max_distance, reference)
        return self

    def set_lift_motion(
        self,
        direction: Sequence[float],
        min_distance: float,
        max_distance: float,
        *,
        reference: str = "world",
    ) -> Pick:
        """The lift: ``direction`` in the world (default) or the tool frame, between
        ``min_distance`` and ``max_distance`` m (MTC's setLiftMotion)."""
        self._set_motion(self.lift, direction, min_distance, max_distance, reference)
        return self
