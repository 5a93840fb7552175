"""The simulator's real-time machinery, free of ROS: drive buffering, the block engine, health."""
