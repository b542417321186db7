"""Pick: approach an object, grasp it (allow contact, close, attach) and lift it."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from stages.builtin._common import (
    as_names,
    declare_object_properties,
    resolve_eef,
    resolve_robot,
)
from stages.builtin.compute_ik import ComputeIK
from stages.builtin.generate_grasp_pose import GenerateGraspPose
from stages.builtin.gripper import Gripper
from stages.builtin.modify_scene import ModifyScene
from stages.builtin.move_relative import MoveRelative
from stages.container import SerialContainer
from stages.solvers import CartesianPlanner, JointInterpolationPlanner, Solver
from stages.stage import Stage
from tamp.core.robot_model import RobotModel
from tamp.errors import InputError

__all__ = ["GRASP_PROPERTIES", "Pick"]

#: Properties the grasp generator puts on its states and the pick's stages carry on.
GRASP_PROPERTIES = ("object", "grasp", "target_pose")


class Pick(SerialContainer):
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
        super().__init__(name, **options)
        declare_object_properties(self, "pick", object, robot, eef)
        supports = () if support is None else as_names(support, "support")
        cartesian = CartesianPlanner() if cartesian is None else cartesian
        fwd = GRASP_PROPERTIES

        # None: the end effector's approach axis, known once the robot is (see init)
        self._approach_from_config = approach_direction is None
        self.approach = MoveRelative(
            "approach object",
            (0.0, 0.0, 1.0) if approach_direction is None else approach_direction,
            reference="frame",
            min_distance=approach_min_distance,
            max_distance=approach_max_distance,
            solver=cartesian,
            forwarded_properties=fwd,
        )
        if grasp_generator is None:
            grasp_generator = GenerateGraspPose(
                "generate grasp pose", monitored, object=object, **dict(grasp_options or {})
            )
        elif grasp_options:
            raise InputError(f"Pick {name!r}: grasp_options go with the default generator only")
        self.generator = grasp_generator
        self.grasp_ik = ComputeIK(
            "grasp pose IK",
            grasp_generator,
            max_ik_solutions=max_ik_solutions,
            min_solution_distance=min_solution_distance,
            forwarded_properties=fwd,
        )
        self.allow_contact = ModifyScene("allow contact", forwarded_properties=fwd)
        self.allow_contact.allow_collisions(object)  # the end effector's links
        if supports:
            self.allow_contact.allow_collisions(object, supports)
        self.close = Gripper(
            "close gripper", "close", solver=gripper_solver or JointInterpolationPlanner(),
            forwarded_properties=fwd,
        )  # fmt: skip
        self.attach = ModifyScene("attach object", forwarded_properties=fwd).attach(object)
        self.lift = MoveRelative(
            "lift object",
            lift_direction,
            reference="world",
            min_distance=lift_min_distance,
            max_distance=lift_max_distance,
            solver=cartesian,
            forwarded_properties=fwd,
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
        self._approach_from_config = False
        self.approach.set_motion(
            direction, reference=reference, min_distance=min_distance, max_distance=max_distance
        )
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
        self.lift.set_motion(
            direction, reference=reference, min_distance=min_distance, max_distance=max_distance
        )
        return self

    def init(self) -> None:
        super().init()
        if self._approach_from_config:  # runs before the children's init
            axis = resolve_eef(self, resolve_robot(self)).approach_axis
            self.approach.properties["direction"] = tuple(float(v) for v in axis)

    def set_monitored_stage(self, stage: Stage) -> Pick:
        """The stage whose end states the grasp generator starts from."""
        self.generator.monitored = stage  # type: ignore[attr-defined]
        return self
