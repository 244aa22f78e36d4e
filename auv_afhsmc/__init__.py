"""auv_afhsmc: 4-DOF under-actuated AUV simulation and AFHSMC control for ROS 2 Jazzy."""
__version__ = '0.1.0'
