"""The solution file's ``controller`` (per segment) and ``physics`` (per solution) entries:
they round-trip, older files without them still read, and a malformed one is one clear error
naming the file and the JSON path."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from stages import Controller, Generator, JointTrajectory, Propagator, SubTrajectory, Task
from stages.physics_record import PhysicsRecord, PhysicsTrack
from stages.record import (
    RobotInfo,
    add_physics,
    parse_solution_document,
    read_solution_file,
    solution_document,
)
from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box
from tamp.core.state import RobotState
from tamp.core.transforms import translation
from tamp.errors import InputError

JOINTS = ("j1", "j2", "f1")
ROBOT = RobotInfo("toy", "/nowhere/toy.urdf", (), JOINTS, "/nowhere/toy.yaml")


class Start(Generator):
    def __init__(self, state: RobotState) -> None:
        super().__init__("start")
        self.state, self.done = state, False

    def can_compute(self) -> bool:
        return not self.done

    def compute(self) -> None:
        self.done = True
        self.spawn(self.state, SubTrajectory(comment="start"))


class Move(Propagator):
    """Moves ``joints`` by 0.1 in 1 s, driven by ``controller``."""

    def __init__(self, name: str, joints: tuple[str, ...], controller: Controller | None):
        super().__init__(name, direction="forward")
        self.joints, self.controller = joints, controller

    def compute_forward(self, start) -> None:
        q0 = np.array(start.state.q)
        idx = [JOINTS.index(j) for j in self.joints]
        q1 = q0.copy()
        q1[idx] += 0.1
        traj = JointTrajectory(
            times=np.linspace(0.0, 1.0, 3),
            positions=np.linspace(q0[idx], q1[idx], 3),
            joint_names=self.joints,
        )
        sol = SubTrajectory(traj, cost=1.0, controller=self.controller)
        self.send_forward(start, start.state.with_q(q1), sol)


def _document() -> dict:
    scene = Scene.from_objects(WorldObject("table", Box((1.0, 1.0, 0.1)), translation((0, 0, 0))))
    start = RobotState(scene, np.zeros(3))
    task = Task(
        "toy",
        Start(start),
        Move("transit", ("j1", "j2"), Controller.position()),
        Move("close", ("f1",), Controller.effort(70.0)),
        Move("lower", ("j1", "j2"), Controller.compliant([400.0, 300.0], 20.0)),
        Move("legacy", ("j1",), None),
    )
    result = task.plan(seed=0)
    return solution_document(task, result, ROBOT, start)


@pytest.fixture(scope="module")
def document() -> dict:
    return _document()


def _track(t: int = 3) -> PhysicsTrack:
    return PhysicsTrack(
        t=np.linspace(0.0, 0.1, t),
        objects={"can": np.tile([0.5, 0.0, 0.1, 1.0, 0.0, 0.0, 0.0], (t, 1))},
        liquid={"can": np.zeros((t, 4, 3))},
    )


def test_each_segment_carries_its_controller(document):
    """Position, effort and compliant controllers come back as written; a segment whose
    stage set none reads as None."""
    expected = [
        ("transit", Controller.position()),
        ("close", Controller.effort(70.0)),
        ("lower", Controller.compliant((400.0, 300.0), 20.0)),
        ("legacy", None),
    ]

    best = parse_solution_document(copy.deepcopy(document)).successes[0]

    assert expected == [(s.stage_name, s.controller) for s in best.segments[1:]]


def test_a_file_without_controllers_still_reads(document):
    """Files written before controllers existed have no ``controller`` key."""
    data = copy.deepcopy(document)
    for solution in data["solutions"]:
        for segment in solution["segments"]:
            segment.pop("controller", None)

    best = parse_solution_document(data).successes[0]

    assert [None] * 5 == [s.controller for s in best.segments]


@pytest.mark.parametrize(
    ("controller", "message"),
    [
        ({"type": "torque"}, "controller.type: expected one of position, effort, compliant"),
        ({"type": "effort"}, "controller.force: an effort controller needs a force"),
        ({"type": "effort", "force": -3}, "controller.force: expected a finite number > 0"),
        (
            {"type": "compliant", "stiffness": [1.0, 2.0, 3.0], "damping": 1.0},
            "controller.stiffness: 3 values for a trajectory of 2 joint(s)",
        ),
        ({"type": "compliant", "stiffness": 5.0}, "controller.damping: a compliant controller"),
        ({"type": "position", "force": 5.0}, "a position controller takes type; got force"),
        ("stiff", "controller: expected an object with a 'type'"),
    ],
)
def test_a_malformed_controller_names_the_file_and_the_path(document, controller, message):
    """One InputError: file, JSON path of the segment's controller, what was expected."""
    data = copy.deepcopy(document)
    data["solutions"][0]["segments"][1]["controller"] = controller

    with pytest.raises(InputError) as error:
        parse_solution_document(data, "plan.json")

    assert str(error.value).startswith("plan.json: $.solutions[0].segments[1].controller")
    assert message in str(error.value)


def test_a_controller_on_a_scene_change_or_state_is_refused(document):
    """Only a trajectory is driven."""
    data = copy.deepcopy(document)
    data["solutions"][0]["segments"][0]["controller"] = {"type": "position"}

    with pytest.raises(InputError, match=r"segments\[0\]\.controller: only a trajectory"):
        parse_solution_document(data, "plan.json")


def test_a_sub_trajectory_checks_its_controller():
    """The public seam refuses a controller without a trajectory and gains of the wrong
    length."""
    traj = JointTrajectory(times=[0.0, 1.0], positions=[[0.0], [0.1]], joint_names=("j1",))

    with pytest.raises(InputError, match="has none"):
        SubTrajectory(controller=Controller.position())
    with pytest.raises(InputError, match="2 values for a trajectory of 1 joint"):
        SubTrajectory(traj, controller=Controller.compliant([1.0, 2.0], 1.0))


def test_physics_is_stored_and_read_back(document, tmp_path):
    """``add_physics`` keeps the verdict, the reasons, the first drift and the track."""
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(document))
    solution_id = document["solutions"][0]["id"]
    record = PhysicsRecord("failure", ("can: 3.0 cm off; segment 2 ('close')",), 2, 7.5, _track())

    add_physics(path, {solution_id: record})
    physics = read_solution_file(path).successes[0].physics

    assert physics is not None and not physics
    assert ("failure", 2, 7.5) == (physics.verdict, physics.first_drift_segment, physics.sim_speed)
    assert record.reasons == physics.reasons
    assert (3, 7) == physics.track.objects["can"].shape
    assert (3, 4, 3) == physics.track.liquid["can"].shape
    assert physics.track.t.tolist() == pytest.approx([0.0, 0.05, 0.1])


def test_a_file_without_physics_reads_none(document):
    """The entry is optional."""
    assert None is parse_solution_document(copy.deepcopy(document)).successes[0].physics


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda p: p.update(verdict="maybe"), "physics.verdict: expected one of success, failure"),
        (lambda p: p.update(reasons="slipped"), "physics.reasons: expected an array of strings"),
        (lambda p: p.update(first_drift_segment=99), "segment 99 does not exist"),
        (lambda p: p.update(sim_speed=None), "physics.sim_speed: expected a number >= 0"),
        (lambda p: p.pop("track"), "physics.track: expected an object"),
        (lambda p: p["track"].update(t=[0.2, 0.1, 0.0]), "track.t: sample times must not"),
        (
            lambda p: p["track"]["objects"].update(can=[[0.0] * 7]),
            "track.objects.can: expected 3 rows of 7 numbers",
        ),
        (
            lambda p: p["track"]["liquid"].update(can=[[[0.0, 0.0]]] * 3),
            "track.liquid.can: expected 3 samples",
        ),
    ],
)
def test_malformed_physics_names_the_file_and_the_path(document, edit, message):
    """One InputError naming the file and ``$.solutions[0].physics...``."""
    data = copy.deepcopy(document)
    physics = PhysicsRecord("success", (), None, 9.0, _track()).to_dict()
    edit(physics)
    data["solutions"][0]["physics"] = physics

    with pytest.raises(InputError) as error:
        parse_solution_document(data, "plan.json")

    assert str(error.value).startswith("plan.json: $.solutions[0].physics")
    assert message in str(error.value)


def test_add_physics_refuses_an_unknown_solution(document, tmp_path):
    """The id must be one of the file's solutions; the file is left as it was."""
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(document))
    before = path.read_text()

    with pytest.raises(InputError, match="no solution with id 999"):
        add_physics(path, {999: PhysicsRecord("success", (), None, 1.0, _track())})

    assert before == path.read_text()
