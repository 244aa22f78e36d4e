# Set-points near the vehicle (docs/controller.md, "A set-point near the vehicle"): 120
# vehicles drawn from vehicles.md's envelope, each with a random set-point within 2 m of its
# start (any heading, depth 1-10 m): a reposition or a heading change at station. Calm water,
# 180 s. About 30 s on 2 cores:
#   auv-afhsmc sweep config/studies/near_setpoints.yaml --out runs/near_setpoints
# The shipped vehicles on the same kind of set-point: near_shipped.yaml.
study:
  name: near_setpoints
  duration: 180.0
  seed: 303
  design: random
  runs: 120
  laws: [afhsmc]
  vehicles: [envelope]
  setpoints: [{random: 2}]
  currents: [0.0]
