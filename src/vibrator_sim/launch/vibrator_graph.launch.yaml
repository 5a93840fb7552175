# The whole vibrator graph, with the params files of config/.
#
# On a ROS 2 install:  ros2 launch vibrator_sim vibrator_graph.launch.yaml
# Here (no ros2launch): install/vibrator_sim/lib/vibrator_sim/launch_graph  (reads this file)
# Arguments:            name:=value, e.g. record:=false
launch:
- arg:
    name: config_dir
    default: $(find-pkg-share vibrator_sim)/config
- arg:
    name: output_dir
    default: runs
- arg:
    name: use_sim_time
    default: "false"
- arg:
    name: clock_mode
    default: real_time
- arg:
    name: rrd_path
    default: runs/vibrator.rrd
- arg:
    name: run_once
    default: "false"
- arg:
    name: wait_for
    default: simulator

- node:
    pkg: vibrator_sim
    exec: ground_model
    name: ground_model
    param:
    - from: $(var config_dir)/field_test.yaml
    - from: $(var config_dir)/ground_model.yaml
    - name: use_sim_time
      value: $(var use_sim_time)

- node:
    pkg: vibrator_sim
    exec: simulator
    name: simulator
    param:
    - from: $(var config_dir)/field_test.yaml
    - from: $(var config_dir)/simulator.yaml
    - name: clock_mode
      value: $(var clock_mode)

# The drive source: when it ends (run_once:=true, after its sweeps), the graph shuts down.
- node:
    pkg: vibrator_sim
    exec: sweep_generator
    name: sweep_generator
    on_exit: shutdown
    param:
    - from: $(var config_dir)/field_test.yaml
    - from: $(var config_dir)/sweep_generator.yaml
    - name: use_sim_time
      value: $(var use_sim_time)
    - name: exit_when_done
      value: $(var run_once)
    - name: autostart_wait_for
      value: $(var wait_for)

- node:
    pkg: vibrator_analysis
    exec: analysis
    name: analysis
    param:
    - from: $(var config_dir)/field_test.yaml
    - from: $(var config_dir)/analysis.yaml
    - name: use_sim_time
      value: $(var use_sim_time)

- node:
    pkg: vibrator_sim
    exec: recorder
    name: recorder
    param:
    - from: $(var config_dir)/recorder.yaml
    - name: output_dir
      value: $(var output_dir)
    - name: use_sim_time
      value: $(var use_sim_time)

- node:
    pkg: vibrator_analysis
    exec: rerun_bridge
    name: rerun_bridge
    param:
    - from: $(var config_dir)/field_test.yaml
    - from: $(var config_dir)/rerun_bridge.yaml
    - name: rrd_path
      value: $(var rrd_path)
    - name: use_sim_time
      value: $(var use_sim_time)
