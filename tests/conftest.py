"""Fixtures shared by the test modules: the paper config and the objects built from it."""

from __future__ import annotations

import pytest
from paper_data import CONFIG_PATH

from stt.config.validate import load_config
from stt.core.task import system_bounds_from_config, task_from_config


@pytest.fixture(scope="session")
def config() -> dict:
    """``config/config.yaml``, validated, with the schema's defaults filled in."""
    return load_config(CONFIG_PATH)


@pytest.fixture(scope="session")
def task(config):
    return task_from_config(config)


@pytest.fixture(scope="session")
def bounds(config, task):
    return system_bounds_from_config(config, task.m)


#: The longest files, longest first (seconds of one process, `pytest --durations=0` on two
#: cores): each runs whole workflows. Under ``--dist loadfile --no-loadscope-reorder`` (make
#: test) files are handed out in collection order, so the longest go first and the two
#: processes end on short files together rather than one waiting for the other's last long
#: one. Only the order changes, never what runs.
LONGEST_FIRST = ("test_population_workflow.py", "test_workflow.py", "test_scenarios.py", "test_cluster.py",
                 "test_population_scenarios_workflow.py", "test_sweep.py", "test_workflow_3d.py", "test_docs.py",
                 "test_workflow_methods.py", "test_systems.py")


def pytest_collection_modifyitems(config, items):
    """The files of LONGEST_FIRST first, in its order, then the other files with a workflow or
    cluster test, then the rest; the order inside a file is kept."""
    heavy = {item.path for item in items if item.get_closest_marker("workflow") or item.get_closest_marker("cluster")}
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: (rank.get(item.path.name, len(rank)), item.path not in heavy))
