# MCAP recorder (rosbag2-compatible bag directory).
recorder:
  ros__parameters:
    output_dir: runs
    bag_name: ""
    include: ".*"
    exclude: ""
    compression: zstd         # zstd | lz4 | none
    flush_every_messages: 200
    flush_every_seconds: 0.5  # s
    discovery_period: 0.5     # s
