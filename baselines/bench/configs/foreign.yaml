# lfd-bench foreign slice (issue 13): the demonstration-based shapings on two Gymnasium MuJoCo
# envs, wrapped by lfd_gym.wrappers.SensorTrace (DEFAULT_SENSORS: the actuated joints' encoders,
# sampled every physics sub-step, 0.002 s). Each env's reference is the medoid of 10 episodes of
# a PPO policy trained without shaping (20000 steps, seed 0, deterministic predict), trained once
# and cached beside the store (<store dir>/policies/); its score is the evaluation return scaled
# between a uniform random policy (0) and that policy (1).
#   lfd-bench run foreign --workers 2
# Cost, measured with `nice -n 5` on this 2-core machine while it was loaded (load average ~8,
# so wall times were ~3x the CPU times below; CPU s is the cell's process_time):
#   Hopper-v5 reference build (PPO 20000 steps + 10 demos of 1000 steps + medoid + bounds):
#     144.5 s wall for the training alone; ~60 CPU s in all (the run's 76 CPU s less the cell
#     and start-up), Walker2d-v5 assumed the same (not measured);
#   Hopper-v5 PPO cell, 4096 steps, shaping none: 7.9 CPU s (22.0 s wall);
#   SAC: 300 steps (learning_starts 100) cost 4.2-5.3 CPU s a cell in the tiny run, so ~13 CPU s
#     for 800 steps (an extrapolation: the 800-step cell was not measured; the machine was too
#     loaded to finish it in the 4 minutes a run had).
# Estimate: 2 x 60 + 50 x ~9 (PPO) + 50 x ~13 (SAC) = ~1220 CPU s, about 20 CPU minutes
# (10 minutes wall on 2 idle cores). Measured: 9 min 42 s wall for all 100 cells with
# --workers 2 (cell wall times: PPO 6-18 s, SAC 8-17 s; results/foreign/). The budgets are far below what learns Hopper (zoo: 1e6
# steps): this slice shows the shapings running on foreign envs, not tuned learners.
experiment: foreign
description: >-
  PPO (4096 steps) and SAC (800 steps) on Hopper-v5 and Walker2d-v5 under SensorTrace, without
  and with every shaping in the paper's form, 5 seeds; references from a PPO policy trained
  without shaping (20000 steps); score = return between a random policy (0) and that policy (1).
output: results/foreign
tasks:
  - id: Hopper-v5
    reference: {policy: {learner: ppo, steps: 20000, seed: 0}, n_demos: 10, demo_seed: 0}
  - id: Walker2d-v5
    reference: {policy: {learner: ppo, steps: 20000, seed: 0}, n_demos: 10, demo_seed: 0}
shapings: all
learners:
  - name: ppo
    steps: 4096
    kwargs: {n_steps: 512}        # the zoo's; 8 updates in 4096 steps
  - name: sac
    steps: 800
    kwargs: {learning_starts: 200}   # the yml's 1000 would leave no update in 800 steps
seeds: 5
evaluation: {episodes: 5, points: 4}
