"""The pure core: dynamics, integrators, environment, guidance, control laws, trajectories,
metrics and bag I/O. Nothing here imports rclpy.

Its modules lie in layers, each importing only from its own layer or the ones below it, and
never in a loop (``test/test_layers.py`` reads every import and holds this):

0. the parameter schema, the JIT, the packed arrays' layouts, the integrators, bag I/O;
1. the vehicle and its dynamics, the environment;
2. the guidance (the package ``guidance``), the fuzzy systems, the rest band, the allocation,
   the navigation sensors, the metrics (whose settling band the rest and the guidance keep);
3. the laws' interface (``control``), the laws and their registry (the package ``laws``), the
   state estimator;
4. the plant and the trajectories;
5. the simulation, the run configuration, the vehicle family, the kernels' warm-up.

Above the core: the ROS nodes (``auv_afhsmc.ros``) and the command line.
"""

#: the core's modules by layer, bottom first (a package stands for all of its modules)
LAYERS = (
    ('schema', 'jit', 'layout', 'integrators', 'bag'),
    ('vehicle', 'dynamics', 'reference', 'disturbance'),
    ('guidance', 'fuzzy', 'rest', 'allocation', 'sensors', 'metrics'),
    ('control', 'laws', 'estimator'),
    ('plant', 'trajectory'),
    ('simulation', 'config', 'family', 'warmup'),
)
