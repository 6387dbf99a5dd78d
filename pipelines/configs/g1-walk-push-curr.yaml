# Issue 14 (stop 35): g1-walk-push-vlr.yaml with a push curriculum. Every G1 lineage so far
# falls after nearly every kick beyond G1's no-step bound (0.37-0.42 m/s) and after half of
# those at 0.75-1 of it, while kicks under half the bound are wasted practice: each
# environment's kick level (its max per axis) now starts at 0.2 m/s, rises 0.02 after each
# kick it survives and falls 0.06 at each fall, so it settles where 3 of 4 kicks are
# survived, up to 1.0 m/s per axis (the standard pushes: 0.5, sim.randomization.Pushes).
# The evaluation keeps the standard fixed pushes (stages._policy.evaluation_env).
# make g1 G1_CONFIG=pipelines/configs/g1-walk-push-curr.yaml G1_RUN=runs/g1-walk-push-curr \
#   G1_ITERS=20000 MAX_HOURS=1.8 G1_TWO_CORES=1
extends: g1-walk-push-vlr.yaml
env:
  randomization:
    push_velocity_m_s: 1.0
    push_curriculum: true
    push_curriculum_start_m_s: 0.2
    push_curriculum_step_m_s: 0.02
    push_curriculum_target: 0.75
