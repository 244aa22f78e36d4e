# The three shipped vehicles on random set-points (docs/controller.md, "Where it stands"):
# 20 set-points within 30 m for each vehicle (any heading, depth 1-10 m), calm water, 180 s,
# judged by vehicles.md's criteria. Seed 7 here; the docs also give seed 8 (--seed 8). About
# 15 s on 2 cores:
#   auv-afhsmc sweep config/studies/shipped_setpoints.yaml --out runs/shipped_setpoints
study:
  name: shipped_setpoints
  duration: 180.0
  seed: 7
  design: factorial
  replicates: 20
  laws: [afhsmc]
  vehicles: [paper, remus100, bluerov2_heavy]
  setpoints: [{random: 30}]
  currents: [0.0]
