# Envelope vehicles in a 0.1 m/s current (docs/controller.md, "In a current"): three seeded
# families of 12 vehicles of vehicles.md's envelope, case 1 for 400 s, the current from 8
# directions. Judged by the position criterion of vehicles.md in a current: within 5 cm over
# the last 5 s. About a minute on 2 cores:
#   auv-afhsmc sweep config/studies/envelope_currents.yaml --out runs/envelope_currents
study:
  name: envelope_currents
  duration: 400.0
  seed: 91
  design: factorial
  laws: [afhsmc]
  vehicles: [{family: 12, seed: 91}, {family: 12, seed: 92}, {family: 12, seed: 94}]
  setpoints: [case1]
  currents: [{speed: 0.1, directions: 8}]
