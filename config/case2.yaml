# Paper case 2: track eta_1d = [3 sin(0.01 t), 2 cos(0.01 t)] at -10 m, heading 0, with the
# default disturbance: a 0.1 m/s current towards 45 deg with a slow Gauss-Markov variation, and
# wave-like forces.
/**/trajectory:
  ros__parameters:
    case: case2
/**/plant:
  ros__parameters:
    initial_pose: [0.0, 0.0, 0.0, 0.0]
    seed: 2
    current:
      speed: 0.1            # m/s
      direction: 0.785398   # rad, towards north-east
      gm_sigma: 0.02        # m/s
      gm_tau: 60.0          # s
    waves:
      amplitude: [2.0, 2.0, 2.0, 0.5]  # N, N, N, N m
      period: 8.0          # s
