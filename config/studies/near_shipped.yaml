# The three shipped vehicles on set-points near their start (docs/controller.md, "A set-point
# near the vehicle"): 10 random set-points within 2 m for each (any heading, depth 1-10 m),
# calm water, 180 s. About 10 s on 2 cores:
#   auv-afhsmc sweep config/studies/near_shipped.yaml --out runs/near_shipped
study:
  name: near_shipped
  duration: 180.0
  seed: 304
  design: factorial
  replicates: 10
  laws: [afhsmc]
  vehicles: [paper, remus100, bluerov2_heavy]
  setpoints: [{random: 2}]
  currents: [0.0]
