# Four cars with u-blox ZED-F9P receivers driving loops of street canyons of the generated Hong
# Kong city of five-receivers.yaml (same preset, seed, size and origin, without its open areas)
# at 10 m/s for two minutes, all at once:
#  - CAR: east along the east-west street through the origin, north, back west along the next
#    street and south again (the drive tests/aiding/urban_drive_sdm_test.cc and
#    tests/fusion/urban_drive_fgo_test.cc measure);
#  - CAR2: the same loop the other way round, from its north-east corner: the two cars meet on
#    the origin's street;
#  - CAR3: a loop 57 m wide from the city's southern street to its northern one, crossing the
#    others';
#  - CAR4: a loop south of the origin, clockwise, from 300 m along it.
# The trajectories (urban-drive-trajectory*.csv) come from
# scenarios/scripts/urban_drive_trajectory.py (its comment has each car's command), which keeps
# every point of the path at least 3 m from every building; tests/scenarios/scenario_files_test.cc
# checks the prepared scenario has no warning. The simulator keys its random streams by
# receiver id, so CAR's observations are the same as when it drove alone.
name: urban-drive
description: >-
  Four cars with u-blox F9P receivers driving 1.1-1.2 km loops of street canyons of a generated
  Hong Kong street grid at 10 m/s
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
  - {id: CAR2, model: ublox-f9p, trajectory: urban-drive-trajectory-car2.csv}
  - {id: CAR3, model: ublox-f9p, trajectory: urban-drive-trajectory-car3.csv}
  - {id: CAR4, model: ublox-f9p, trajectory: urban-drive-trajectory-car4.csv}
models:
  reflections: true
  double_reflections: false
  diffraction: true
  multipath: true
  atmosphere_residuals: true
  noise: true
  elevation_mask_deg: 5
seed: 1
