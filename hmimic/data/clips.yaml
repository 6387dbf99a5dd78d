# Clip file stem -> motion label of the dataset index (HumanMimic Table I).
# Label selection probabilities are the paper's.
labels:
  cmu_02_01_walk: walk
  cmu_131_01_start_walk_stop: walk
  sfu_0005_Walking001: walk
  cmu_136_10_crouch_walk: squat_walk
  cmu_143_41_crouch_walk: squat_walk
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
