# Clip file stem -> motion label of the dataset index (HumanMimic Table I).
# Label selection probabilities are the paper's.
labels:
  cmu_02_01_walk: walk
  cmu_131_01_start_walk_stop: walk
  sfu_0005_Walking001: walk
  # brisk walks (issue 39): 1.55 and 1.9 m/s, no flight phase, between the walks and the runs
  cmu_105_17_fast_walk: walk
  cmu_07_12_fast_walk: walk
  cmu_136_10_crouch_walk: squat_walk
  # CMU 143_41 "sneak" moves sideways: its root travels along +91 deg while both the hip line
  # and the toes face 170 deg, 80 deg off the motion (hmimic.skeleton.heading, tested in
  # tests/test_clip_heading.py), so it is a side-stepping sneak, not a forward crouch walk. Its
  # own label keeps it out of the forward-walk mix (no probability below).
  cmu_143_41_crouch_walk: sidestep
  cmu_16_36_run_daz: run
  mass_run: run
  cmu_09_03_run: run
  cmu_09_07_run: run
  cmu_16_35_run: run
  cmu_16_46_run: run
  cmu_35_18_run: run
  cmu_35_24_run: run
  cmu_35_26_run: run
  cmu_127_05_run: run
probabilities:
  stand: 0.15
  squat_walk: 0.20
  walk: 0.35
  run: 0.30
