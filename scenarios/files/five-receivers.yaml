# The five static receivers of the collaborative positioning experiment (Zhang, Wen & Hsu,
# "Collaborative GNSS positioning with the aids of 3D city models"; DESIGN.md): u-blox M8T,
# GPS + GLONASS, 10 minutes at 1 Hz, in Tsim Sha Tsui, Hong Kong. The city is canyon's
# generated "hongkong" preset centred between them (the real TST model is in
# five-receivers-tst.yaml), with three areas that give the receivers the settings the paper
# describes: a park (50 m radius) in which RX1 and RX2 stand in the open, a low-rise district
# (buildings up to 15 m) south-east of it, towards the harbour, and mid-rise blocks (up to 40 m)
# to the north-west, in which RX5 stands in a street canyon; RX3 and RX4 stand on the park's
# edge, open on one side. Every receiver stands in a street or the park, not inside a building
# (tests/scenarios/scenario_files_test.cc checks it and prints each receiver's line-of-sight
# count). What the city gives, not what was assumed (LS, 15 deg mask, 600 s; `canyon simulate`
# then `canyon solve --method ls`): mean horizontal error RX1 3.2 m, RX2 2.8 m (good), RX3
# 14.2 m, RX4 8.1 m (medium), RX5 46.8 m (bad); tests/aiding/errormap_test.cc compares these
# classes with the predicted error map's.
name: five-receivers
description: >-
  Five static u-blox M8T receivers of the TST collaborative-positioning experiment, on a
  generated Hong Kong street grid
city:
  generate:
    preset: hongkong
    seed: 1735
    size_m: 600
    open_areas:
      - {lat_deg: 22.298073, lon_deg: 114.179403, radius_m: 50}                     # the park
      - {lat_deg: 22.296990, lon_deg: 114.181586, radius_m: 300, max_height_m: 15}  # low-rise
      - {lat_deg: 22.299247, lon_deg: 114.178190, radius_m: 250, max_height_m: 40}  # mid-rise
  origin: {lat_deg: 22.298344, lon_deg: 114.179160, height_m: 0}
time:
  start: "2020-06-03 03:00:00"
  duration_s: 600
  interval_s: 1
constellations: [G, R]
ephemeris:
  source: synthesized
receivers:
  - {id: RX1, description: "open sky (in the park)", model: ublox-m8t, lat_deg: 22.298332, lon_deg: 114.179559, height_m: 1.5}
  - {id: RX2, description: "open sky (in the park)", model: ublox-m8t, lat_deg: 22.297950, lon_deg: 114.179175, height_m: 1.5}
  - {id: RX3, description: "one-side building (the park's west edge)", model: ublox-m8t, lat_deg: 22.298299, lon_deg: 114.178953, height_m: 1.5}
  - {id: RX4, description: "one-side building (the park's north edge)", model: ublox-m8t, lat_deg: 22.298739, lon_deg: 114.179484, height_m: 1.5}
  - {id: RX5, description: "dense urban (a street canyon of mid-rise blocks)", model: ublox-m8t, lat_deg: 22.298650, lon_deg: 114.178760, height_m: 1.5}
models:
  reflections: true
  double_reflections: false
  diffraction: true
  multipath: true
  atmosphere_residuals: true
  noise: true
  elevation_mask_deg: 5
seed: 1
