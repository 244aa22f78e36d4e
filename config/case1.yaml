# Paper case 1: from rest at the origin dive to -5 m and go to (11, 8) with heading 0.6 rad.
# Calm water.
/**/trajectory:
  ros__parameters:
    case: case1
/**/plant:
  ros__parameters:
    initial_pose: [0.0, 0.0, 0.0, 0.0]
    current:
      speed: 0.0
    waves:
      amplitude: [0.0, 0.0, 0.0, 0.0]
