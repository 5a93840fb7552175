#!/usr/bin/env bash
# colcon build of the workspace against ROS 2 Jazzy from the venv.
cd "$(dirname "$0")/.."
. ./env.sh   # before `set -u`: colcon's setup scripts read unset variables
set -euo pipefail
colcon build --base-paths src --build-base build --install-base install \
  --event-handlers console_direct- console_stderr- status- summary+ \
  --cmake-args -DBUILD_TESTING=OFF -DPython3_EXECUTABLE="$VIRTUAL_ENV/bin/python" \
  -DCMAKE_BUILD_TYPE=Release "$@"
