# Weak currents on the envelope (docs/controller.md, "In a current"): 100 vehicles drawn from
# vehicles.md's envelope, each with a set-point within 30 m (any heading, depth 1-10 m) and a
# steady current of up to 0.05 m/s from any direction, 400 s. Judged by the position criterion
# of vehicles.md in a current: within 5 cm over the last 5 s. About 40 s on 2 cores:
#   auv-afhsmc sweep config/studies/weak_currents.yaml --out runs/weak_currents
study:
  name: weak_currents
  duration: 400.0
  seed: 77
  design: random
  runs: 100
  laws: [afhsmc]
  vehicles: [envelope]
  setpoints: [{random: 30}]
  currents: [{random: 0.05}]
