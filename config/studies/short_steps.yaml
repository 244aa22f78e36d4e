# Short steps (docs/controller.md, "A short step rests closer"): 120 vehicles drawn from
# vehicles.md's envelope, each with one of 8 set-points that have a short step in some DOF
# (0 to 0.3 m in x or y, 0 to 0.06 rad in heading), where the settling band is 5 % of the step
# at least 1 mm or 1 mrad. Calm water, 180 s. About 30 s on 2 cores:
#   auv-afhsmc sweep config/studies/short_steps.yaml --out runs/short_steps
study:
  name: short_steps
  duration: 180.0
  seed: 202
  design: random
  runs: 120
  laws: [afhsmc]
  vehicles: [envelope]
  setpoints:
    - [12.0, 0.05, -4.0, 1.2]     # x, y, z (up), psi [m, m, m, rad]
    - [0.1, -14.0, -6.0, -2.0]
    - [18.0, -9.0, -3.0, 0.02]
    - [-15.0, -0.15, -8.0, -0.06]
    - [0.0, 20.0, -2.0, 1.57]
    - [8.0, 8.0, -2.5, -0.01]
    - [-20.0, 0.3, -7.0, 2.5]
    - [-6.0, -11.0, -5.0, 0.0]
  currents: [{random: 0.0}]
