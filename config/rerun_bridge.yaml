# Rerun bridge: live or saved visualisation of the graph.
rerun_bridge:
  ros__parameters:
    mode: save                # save | spawn | serve
    rrd_path: runs/vibrator.rrd
    web_port: 9090
    flush_period: 0.2         # s
