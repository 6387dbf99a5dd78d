# hmimic: every target sets up .venv itself when it is missing or pyproject.toml changed.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
DATA   ?= $(or $(HMIMIC_DATA),$(if $(wildcard ../shared/data),../shared/data,data/raw))
CLIPS   = $(wildcard $(DATA)/mocap/*.bvh)

.PHONY: setup venv-build test test-warp gpu-check gpu-wheels lint bench demo data train-demo reproduce evaluate-demo ablation ablation-eval ablation-table loss losses g1 all-gaits all-gaits-report all-gaits-arm collapse-arm readme clean

setup: $(STAMP)

# Under a lock where flock exists: two targets started side by side (make ablation ARM=a &
# make ablation ARM=b) must not build one .venv at the same time; the second finds it built.
LOCK := $(if $(shell command -v flock 2>/dev/null),flock $(VENV).lock,)
# The same for a dataset index two targets need at once (make -j2 losses): `hmimic retarget`
# refuses a folder another retarget holds, so the second waits here and then finds it cached.
DATA_LOCK := $(if $(LOCK),mkdir -p data/processed && flock data/processed/.retarget.lock,)

$(STAMP): pyproject.toml constraints.txt
	@$(LOCK) $(MAKE) --no-print-directory venv-build

venv-build:
	@if [ -f $(STAMP) ] && [ $(STAMP) -nt pyproject.toml ] && [ $(STAMP) -nt constraints.txt ]; then \
	  exit 0; fi; \
	$(PYTHON) -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' || \
	  { echo "hmimic needs Python 3.11 ($(PYTHON) is $$($(PYTHON) -V 2>&1)); make setup PYTHON=python3.11"; exit 2; }; \
	: a .venv left by a failed setup with another Python is replaced, not reused; \
	[ ! -x $(VENV)/bin/python ] || $(VENV)/bin/python -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' || rm -rf $(VENV); \
	set -ex; \
	$(PYTHON) -m venv $(VENV); \
	$(BIN)/pip install -q --upgrade pip; \
	$(BIN)/pip install -q -e '.[dev]' -c constraints.txt; \
	touch $(STAMP)

test: $(STAMP)
	$(BIN)/pytest -q

# The MuJoCo Warp backend's parity tests (tests_warp/, on Warp's CPU device: the GPU's kernels,
# slowly; the first run compiles them, about a minute): installs the optional extra .[gpu]
# into the venv first (mujoco-warp, warp-lang: about 150 MB), which `make test` never needs.
test-warp: $(STAMP)
	$(BIN)/pip install -q -e '.[gpu]' -c constraints.txt
	HMIMIC_DATA=$(DATA) $(BIN)/pytest -q tests_warp


# One GPU's numbers (issue 42), at most about 5 minutes once installed, offline: on the GPU
# machine (its own CUDA torch kept: hmimic goes in without dependencies), the rest from a
# folder of wheels made beforehand on a networked machine of the same Python
# (`make gpu-wheels WHEELS=wheels`). Writes benchmarks/gpu/HOST.json part by part
# (pipelines/gpu_check.py; `--quick --device cpu` checks the script on a CPU).
GPU_PY ?= python3
WHEELS ?= wheels
gpu-wheels:
	$(BIN)/pip download -d $(WHEELS) --only-binary=:all: mujoco-warp==4.1.0 warp-lang==1.20.1 \
	  'mujoco>=3.1' 'numpy>=1.26,<3' scipy pandas pyarrow typer rich pydantic pyyaml matplotlib \
	  casadi pin tensorboard pot onnxruntime
gpu-check:
	$(GPU_PY) -m pip install --no-index --find-links $(WHEELS) mujoco-warp==4.1.0 warp-lang==1.20.1 \
	  'mujoco>=3.1' scipy pandas pyarrow typer rich pydantic pyyaml matplotlib casadi pin \
	  tensorboard pot onnxruntime
	$(GPU_PY) -m pip install --no-index --no-deps --no-build-isolation -e .
	@[ -f data/processed/retarget/index.json ] || HMIMIC_DATA=$(DATA) $(GPU_PY) -m hmimic \
	  retarget $(DATA)/mocap/*.bvh --keep-flagged --jobs 4
	HMIMIC_DATA=$(DATA) $(GPU_PY) pipelines/gpu_check.py --out benchmarks/gpu/$$(hostname).json

lint: $(STAMP)
	$(BIN)/ruff check hmimic tests tests_warp pipelines
	$(BIN)/mypy hmimic

bench: $(STAMP) data
	HMIMIC_DATA=$(DATA) $(BIN)/hmimic bench bvh
	HMIMIC_DATA=$(DATA) OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 taskset -c 0 $(BIN)/hmimic bench retarget
	HMIMIC_DATA=$(DATA) OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 taskset -c 0 $(BIN)/hmimic bench retarget --robot g1
	HMIMIC_DATA=$(DATA) $(BIN)/hmimic bench sim --envs 64
	HMIMIC_DATA=$(DATA) $(BIN)/hmimic bench sim --envs 64 --randomize
	HMIMIC_DATA=$(DATA) $(BIN)/hmimic bench sim --envs 64 --randomize --pool 16
	HMIMIC_DATA=$(DATA) $(BIN)/hmimic bench sim --envs 64 --robot g1
	@[ -f data/processed/retarget/index.json ] || HMIMIC_DATA=$(DATA) $(BIN)/hmimic retarget $(DATA)/mocap/*.bvh --keep-flagged
	HMIMIC_DATA=$(DATA) $(BIN)/hmimic bench train   # median of 5 interleaved rounds
	HMIMIC_DATA=$(DATA) $(BIN)/hmimic bench train --preset paper
	$(BIN)/hmimic bench ppo -o benchmarks/bench_ppo   # 20 runs, about 90 min on 2 cores; finished runs (committed) are reused

# Fetch the default data set when no data directory exists (needs internet).
data: $(STAMP)
	@if [ ! -d "$(DATA)/mocap" ]; then $(BIN)/hmimic data fetch --dest $(DATA); fi

demo: $(STAMP) data
	@for clip in $(DATA)/mocap/*.bvh; do \
	  HMIMIC_DATA=$(DATA) $(BIN)/hmimic bind "$$clip" --summary data/processed/bindings/$$(basename $$clip .bvh).summary.json || exit $$?; \
	done
	HMIMIC_DATA=$(DATA) $(BIN)/hmimic retarget $(DATA)/mocap/*.bvh --keep-flagged --summary data/processed/retarget/summary.json
	$(MAKE) evaluate-demo

# A short evaluation of the committed policy (all protocols, few environments): reports/.
# The demo ends on the best committed policy, the JAXON walker: its gait beside every reference
# clip (report, gait frames beside the human walks) and the sweep to 1.25 m/s as an MP4.
DEMO_RUN ?= models/jaxon-walk
DEMO_OUT ?= reports/demo
evaluate-demo: $(STAMP)
	MUJOCO_GL=egl HMIMIC_DATA=$(DATA) $(BIN)/hmimic evaluate $(DEMO_RUN) --protocol gait,sweep \
	  --max 1.25 --envs 8 --video -o $(DEMO_OUT)
	@echo "the walker beside the human clips: $(DEMO_OUT)/report.md, gait frames" \
	  "$(DEMO_OUT)/gait_frames_cmu_02_01_walk.png, video $(DEMO_OUT)/sweep_0-1.25mps.mp4"

# End-to-end reproduction: fetch -> bind -> retarget -> train -> evaluate. Make skips a stage
# whose inputs have not changed (file dependencies; retarget also skips unchanged clips and
# train resumes its run). SCALE=cpu (default): demo networks, REPRO_ITERS iterations (5,000 is
# about 1 h on 2 cores); SCALE=paper: the paper's networks and learning rate (meant for a GPU:
# add DEVICE=cuda).
SCALE       ?= cpu
REPRO_ITERS ?= $(if $(filter paper,$(SCALE)),20000,5000)
REPRO_LOSS  ?= wgan-sb
DEVICE      ?= cpu
REPRO_RUN    = runs/repro-$(SCALE)-$(REPRO_LOSS)
BINDINGS     = $(patsubst $(DATA)/mocap/%.bvh,data/processed/bindings/%.binding.json,$(CLIPS))

data/processed/bindings/%.binding.json: $(DATA)/mocap/%.bvh | $(STAMP)
	HMIMIC_DATA=$(DATA) $(BIN)/hmimic bind $< -o $@

data/processed/retarget/index.json: $(CLIPS) hmimic/data/clips.yaml hmimic/data/robots/jaxon.yaml | $(STAMP)
	$(DATA_LOCK) env HMIMIC_DATA=$(DATA) $(BIN)/hmimic retarget $(CLIPS) --keep-flagged --summary data/processed/retarget/summary.json

$(REPRO_RUN)/checkpoint.pt: data/processed/retarget/index.json
	HMIMIC_DATA=$(DATA) $(BIN)/hmimic train --loss $(REPRO_LOSS) --preset $(if $(filter paper,$(SCALE)),paper,demo) \
	  --iterations $(REPRO_ITERS) -o $(REPRO_RUN) --set runner.device=$(DEVICE) \
	  $(if $(wildcard $(REPRO_RUN)/checkpoint.pt),--resume,)

reports/repro-$(SCALE)-$(REPRO_LOSS)/report.md: $(REPRO_RUN)/checkpoint.pt
	MUJOCO_GL=egl HMIMIC_DATA=$(DATA) $(BIN)/hmimic evaluate $(REPRO_RUN) --protocol all \
	  -o reports/repro-$(SCALE)-$(REPRO_LOSS)

reproduce: $(STAMP) data $(BINDINGS) reports/repro-$(SCALE)-$(REPRO_LOSS)/report.md
	@echo "report: reports/repro-$(SCALE)-$(REPRO_LOSS)/report.md"

# A CPU training run of the soft-boundary Wasserstein loss (5,000 iterations x 6,144 samples,
# about 1 h on 2 cores); resumable: running it again continues the run.
train-demo: $(STAMP) data
	@[ -f data/processed/retarget/index.json ] || HMIMIC_DATA=$(DATA) $(BIN)/hmimic retarget $(DATA)/mocap/*.bvh --keep-flagged
	HMIMIC_DATA=$(DATA) $(BIN)/hmimic train --iterations 5000 -o runs/wgan-sb-demo \
	  $(if $(wildcard runs/wgan-sb-demo/checkpoint.pt),--resume,--config pipelines/configs/train-demo.yaml)
	HMIMIC_DATA=$(DATA) $(BIN)/hmimic evaluate runs/wgan-sb-demo --summary runs/wgan-sb-demo/evaluation.json

# Issue 12 ablations from one common warm start (`train --init-from`): make ablation ARM=<arm>
# [ABL_ITERS=N], each arm one file, pipelines/configs/ablations/<arm>.yaml (what it changes
# against the pilot's settings, pilot-walk.yaml, on one core: ablations/base.yaml), e.g.
# control, action, eta, velocity-only, centred0, airtime, mirror, ramp, yaw, push, combined,
# straight, arms, yaw-filter, arms-push-slip, arms-sym, arms-heading, label-standardised. One
# core each (about 1.1k samples/s); running it again continues it for ABL_ITERS more iterations.
# 6,500 iterations = 10 M samples. The arms' own parents left the tree in issue 40 (their
# numbers: docs/experiments.md): every arm starts from the walker unless ABL_FROM says otherwise.
ABL_FROM   ?= models/jaxon-walk
ABL_ITERS  ?= 6500
ARM        ?= control
# MAX_HOURS=H stops a run (ablation, g1) once its own collect + update time reaches H hours
# (train --max-hours; a resume counts the run's earlier iterations): a lineage budget exactly.
MAX_HOURS_FLAG = $(if $(MAX_HOURS),--max-hours $(MAX_HOURS))
ablation: $(STAMP) data/processed/retarget/index.json
	HMIMIC_DATA=$(DATA) $(BIN)/hmimic train --iterations $(ABL_ITERS) -o runs/ablation-$(ARM) $(MAX_HOURS_FLAG) \
	  $(if $(wildcard runs/ablation-$(ARM)/checkpoint.pt),--resume,--config pipelines/configs/ablations/$(ARM).yaml \
	  --init-from $(ABL_FROM))

# The paper's loss comparison (Fig. 5) from the same warm start: make losses [LOSS_SEEDS="0 1"]
# [LOSS_ITERS=N] runs every loss and seed, two at a time on two cores (make -j2 losses); make
# loss LOSS=bce SEED=0 runs one (again: it resumes). Every loss starts its motion critic afresh
# (critic.warm_start=false); the two Wasserstein losses, whose reward is exp(D), take the kept
# centred reward; bce and lsgan keep their own bounded rewards: pipelines/configs/losses/*.yaml.
LOSSES     ?= bce lsgan wgan wgan-sb
LOSS_SEEDS ?= 0
LOSS_ITERS ?= $(ABL_ITERS)
LOSS       ?= wgan-sb
SEED       ?= 0
LOSS_RUN    = runs/loss-$(LOSS)-seed$(SEED)
loss: $(STAMP) data/processed/retarget/index.json
	HMIMIC_DATA=$(DATA) $(BIN)/hmimic train --iterations $(LOSS_ITERS) -o $(LOSS_RUN) \
	  $(if $(wildcard $(LOSS_RUN)/checkpoint.pt),--resume,--config pipelines/configs/losses/$(LOSS).yaml \
	  --init-from $(ABL_FROM) --seed $(SEED))
LOSS_JOBS = $(foreach l,$(LOSSES),$(foreach s,$(LOSS_SEEDS),loss-job-$(l)@$(s)))
losses: $(LOSS_JOBS)
	HMIMIC_DATA=$(DATA) $(BIN)/hmimic evaluate --compare $(sort $(wildcard runs/loss-*-seed*)) -o reports/losses
loss-job-%: $(STAMP) data/processed/retarget/index.json
	$(MAKE) --no-print-directory loss LOSS=$(firstword $(subst @, ,$*)) SEED=$(lastword $(subst @, ,$*))

# Issue 14: Unitree G1 on its own walk clips. make g1 trains the committed G1 policy's recipe
# (models/g1-walk-push-gait-wide-2h: the gait clock, seed 0, both cores, until 2.0 h of collect +
# update); running it again resumes for G1_ITERS more (MAX_HOURS=H moves the budget; the stop is
# timed, so a run on another machine stops at another iteration). G1_CONFIG=... G1_RUN=...
# [G1_FROM=models/...] trains another recipe (pipelines/configs/g1-*.yaml); G1_TWO_CORES= (empty)
# runs on one core, as the ablations do.
G1_CLIPS  = $(addprefix $(DATA)/mocap/,cmu_02_01_walk.bvh sfu_0005_Walking001.bvh cmu_131_01_start_walk_stop.bvh)
G1_INDEX  = data/processed/retarget-g1-walk/index.json
G1_CONFIG ?= pipelines/configs/g1-walk-push-gait-wide.yaml
G1_RUN    ?= runs/g1-walk-push-gait-wide
G1_ITERS  ?= 20000
G1_HOURS  ?= 2.0
G1_TWO_CORES ?= 1
# G1_TWO_CORES=1: the config's own threads (both cores) instead of one core
G1_THREADS = --set runner.checkpoint_every=100 $(if $(G1_TWO_CORES),,--set runner.torch_threads=1 \
  --set runner.inference_threads=1 --set env.nthread=1)
$(G1_INDEX): $(G1_CLIPS) | $(STAMP)
	$(DATA_LOCK) env HMIMIC_DATA=$(DATA) $(BIN)/hmimic retarget $(G1_CLIPS) --robot g1 -o $(dir $(G1_INDEX))
g1: $(STAMP) $(G1_INDEX)
	HMIMIC_DATA=$(DATA) $(BIN)/hmimic train --robot g1 --index $(G1_INDEX) --iterations $(G1_ITERS) \
	  -o $(G1_RUN) $(G1_THREADS) --max-hours $(or $(MAX_HOURS),$(G1_HOURS)) $(if $(wildcard $(G1_RUN)/checkpoint.pt),--resume,--config $(G1_CONFIG) \
	  $(if $(G1_FROM),--init-from $(G1_FROM)))

# The arm's gait (with frames), sweep, yaw tracking and push matrix on seed 12345 (not a
# training seed), then the ablation table of every arm run so far beside the warm start.
ABL_EVAL_SEED ?= 12345
ablation-eval: $(STAMP)
	MUJOCO_GL=egl HMIMIC_DATA=$(DATA) $(BIN)/hmimic evaluate runs/ablation-$(ARM) --protocol gait,sweep,turn,push,stand \
	  --video --max 1.25 --seed $(ABL_EVAL_SEED) -o reports/ablation-$(ARM)

ablation-table: $(STAMP)
	HMIMIC_DATA=$(DATA) $(BIN)/hmimic evaluate --compare $(ABL_FROM) $(sort $(patsubst %/config.json,%,$(wildcard runs/ablation-*/config.json))) -o reports/ablation

# The README's results table from each kept model's evaluation/summary.json.
readme: $(STAMP)
	$(BIN)/python pipelines/readme_results.py

# Issue 39: one JAXON policy for every gait (pipelines/configs/jaxon-all-gaits.yaml), from the
# committed walker. Resumable: running it again continues the run until the run's collect +
# update time reaches ALL_GAITS_HOURS (the lineage budget is 30 h, of which the walker's
# lineage took 7.37 h and a discarded first start 0.24 h, so the run itself may take 22.39 h).
# Both cores; keep other work off the machine while it trains (contention slows collect +
# update, and the budget counts those hours, not samples).
ALL_GAITS_RUN   ?= runs/jaxon-all-gaits
ALL_GAITS_FROM  ?= models/jaxon-walk
ALL_GAITS_HOURS ?= 22.39
ALL_GAITS_ITERS ?= 200000
# overrides for a resumed segment (docs/experiments.md lists each segment's), e.g.
# ALL_GAITS_SET="policy.min_action_std=0.1"
ALL_GAITS_SET   ?=
# A fresh checkout has no runs/: the lineage resumes from its committed checkpoint
# (models/jaxon-all-gaits, copied to ALL_GAITS_RUN first), else it starts from the walker.
ALL_GAITS_KEPT  ?= models/jaxon-all-gaits
all-gaits: $(STAMP) data/processed/retarget/index.json
	@if [ ! -f $(ALL_GAITS_RUN)/checkpoint.pt ] && [ -f $(ALL_GAITS_KEPT)/checkpoint.pt ]; then \
	  mkdir -p $(dir $(ALL_GAITS_RUN)) && cp -r $(ALL_GAITS_KEPT) $(ALL_GAITS_RUN) && \
	  echo "resuming the committed $(ALL_GAITS_KEPT) in $(ALL_GAITS_RUN)"; fi
	HMIMIC_DATA=$(DATA) $(BIN)/hmimic train --iterations $(ALL_GAITS_ITERS) -o $(ALL_GAITS_RUN) \
	  --max-hours $(ALL_GAITS_HOURS) $(foreach s,$(ALL_GAITS_SET),--set $(s)) $(if $(or $(wildcard $(ALL_GAITS_RUN)/checkpoint.pt),$(wildcard $(ALL_GAITS_KEPT)/checkpoint.pt)),--resume,\
	  --config pipelines/configs/jaxon-all-gaits.yaml --init-from $(ALL_GAITS_FROM))

# The lineage's report, as issue 39 asks for it (seed 12345; EVAL_SEED=777 for selection): the sweep
# up to 3.5 m/s and back with the step sequences and an MP4 (8 environments), the gait beside
# every clip (32: 8 per clip) with frames, 128 stand episodes under pushes, pushes while walking
# at 1.0 and running at 2.5 m/s, turning at 2.8 m/s, and the sweep to 3.0 m/s in the
# standalone runner under nine setups. About 20 min on 2 cores with nothing else running.
ALL_GAITS_EVAL ?= $(ALL_GAITS_RUN)
EVAL_SEED ?= 12345
all-gaits-report: $(STAMP)
	MUJOCO_GL=egl HMIMIC_DATA=$(DATA) $(BIN)/hmimic evaluate $(ALL_GAITS_EVAL) --seed $(EVAL_SEED) \
	  --protocol transitions,turn --max 3.5 --envs 8 --video -o reports/all-gaits-$(EVAL_SEED)/sweep
	MUJOCO_GL=egl HMIMIC_DATA=$(DATA) $(BIN)/hmimic evaluate $(ALL_GAITS_EVAL) --seed $(EVAL_SEED) \
	  --protocol gait,stand,push --envs 32 --video --set stand_episodes=128 \
	  --set 'push_speeds_m_s=[1.0,2.5]' -o reports/all-gaits-$(EVAL_SEED)/gait
	HMIMIC_DATA=$(DATA) $(BIN)/hmimic evaluate $(ALL_GAITS_EVAL) --seed $(EVAL_SEED) \
	  --protocol sim2sim_sweep --max 3.0 -o reports/all-gaits-$(EVAL_SEED)/sim2sim
	@echo "reports/all-gaits-$(EVAL_SEED)/{sweep,gait,sim2sim}/report.md"

# ... and its mode-collapse arms (pipelines/configs/jaxon-all-gaits-{wgan,bce}.yaml): the same
# settings under another loss from the same walker, 13,021 iterations = 20.0 M samples each
# (resumable); the wgan-sb arm is the main lineage's first 20 M samples.
ARM_ITERS ?= 13021
collapse-arm: $(STAMP) data/processed/retarget/index.json
	HMIMIC_DATA=$(DATA) $(BIN)/hmimic train --iterations $(ARM_ITERS) -o runs/collapse-$(ARM) \
	  $(if $(wildcard runs/collapse-$(ARM)/checkpoint.pt),--resume,\
	  --config pipelines/configs/jaxon-all-gaits-$(ARM).yaml --init-from $(ALL_GAITS_FROM))

# ... and its arms from the committed checkpoint (pipelines/configs/jaxon-all-gaits-ARM.yaml,
# ARM=label: the label-conditioned critic; ARM=cadence: a gait clock that follows the command;
# ALL_GAITS_KEPT=DIR another checkpoint), each in runs/all-gaits-ARM, resumable, until
# its own collect + update time reaches ARM_HOURS (they count in the lineage's 30 h only if one
# replaces the main lineage).
ARM_HOURS ?= 2.0
all-gaits-arm: $(STAMP) data/processed/retarget/index.json
	HMIMIC_DATA=$(DATA) $(BIN)/hmimic train --iterations $(ALL_GAITS_ITERS) \
	  -o runs/all-gaits-$(ARM) --max-hours $(ARM_HOURS) \
	  $(if $(wildcard runs/all-gaits-$(ARM)/checkpoint.pt),--resume,\
	  --config pipelines/configs/jaxon-all-gaits-$(ARM).yaml --init-from $(ALL_GAITS_KEPT))

clean:
	rm -rf $(VENV) data/processed/* reports .pytest_cache .mypy_cache .ruff_cache
