"""Reading a lockstep node's inputs outside the executor (node_support.take_waiting and
run_ready_events): every waiting message is taken, a node being torn down ends the read
quietly, and a real fault is raised instead of being taken for a shutdown."""
import time

import pytest
from std_msgs.msg import Float64

from pwc_msgs_py.node_support import leave_out_of_wait_set, run_ready_events, take_waiting
from pwc_msgs_py.qos import volatile_reliable_qos

pytestmark = pytest.mark.ros


class _FaultyHandle:
    """A subscription / event handle whose middleware call fails for a reason other than
    a destroyed handle."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def take_message(self, *args):
        raise RuntimeError('rmw take failed')

    def add_to_wait_set(self, ws):
        raise RuntimeError('rmw wait set add failed')


class _FaultySub:
    msg_type = Float64
    raw = False
    handle = _FaultyHandle()


class _Node:
    def __init__(self, context):
        self.context = context


def test_every_waiting_message_is_taken_and_a_destroyed_reader_ends_the_read_quietly(graph):
    node = graph.node
    with graph.lock:
        sub = node.create_subscription(Float64, 'take_probe', lambda m: None, volatile_reliable_qos(10))
        handlers = leave_out_of_wait_set(sub)
        pub = node.create_publisher(Float64, 'take_probe', volatile_reliable_qos(10))
    graph.wait_for(lambda: pub.get_subscription_count() >= 1, timeout=10)
    for v in (1.0, 2.0, 3.0):
        pub.publish(Float64(data=v))
    got = []
    deadline = time.monotonic() + 10
    while len(got) < 3 and time.monotonic() < deadline:
        got += [m.data for m, _info in take_waiting(sub, node.context)]
        time.sleep(0.02)
    assert got == [1.0, 2.0, 3.0]
    run_ready_events(node, handlers)          # the events of a live reader: no error
    with graph.lock:
        node.destroy_subscription(sub)
    assert list(take_waiting(sub, node.context)) == []
    run_ready_events(node, handlers)          # destroyed handlers: returns, raises nothing


def test_a_middleware_fault_while_the_node_runs_is_raised_not_taken_for_a_shutdown(graph):
    with pytest.raises(RuntimeError, match='rmw take failed'):
        list(take_waiting(_FaultySub(), graph.node.context))
    with pytest.raises(RuntimeError, match='rmw wait set add failed'):
        run_ready_events(_Node(graph.node.context), [_FaultyHandle()])


def test_the_same_fault_once_the_context_is_shut_down_ends_the_read_quietly(graph):
    import rclpy
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=graph.domain_id)
    ctx.try_shutdown()
    assert list(take_waiting(_FaultySub(), ctx)) == []
    run_ready_events(_Node(ctx), [_FaultyHandle()])


def test_qos_events_taken_out_of_the_wait_set_still_reach_their_callbacks(graph):
    """events_out_of_wait_set / QosEventPoll (every lockstep node): an incompatible-QoS event of a
    publisher, whose handler no executor waits on any more, still reaches its callback."""
    from rclpy.event_handler import PublisherEventCallbacks
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from pwc_msgs_py.node_support import QosEventPoll
    import rclpy
    events = []
    node = rclpy.create_node('qos_poll_probe', context=graph.context)
    try:
        best_effort = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
        node.create_publisher(Float64, 'qos_poll_probe', best_effort,
                              event_callbacks=PublisherEventCallbacks(incompatible_qos=events.append))
        poll = QosEventPoll(node)
        assert poll.handlers and not any(h.callback_group.can_execute(h) for h in poll.handlers)
        with graph.lock:      # a reliable reader cannot match a best-effort writer
            graph.node.create_subscription(Float64, 'qos_poll_probe', lambda m: None,
                                           volatile_reliable_qos(1))
        assert graph.wait_for(lambda: poll(force=True) or events, timeout=10), 'no incompatible-QoS event'
        assert events[0].total_count >= 1
    finally:
        node.destroy_node()
