"""Sensor models: the streaming accelerometer and the weighted-sum force (:mod:`.accelerometer`).

Pure numpy/scipy; no ROS imports.
"""
