# Issue 14's acceptance as one study (docs/controller.md, "Where it stands"): 50 vehicles of
# vehicles.md's envelope, each on case 1 and 10 random set-points (within 30 m, any heading,
# depth 1-10 m), calm water, 180 s, judged by vehicles.md's criteria. 550 runs, about 30 s
# on 2 cores:
#   auv-afhsmc sweep config/studies/acceptance.yaml --out runs/acceptance
# Another family: change both seeds (the family's fixes the vehicles, the study's the
# set-points; `--seed` overrides the study's alone).
study:
  name: acceptance
  duration: 180.0
  seed: 2028
  design: factorial
  laws: [afhsmc]
  vehicles: [{family: 50, seed: 2028}]
  setpoints: [case1, {random: 30}, {random: 30}, {random: 30}, {random: 30}, {random: 30},
              {random: 30}, {random: 30}, {random: 30}, {random: 30}, {random: 30}]
  currents: [0.0]
