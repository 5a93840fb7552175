"""Fixtures: an isolated ROS context per test, in-process nodes, and node processes."""
import os

import pytest

from ros_harness import NodeProcess, next_domain_id


@pytest.fixture
def ros_domain(monkeypatch):
    """A fresh ROS_DOMAIN_ID with loopback-only discovery, for this test and its children."""
    domain = next_domain_id()
    monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    return domain


@pytest.fixture
def ros_context(ros_domain):
    """An initialised rclpy context of its own (not the global one), shut down afterwards."""
    import rclpy
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain)
    yield context
    context.try_shutdown()


@pytest.fixture
def ros_executor(ros_context):
    """A single-threaded executor on the test's context; its nodes are destroyed after."""
    from rclpy.executors import SingleThreadedExecutor
    executor = SingleThreadedExecutor(context=ros_context)
    yield executor
    for node in list(executor.get_nodes()):
        executor.remove_node(node)
        node.destroy_node()
    executor.shutdown()


@pytest.fixture
def make_node(ros_context, ros_executor):
    """Factory: ``make_node('name')`` creates a node on the test's context and executor."""
    from rclpy.node import Node

    def factory(name, **kwargs):
        node = Node(name, context=ros_context, **kwargs)
        ros_executor.add_node(node)
        return node
    return factory


@pytest.fixture
def node_process(ros_domain, tmp_path):
    """Factory: start an installed executable; anything still running is killed after."""
    started = []

    def factory(pkg, exe, args=(), cwd=None, env=None):
        full_env = dict(os.environ)
        full_env.update(env or {})
        proc = NodeProcess(pkg, exe, args, env=full_env, cwd=cwd or tmp_path)
        started.append(proc)
        return proc
    yield factory
    for proc in started:
        proc.kill()
