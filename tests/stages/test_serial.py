"""Serial chains, Alternatives, connectors and monitoring generators, with scripted costs
(after MTC's test_serial, test_container, test_stage and test_mockups)."""

from __future__ import annotations

from stages import Alternatives, InterfaceState, SerialContainer, SubTrajectory, Task, TaskStatus
from stages.testing import (
    INF,
    BackwardMock,
    ConnectMock,
    DelayingWrapper,
    ForwardMock,
    GeneratorMock,
    MockState,
    MonitoringGeneratorMock,
    PropagatorMock,
    ScriptedCosts,
    costs_of,
)


def test_serial_chain_costs_are_sums_in_cost_order():
    """Every chain of a generator and two propagators is a solution costing the sum."""
    task = Task("t", GeneratorMock("g", [1.0, 2.0]), ForwardMock("f", [10.0, 20.0]))
    task.add(ForwardMock("f2", ScriptedCosts.constant(100.0)))

    result = task.plan()

    assert [111.0, 122.0] == result.costs
    assert TaskStatus.EXHAUSTED == result.reason


def test_serial_chain_stage_runs():
    """Each stage computes once per input state: the generator twice, each propagator twice."""
    g = GeneratorMock("g", [1.0, 2.0])
    f = ForwardMock("f", ScriptedCosts.constant(0.0))
    b = BackwardMock("b", ScriptedCosts.constant(0.0))
    task = Task("t", b, g, f)

    task.plan()

    assert (2, 2, 2) == (g.calls, f.calls, b.calls)
    assert [1.0, 2.0] == costs_of(task.solutions)


def test_propagator_failures_end_chains():
    """A failed propagation leaves no solution through that state; failures are kept."""
    f = ForwardMock("f", [0.0, INF, 5.0])
    task = Task("t", GeneratorMock("g", [1.0, 2.0, 3.0]), f)

    task.plan()

    assert [1.0, 8.0] == costs_of(task.solutions)
    assert 1 == f.num_failures
    assert [INF] == costs_of(f.failures)


def test_max_solutions_stops_early():
    """plan(max_solutions=k) stops once k task solutions exist."""
    task = Task("t", GeneratorMock("g", [3.0, 1.0, 2.0]), ForwardMock("f"))

    result = task.plan(2)

    assert TaskStatus.ENOUGH_SOLUTIONS == result.reason
    assert [1.0, 3.0] == result.costs


def test_connect_connect_enumerates_all_chains():
    """Two connectors between three generators: all 3 x 2 x 1 chains (MTC ConnectConnect)."""
    task = Task("t", GeneratorMock("g1", [1.0, 2.0, 3.0]), ConnectMock("c1"))
    task.add(GeneratorMock("g2", [10.0, 20.0]), ConnectMock("c2"), GeneratorMock("g3", [0.0]))

    task.plan()

    assert [11, 12, 13, 21, 22, 23] == costs_of(task.solutions)


def test_connect_connect_unique_enumeration():
    """A failed pair is not retried and every chain appears once (MTC UniqueEnumeration)."""
    task = Task("t", GeneratorMock("g1", [1.0, 2.0, 3.0]))
    c1 = task.add(ConnectMock("c1"))
    task.add(GeneratorMock("g2", [10.0, 20.0]))
    c2 = task.add(ConnectMock("c2", [INF, 0.0, 0.0, 0.0]))
    task.add(GeneratorMock("g3", [100.0, 200.0]))

    task.plan()

    assert [121, 122, 123, 211, 212, 213, 221, 222, 223] == costs_of(task.solutions)
    assert (6, 4) == (c1.calls, c2.calls)


def test_connect_connect_failure_then_nothing():
    """A chain that ends in a propagator without results has no solution (MTC FailSucc)."""
    task = Task("t", GeneratorMock("g1"), ConnectMock("c1", [INF]), GeneratorMock("g2"))
    task.add(ConnectMock("c2"), GeneratorMock("g3"), ForwardMock("f", per_call=0))

    result = task.plan()

    assert not result
    assert [] == costs_of(task.solutions)


def test_connector_tries_best_pairs_first():
    """A connector works on the cheapest pair first: solutions appear in cost order."""
    found = []
    task = Task("t", GeneratorMock("g1", [3.0, 1.0], per_call=2), ConnectMock("c"))
    task.add(GeneratorMock("g2", [20.0, 10.0], per_call=2))
    task.add_solution_listener(lambda s: found.append(s.cost))

    task.plan()

    assert [11.0, 13.0, 21.0, 23.0] == found


def test_alternatives_merge_children_by_cost():
    """Alternatives: every child plans for every state; solutions of all children, by cost."""
    alt = Alternatives("alt")
    f1 = alt.add(ForwardMock("f1", ScriptedCosts.constant(10.0)))
    f2 = alt.add(ForwardMock("f2", ScriptedCosts.constant(5.0)))
    task = Task("t", GeneratorMock("g", [1.0, 2.0]), alt)

    task.plan()

    assert [6.0, 7.0, 11.0, 12.0] == costs_of(task.solutions)
    assert (2, 2) == (f1.calls, f2.calls)
    assert [5.0, 5.0, 10.0, 10.0] == costs_of(alt.solutions)


def test_alternatives_of_generators():
    """Alternatives of generators spawn the states of all of them."""
    alt = Alternatives(
        "alt",
    )
    alt.add(GeneratorMock("g1", [3.0]), GeneratorMock("g2", [1.0, 2.0]))
    task = Task("t", alt, ForwardMock("f"))

    task.plan()

    assert [1.0, 2.0, 3.0] == costs_of(task.solutions)


def test_nested_serial_container_lifts_complete_chains_only():
    """A serial child container contributes only its complete inner chains."""
    inner = SerialContainer("inner")
    inner.add(ForwardMock("a", [1.0, INF]), ForwardMock("b", ScriptedCosts.constant(10.0)))
    task = Task("t", GeneratorMock("g", [100.0, 200.0]), inner)

    task.plan()

    assert [111.0] == costs_of(task.solutions)
    assert [11.0] == costs_of(inner.solutions)


def test_either_way_propagators_compute_in_their_resolved_direction():
    """ANY - GEN - ANY: the first propagator computes backward, the last forward."""
    p1 = PropagatorMock("p1", [1.0])
    p2 = PropagatorMock("p2", [10.0])
    task = Task("t", p1, GeneratorMock("g", [100.0]), p2)

    task.plan()

    assert [111.0] == costs_of(task.solutions)
    assert ("backward", "forward") == (p1.resolved_direction.value, p2.resolved_direction.value)
    assert (1, 1) == (p1.calls, p2.calls)


def test_monitoring_generator_follows_the_monitored_stage():
    """A monitoring generator spawns from every solution of the stage it monitors (MTC reuse)."""
    states = [MockState("s1"), MockState("s2"), MockState("s3")]
    ref = GeneratorMock("ref", [1.0, 2.0, 3.0], states=states)
    mon = MonitoringGeneratorMock("mon", ref)
    con = ConnectMock("con", compatibility=lambda a, b: None if a == b else "different states")
    task = Task("t", ref, con, mon)

    task.plan()

    assert [1.0, 2.0, 3.0] == costs_of(task.solutions)
    assert 3 == mon.calls
    assert 6 == con.num_dropped  # the pairs of different states were never tried
    assert 3 == con.calls


def test_monitoring_generator_outside_the_task_is_reported():
    """A monitoring generator whose monitored stage is not in the task cannot plan."""
    other = GeneratorMock("elsewhere")
    task = Task("t", GeneratorMock("g"), ConnectMock("c"), MonitoringGeneratorMock("mon", other))

    try:
        task.check()
    except ValueError as e:
        message = str(e)
    else:
        message = ""

    assert "not part of this task" in message


def test_stage_solution_callbacks_hear_solutions_and_failures():
    """A stage's solution callback is called for solutions and failures until removed."""
    g = GeneratorMock("g", [1.0, INF, 2.0])
    heard = []
    cb = g.add_solution_callback(lambda s: heard.append(s.cost))
    task = Task("t", g, ForwardMock("f"))

    task.plan(1)
    first = list(heard)
    g.remove_solution_callback(cb)
    task.plan()

    assert [1.0] == first
    assert [1.0] == heard


def test_delaying_wrapper_delays_its_child():
    """DelayingWrapper([1, 0, 2]) lets its child compute at steps 2, 3 and 6 (MTC delayed)."""
    gen = GeneratorMock("g", [1.0, 2.0, 3.0])
    w = DelayingWrapper("delay", [1, 0, 2], gen)
    task = Task("t", w)
    seen = []
    task.add_step_listener(lambda t: seen.append((costs_of(w.solutions), gen.calls)))

    task.plan()

    expected = [
        ([], 0),
        ([1.0], 1),
        ([1.0, 2.0], 2),
        ([1.0, 2.0], 2),
        ([1.0, 2.0], 2),
        ([1.0, 2.0, 3.0], 3),
    ]
    assert expected == seen


def test_plan_starts_fresh_every_time():
    """Planning again resets every stage: same tree and script give the same solutions."""

    def build():
        return Task("t", GeneratorMock("g", [1.0, 2.0]), ForwardMock("f", [5.0, 6.0]))

    task = build()

    assert [6.0, 8.0] == task.plan().costs
    again = build()
    assert [6.0, 8.0] == again.plan().costs
    assert [] == task.plan().costs  # the scripts are used up: nothing new, and nothing stale


def test_generator_may_spawn_distinct_start_and_end():
    """spawn_pair announces a solution that leads from one state to another."""

    class Pair(GeneratorMock):
        def compute(self) -> None:
            self.calls += 1
            self.script.next()
            self.spawn_pair(MockState("a"), MockState("b"), SubTrajectory(cost=4.0))

    p = Pair("pair", [0.0])
    task = Task("t", p, ForwardMock("f"))

    task.plan()
    sol = task.solutions[0]

    assert [4.0] == costs_of(task.solutions)
    assert ("a", "b") == (sol.start.state.scene, sol.end.state.scene)


def test_sending_a_used_state_is_refused():
    """A stage that sends its input state again (instead of a new one) gets a clear error."""

    class Bad(ForwardMock):
        def compute_forward(self, start: InterfaceState) -> None:
            self.send_forward(start, start, 1.0)

    task = Task("t", GeneratorMock("g"), Bad("bad"))

    try:
        task.plan()
    except ValueError as e:
        message = str(e)

    assert "already in use" in message and "t/bad" in message
