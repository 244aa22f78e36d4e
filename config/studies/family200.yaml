# The envelope family of docs/controller.md ("Where it stands"): 200 vehicles drawn from
# vehicles.md's envelope, one per run, each with a set-point within 30 m (any heading, depth
# 1-10 m), calm water, 180 s, judged by vehicles.md's criteria. About 40 s on 2 cores:
#   auv-afhsmc sweep config/studies/family200.yaml --out runs/family200
study:
  name: family200
  duration: 180.0
  seed: 101
  design: random
  runs: 200
  laws: [afhsmc]
  vehicles: [envelope]
  setpoints: [{random: 30}]
  currents: [{random: 0.0}]
