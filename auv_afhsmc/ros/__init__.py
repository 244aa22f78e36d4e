"""The thin ROS 2 shell: message conversions, QoS profiles and one node class per module."""
