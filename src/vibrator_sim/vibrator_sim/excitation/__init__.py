"""Drive signals: sweep definitions (:mod:`.sweep`) and replay of recorded drives (:mod:`.replay`).

Pure numpy/scipy; no ROS imports.
"""
