"""run_node's shutdown (node_support._run_shutdown) without rclpy: a hook that raises is
reported on stderr by name with its traceback, and the hooks after it, the node's
on_shutdown() and destroy_node() still run."""
from pwc_msgs_py import node_support


class FakeNode:
    """Records the order of its shutdown calls; its first registered stop raises."""

    def __init__(self, calls):
        self.calls = calls

    def stop_link(self):
        self.calls.append('stop_link')

    def stop_writer(self):
        self.calls.append('stop_writer')
        raise RuntimeError('writer thread did not join')

    def on_shutdown(self):
        self.calls.append('on_shutdown')

    def destroy_node(self):
        self.calls.append('destroy_node')


def test_a_raising_hook_is_logged_and_the_later_hooks_still_run(capsys, monkeypatch):
    calls = []
    node = FakeNode(calls)
    monkeypatch.setattr(node_support, '_shutdown_hooks', [])
    node_support.add_shutdown_hook(node.stop_link)
    node_support.add_shutdown_hook(node.stop_writer)   # runs first (last registered)
    node_support._run_shutdown(node)
    assert calls == ['stop_writer', 'stop_link', 'on_shutdown', 'destroy_node']
    err = capsys.readouterr().err
    assert 'shutdown hook FakeNode.stop_writer raised' in err, err
    assert 'Traceback (most recent call last)' in err, err
    assert 'RuntimeError: writer thread did not join' in err, err
    assert 'stop_link' not in err, err      # only the faulty hook is reported
    assert node_support._shutdown_hooks is None


def test_a_raising_on_shutdown_is_logged_and_the_node_still_destroyed(capsys, monkeypatch):
    calls = []

    class Node(FakeNode):
        def on_shutdown(self):
            calls.append('on_shutdown')
            raise ValueError('bad state at exit')

    monkeypatch.setattr(node_support, '_shutdown_hooks', [])
    node_support._run_shutdown(Node(calls))
    assert calls == ['on_shutdown', 'destroy_node']
    err = capsys.readouterr().err
    assert 'shutdown hook test_a_raising_on_shutdown_is_logged_and_the_node_still_destroyed' \
           '.<locals>.Node.on_shutdown raised' in err, err
    assert 'ValueError: bad state at exit' in err, err


def test_hooks_that_do_not_raise_print_nothing(capsys, monkeypatch):
    calls = []
    monkeypatch.setattr(node_support, '_shutdown_hooks', [])
    node_support.add_shutdown_hook(lambda: calls.append('hook'))
    node_support._run_shutdown(None)
    assert calls == ['hook']
    assert capsys.readouterr().err == ''
