# One car with a u-blox ZED-F9P driving a loop of street canyons of the generated Hong Kong
# city of five-receivers.yaml (same preset, seed, size and origin, without its open areas) at
# 10 m/s for two minutes:
# east along the east-west street through the origin, north, back west along the next street
# and south again. The trajectory (urban-drive-trajectory.csv) comes from
# scenarios/scripts/urban_drive_trajectory.py, which keeps every point of the path at least
# 3 m from every building; tests/scenarios/scenario_files_test.cc checks the prepared scenario
# has no warning.
name: urban-drive
description: >-
  A car with a u-blox F9P driving a 1.2 km loop of street canyons of a generated Hong Kong
  street grid at 10 m/s
city:
  generate: {preset: hongkong, seed: 1735, size_m: 600}
  origin: {lat_deg: 22.298344, lon_deg: 114.179160, height_m: 0}
time:
  start: "2020-06-03 03:00:00"
  duration_s: 120
  interval_s: 1
constellations: [G, R, E, C]
ephemeris:
  source: synthesized
receivers:
  - {id: CAR, model: ublox-f9p, trajectory: urban-drive-trajectory.csv}
models:
  reflections: true
  double_reflections: false
  diffraction: true
  multipath: true
  atmosphere_residuals: true
  noise: true
  elevation_mask_deg: 5
seed: 1
