"""Start the plant simulator on a full ROS 2 install: ros2 launch auv_afhsmc plant.launch.py.

Arguments: vehicle (a shipped vehicle of config/vehicles, default paper), params_file (a ROS 2
parameters file over it, default the vehicle's file),
namespace (default auv), mode (lockstep or realtime).
"""
from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node


def generate_launch_description():
    share = get_package_share_directory('auv_afhsmc')
    params = LaunchConfiguration('params_file')
    vehicle = PathJoinSubstitution([share, 'config', 'vehicles',
                                    [LaunchConfiguration('vehicle'), '.yaml']])
    return LaunchDescription([
        DeclareLaunchArgument('vehicle', default_value='paper'),
        DeclareLaunchArgument('params_file', default_value=vehicle),
        DeclareLaunchArgument('namespace', default_value='auv'),
        DeclareLaunchArgument('mode', default_value='realtime'),
        Node(package='auv_afhsmc', executable='plant', name='plant',
             namespace=LaunchConfiguration('namespace'), output='screen',
             parameters=[vehicle, params, {'mode': LaunchConfiguration('mode')}]),
    ])
