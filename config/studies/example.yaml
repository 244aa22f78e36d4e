# A study file of `auv-afhsmc sweep` (docs/studies.md). Every run is run by each law on the
# same draws; run i draws from numpy's default_rng([seed, i]).
study:
  name: example
  duration: 180.0            # simulated seconds per run [s]
  seed: 21
  design: factorial          # every combination of the levels below, `replicates` times
  replicates: 1
  laws: [afhsmc, ismc]
  vehicles:
    - paper                  # the shipped vehicles (config/vehicles/NAME.yaml)
    - remus100
    - bluerov2_heavy
    - {family: 4, seed: 21}  # 4 vehicles of vehicles.md's envelope (core/family.py)
  setpoints:
    - case1
    - {random: 30}           # within 30 m, any heading, depth 1-10 m, drawn per run
  currents:
    - 0.0                    # still water
    - {speed: 0.1, directions: 4}    # 0.1 m/s towards 0, 90, 180 and 270 deg
  waves: [off]
