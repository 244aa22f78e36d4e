#!/usr/bin/env bash
# Build the interface packages the ROS 2 PyPI wheels lack (tf2_msgs) into the venv, from their
# standard definitions in scripts/interfaces/ (docs/interfaces.md, "tf2_msgs in the venv").
#
# What it takes (shared/design/ros_interfaces_build.md): the rosidl build wheels of
# requirements.txt; AMENT_PREFIX_PATH on the venv; the wheels' exported CMake files name the
# interpreter paths of the machine that built them, rewritten here to this venv's; the built
# libraries and Python package are copied into the venv's prefix (lib/, site-packages), where
# the wheels' own are and the wheels' bootstrapper puts them on the library path.
# On a full ROS 2 install none of this runs: the system's tf2_msgs is used.
# Usage: scripts/build_interfaces.sh [VENV]   (default .venv)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
venv="$(cd "${1:-$here/.venv}" && pwd)"
py="$venv/bin/python"
if "$py" -c 'import tf2_msgs.msg' 2>/dev/null; then
    exit 0                                    # there already (a full install, or built)
fi
inc="$("$py" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')"
npinc="$("$py" -c 'import numpy; print(numpy.get_include())')"
grep -rl '/opt/python/cp311-cp311' "$venv/share" --include='*.cmake' 2>/dev/null | \
    xargs -r sed -i -e "s#/opt/python/cp311-cp311/include/python3.11#$inc#g" \
    -e "s#/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include#$npinc#g"
work="$venv/interfaces"
rm -rf "$work"
mkdir -p "$work"
export AMENT_PREFIX_PATH="$venv"
export CMAKE_PREFIX_PATH="$venv"
export PATH="$venv/bin:$PATH"
(cd "$work" && "$venv/bin/colcon" build --base-paths "$here/scripts/interfaces" \
    --build-base "$work/build" --install-base "$work/install" --merge-install \
    --event-handlers console_cohesion- --cmake-args -DPython3_EXECUTABLE="$py" \
    -DBUILD_TESTING=OFF > "$work/build.log" 2>&1) || {
    tail -40 "$work/build.log" >&2
    echo "build_interfaces: the colcon build failed (log: $work/build.log)" >&2
    exit 1
}
site="$("$py" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
cp -a "$work/install/lib/"lib*.so "$venv/lib/"
cp -a "$work/install/lib/python3.11/site-packages/tf2_msgs" "$site/"
mkdir -p "$venv/share"
cp -a "$work/install/share/tf2_msgs" "$venv/share/"
cp -a "$work/install/share/ament_index/resource_index/." "$venv/share/ament_index/resource_index/"
"$py" -c 'from tf2_msgs.msg import TFMessage; TFMessage()' || {
    echo 'build_interfaces: tf2_msgs built but does not import' >&2
    exit 1
}
echo "build_interfaces: tf2_msgs built into $venv"
