"""The whole graph on a full ROS 2 install: ros2 launch auv_afhsmc afhsmc.launch.py.

Plant, controller, trajectory and recorder with one parameters file, as ``auv-afhsmc bringup``
starts them. Arguments: params_file (default: the vehicle's file; pass a file written by
``auv-afhsmc bringup`` or your own), vehicle (a shipped vehicle of config/vehicles: paper,
remus100, bluerov2_heavy; default paper), case (case1, case2, setpoint, waypoints), namespace
(default auv), mode (realtime or lockstep), output (the recording), estimate (true: the plant
simulates the navigation sensors and the controller runs on the estimator's odometry,
docs/estimation.md; default false).
"""
from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution, PythonExpression
from launch_ros.actions import Node


def generate_launch_description():
    share = get_package_share_directory('auv_afhsmc')
    params = LaunchConfiguration('params_file')
    vehicle = PathJoinSubstitution([share, 'config', 'vehicles',
                                    [LaunchConfiguration('vehicle'), '.yaml']])
    ns = LaunchConfiguration('namespace')
    sim_time = {'use_sim_time': True}
    estimate = LaunchConfiguration('estimate')
    # the controller's state: the plant's odometry, or the estimator's (core.estimator.TOPIC)
    state_topic = PythonExpression(["'estimate/odom' if '", estimate, "' == 'true' else 'odom'"])
    return LaunchDescription([
        DeclareLaunchArgument('vehicle', default_value='paper'),
        DeclareLaunchArgument('params_file', default_value=vehicle),
        DeclareLaunchArgument('case', default_value='case1'),
        DeclareLaunchArgument('namespace', default_value='auv'),
        DeclareLaunchArgument('mode', default_value='realtime'),
        DeclareLaunchArgument('output', default_value='run.mcap'),
        DeclareLaunchArgument('estimate', default_value='false'),
        Node(package='auv_afhsmc', executable='recorder', name='recorder', output='screen',
             parameters=[params, sim_time, {'output': LaunchConfiguration('output'),
                                            'graph_namespace': ns}]),
        Node(package='auv_afhsmc', executable='plant', name='plant', namespace=ns,
             output='screen', parameters=[vehicle, params, {'mode': LaunchConfiguration('mode'),
                                                            'sensors.enabled': estimate}]),
        Node(package='auv_afhsmc', executable='estimator', name='estimator', namespace=ns,
             output='screen', parameters=[vehicle, params, sim_time],
             condition=IfCondition(estimate)),
        Node(package='auv_afhsmc', executable='trajectory', name='trajectory', namespace=ns,
             output='screen', parameters=[vehicle, params, sim_time,
                                          {'case': LaunchConfiguration('case')}]),
        Node(package='auv_afhsmc', executable='controller', name='controller', namespace=ns,
             output='screen', parameters=[vehicle, params, sim_time,
                                          {'state_topic': state_topic}]),
    ])
