"""Start the plant simulator on a full ROS 2 install: ros2 launch auv_afhsmc plant.launch.py.

Arguments: params_file (a ROS 2 parameters file, default the package's vehicle.yaml),
namespace (default auv), mode (lockstep or realtime).
"""
import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    share = get_package_share_directory('auv_afhsmc')
    params = LaunchConfiguration('params_file')
    return LaunchDescription([
        DeclareLaunchArgument('params_file',
                              default_value=os.path.join(share, 'config', 'vehicle.yaml')),
        DeclareLaunchArgument('namespace', default_value='auv'),
        DeclareLaunchArgument('mode', default_value='realtime'),
        Node(package='auv_afhsmc', executable='plant', name='plant',
             namespace=LaunchConfiguration('namespace'), output='screen',
             parameters=[params, {'mode': LaunchConfiguration('mode')}]),
    ])
