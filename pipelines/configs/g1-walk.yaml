# Issue 14: Unitree G1 with the issue 12 pilot's settings (pilot-walk.yaml), on G1's own clips.
# hmimic retarget ../shared/data/mocap/{cmu_02_01_walk,sfu_0005_Walking001,cmu_131_01_start_walk_stop}.bvh \
#     --robot g1 -o data/processed/retarget-g1-walk
# hmimic train --config pipelines/configs/g1-walk.yaml --robot g1 \
#     --index data/processed/retarget-g1-walk/index.json -o runs/g1-walk
# Stand + walk references by frame, commands drawn per label from their measured speeds, RSI
# frames of the commanded label, gradient penalty on normalised features, per-episode
# randomised physics (pool of 16) and pushes, 64 environments, init_std 0.2; the robot's own
# spec gains (mjlab's), which cannot hold the stand pose by PD alone. Those settings are
# pilot-walk.yaml's, word for word: the file extends it.
extends: pilot-walk.yaml
