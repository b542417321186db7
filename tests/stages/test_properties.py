"""Properties: declaration, values set by hand, inheritance from the parent, initialisation
from the incoming interface state, and forwarding between states (after MTC's
test_properties)."""

from __future__ import annotations

import pytest

from stages import InterfaceState, Propagator, SerialContainer, Source, SubTrajectory, Task
from stages.properties import PropertyMap
from stages.testing import ForwardMock, GeneratorMock, MockState


def test_declared_default_and_value_set_by_hand():
    """A declared default is the value until one is set by hand; unset restores it."""
    p = PropertyMap("s")
    p.declare("speed", type=float, default=0.5, description="speed (m/s)")

    assert 0.5 == p["speed"]
    p["speed"] = 2
    assert 2 == p["speed"]
    p.unset("speed")
    assert 0.5 == p["speed"]


def test_wrong_type_names_the_stage_and_property():
    """Setting a value of the wrong type raises an error naming stage, property and type."""
    p = PropertyMap("task/approach")
    p.declare("distance", type=float)

    with pytest.raises(ValueError, match=r"'distance' of stage 'task/approach' expects float"):
        p["distance"] = "far"
    with pytest.raises(ValueError, match="expects float"):
        p["distance"] = True


def test_undeclared_and_undefined_properties_are_clear_errors():
    """An undeclared name lists the declared ones; an undefined one says where it could come
    from."""
    p = PropertyMap("task/s")
    p.declare("eef", type=str, init_from=Source.PARENT | Source.INTERFACE)

    with pytest.raises(ValueError, match="declared: eef"):
        p["efe"] = "hand"
    with pytest.raises(ValueError, match="the parent does not define 'eef'"):
        p["eef"]


def test_redeclaring_with_another_type_is_refused():
    """A property cannot change its declared type."""
    p = PropertyMap("s")
    p.declare("n", type=int)

    with pytest.raises(ValueError, match="cannot re-declare"):
        p.declare("n", type=str)


class Recorder(Propagator):
    """Forward propagator that records the value of its property ``name`` for every state."""

    def __init__(self, name: str, prop: str = "eef", **options):
        super().__init__(name, direction="forward", **options)
        self.prop = prop
        self.seen: list = []

    def compute_forward(self, start: InterfaceState) -> None:
        self.seen.append(self.properties[self.prop])
        self.send_forward(start, start.state, SubTrajectory(cost=0.0))


def test_property_inherits_from_the_parent():
    """A child declared to inherit takes the parent's value; a value set by hand wins."""
    pick = SerialContainer("pick")
    pick.properties.declare("eef", type=str, default="hand")
    child = Recorder("approach")
    child.properties.declare("eef", type=str, init_from=Source.PARENT)
    manual = Recorder("lift")
    manual.properties.declare("eef", type=str, init_from=Source.PARENT)
    manual.properties["eef"] = "other_hand"
    pick.add(child, manual)
    task = Task("t", GeneratorMock("g"), pick)

    task.plan()

    assert (["hand"], ["other_hand"]) == (child.seen, manual.seen)
    assert "parent" == child.properties.property("eef").source


def test_inheritance_passes_through_containers_that_declare_it():
    """Task -> container -> stage: each level that declares the property passes it down."""
    task = Task("t", GeneratorMock("g"))
    task.properties.declare("group", type=str)
    task.properties["group"] = "arm"
    mid = SerialContainer("mid")
    mid.properties.declare("group", type=str, init_from=Source.PARENT)
    leaf = Recorder("leaf", "group")
    leaf.properties.declare("group", type=str, init_from=Source.PARENT)
    mid.add(leaf)
    task.add(mid)

    task.plan()

    assert ["arm"] == leaf.seen


class GraspGenerator(GeneratorMock):
    """Spawns one state per grasp name, with the grasp as interface-state property."""

    def __init__(self, name: str, grasps: list[str]) -> None:
        super().__init__(name, [0.0] * len(grasps))
        self.grasps = list(grasps)

    def compute(self) -> None:
        self.calls += 1
        self.script.next()
        grasp = self.grasps.pop(0)
        self.spawn(InterfaceState(MockState(), {"grasp": grasp}), SubTrajectory())


def test_property_from_the_interface_and_forwarding():
    """A grasp set on the generator's states reaches later stages: each stage reads it from
    its incoming state, and forwarded_properties copies it onto the states it makes."""
    approach = Recorder("approach", "grasp", forwarded_properties=("grasp",))
    approach.properties.declare("grasp", type=str, init_from=Source.INTERFACE)
    lift = Recorder("lift", "grasp")  # does not forward: the task's end states lack it
    lift.properties.declare("grasp", type=str, init_from=Source.INTERFACE)
    task = Task("t", GraspGenerator("grasps", ["top", "side"]), approach, lift)

    task.plan()

    assert ["top", "side"] == approach.seen
    assert ["top", "side"] == lift.seen
    assert {"top", "side"} == {s.children[1].end.properties["grasp"] for s in task.solutions}
    assert all("grasp" not in s.end.properties for s in task.solutions)


class Mixed(GeneratorMock):
    """Two states: the first carries speed=2.0 as property, the second nothing."""

    def compute(self) -> None:
        self.calls += 1
        self.script.next()
        props = {"speed": 2.0} if self.calls == 1 else {}
        self.spawn(InterfaceState(MockState(), props), SubTrajectory())


def speeds_seen(manual: float | None, parent_value: float | None) -> list[float]:
    parent = SerialContainer("parent")
    parent.properties.declare("speed", type=float, default=parent_value)
    reader = Recorder("reader", "speed")
    reader.properties.declare(
        "speed", type=float, default=0.1, init_from=Source.PARENT | Source.INTERFACE
    )
    if manual is not None:
        reader.properties["speed"] = manual
    parent.add(reader)
    Task("t", Mixed("g", [0.0, 0.0]), parent).plan()
    return reader.seen


def test_precedence_manual_interface_parent_default():
    """Manual beats the interface state, which beats the parent, which beats the default."""
    assert [3.0, 3.0] == speeds_seen(manual=3.0, parent_value=1.0)
    assert [2.0, 1.0] == speeds_seen(manual=None, parent_value=1.0)
    assert [2.0, 0.1] == speeds_seen(manual=None, parent_value=None)


def test_forwarding_keeps_values_the_stage_set():
    """A forwarded property does not overwrite a value the stage set on its new state."""

    class Setter(ForwardMock):
        def compute_forward(self, start: InterfaceState) -> None:
            self.send_forward(start, InterfaceState(start.state, {"grasp": "regrasp"}), 0.0)

    setter = Setter("setter", forwarded_properties=("grasp",))
    task = Task("t", GraspGenerator("grasps", ["top"]), setter)

    task.plan()

    assert "regrasp" == task.solutions[0].end.properties["grasp"]


def test_bad_standard_property_values_are_reported():
    """A negative timeout is reported before planning, with the stage path."""
    task = Task("t", GeneratorMock("g"), ForwardMock("f", timeout=-1.0))

    with pytest.raises(ValueError, match="t/f: timeout must be >= 0"):
        task.check()


def test_properties_export_as_plain_data():
    """to_dict gives value, type, source and description of every property."""
    p = PropertyMap("s")
    p.declare("speed", type=float, default=0.5, description="m/s")
    p.declare("eef", type=str)

    d = p.to_dict()

    assert {"value": 0.5, "type": "float", "source": "default", "description": "m/s"} == d["speed"]
    assert None is d["eef"]["value"]
    assert "undefined" == d["eef"]["source"]


def test_get_reads_the_best_source_and_falls_back_when_undefined():
    """PropertyMap.get: manual, interface, parent, default in that order; the fallback for an
    undeclared or undefined property; None set by hand is a value."""
    props = PropertyMap("s")
    prop = props.declare("speed", type=float, default=0.5)
    props.declare("free")
    assert 0.5 == props.get("speed")
    prop.from_parent = 1.0
    assert 1.0 == props.get("speed")
    prop.from_interface = 2.0
    assert 2.0 == props.get("speed")
    props["speed"] = 3.0
    assert 3.0 == props.get("speed")
    assert "fb" == props.get("free", "fb")
    assert "fb" == props.get("undeclared", "fb")
    props["free"] = None
    assert props.get("free", "fb") is None
    assert props.property("free").defined
