import pytest

from tasktune.execution import Executor
from tasktune.spec.loader import load_task


@pytest.fixture(scope="session")
def peg_task():
    return load_task("peg-in-hole")


@pytest.fixture(scope="session")
def executor(peg_task):
    with Executor(peg_task) as ex:
        yield ex
