import pytest

from ros_harness import RosGraph


@pytest.fixture
def graph():
    g = RosGraph()
    try:
        yield g
    finally:
        g.close()
