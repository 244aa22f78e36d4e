"""The pure core: dynamics, integrators, environment, guidance, control laws, trajectories,
metrics and bag I/O. Nothing here imports rclpy."""
