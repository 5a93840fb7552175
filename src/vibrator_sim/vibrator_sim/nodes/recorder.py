"""MCAP recorder of every topic (rosbag2-compatible bag)."""
from rclpy.node import Node

from vibrator_sim.nodes.node_params import declare_node_parameters
from vibrator_sim.nodes.runner import run_node

NODE_NAME = 'recorder'


class RecorderNode(Node):

    def __init__(self):
        super().__init__(NODE_NAME)
        self.params = declare_node_parameters(self, NODE_NAME)
        self.get_logger().info('MCAP recorder of every topic (rosbag2-compatible bag); %d parameters declared' % len(self.params))

    def close(self):
        pass


def main(args=None):
    return run_node(RecorderNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
