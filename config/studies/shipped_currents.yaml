# The shipped line-guided vehicles in steady currents (docs/controller.md, "In a current"):
# case 1 for 400 s with currents of 0.005-0.1 m/s from 8 directions each. Judged by the
# position criterion of vehicles.md in a current: within 5 cm over the last 5 s. About 20 s on
# 2 cores:
#   auv-afhsmc sweep config/studies/shipped_currents.yaml --out runs/shipped_currents
study:
  name: shipped_currents
  duration: 400.0
  seed: 5
  design: factorial
  laws: [afhsmc]
  vehicles: [remus100, bluerov2_heavy]
  setpoints: [case1]
  currents: [{speed: 0.005, directions: 8}, {speed: 0.01, directions: 8},
             {speed: 0.02, directions: 8}, {speed: 0.03, directions: 8},
             {speed: 0.05, directions: 8}, {speed: 0.1, directions: 8}]
