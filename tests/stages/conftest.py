"""Fixtures of the stage framework's tests."""

from __future__ import annotations

import pytest

from stages.step_costs import step_costs


@pytest.fixture(autouse=True)
def _fresh_step_costs():
    """Each test starts without the typical step costs earlier tests measured (a test's plans
    with a deadline must not depend on which tests ran before it)."""
    step_costs.forget()
    yield
    step_costs.forget()
