# SAC hyperparameters in rl-zoo3's format (see ppo.yml for how they are used). Except the
# entries marked "tuned" (issue 21: one Optuna study per id on the unshaped task, records in
# baselines/hyperparams/tuning/, python -m baselines.bench.tune sac ID --trials 10 --steps 4000):
# rl-zoo3's SAC MuJoCo defaults (the HalfCheetah-v4 anchor: MlpPolicy, learning_starts 10000,
# everything else SB3's SAC defaults), with one deviation:
continuous: &continuous
  policy: 'MlpPolicy'
  n_timesteps: !!float 1e5       # zoo: 1e6
  learning_starts: 1000          # zoo: 10000, more than a leaderboard cell's whole budget
  monitor_kwargs: "dict(info_keywords=('is_success',))"
  env_wrapper:
    - baselines.sb3.DemoShaping: {shaping: none, mode: potential, gamma: 0.99}
    - lfd_gym.wrappers.PadSensorTrace

# sac-demo (lfd-bench, baselines.demo_replay) reads these same entries and only replaces the
# replay buffer: baselines.demo_replay.DemoReplayBuffer (replay_buffer_kwargs demo_fraction 0.5,
# RLPD's symmetric sampling), filled before learn() with the id's action-space demonstrations
# replayed through the cell's env for its rewards. rl-zoo3 trains it from sac_demo.yml: these
# entries plus that buffer and the callback that fills it (baselines.zoo_callbacks.
# AddDemonstrations; keep the two files' shared keys equal, a test checks them); bc is not an RL
# algorithm and has no yml (baselines.bc, config kwargs).
# Tuned once on the unshaped task (issue 21): the best of 10 Optuna trials, 4000 steps
# each, training seed 0, objective the AUC of the normalised score (record:
# baselines/hyperparams/tuning/sac-SitUpJoint-v0.json, command inside): best trial 7, AUC
# 0.77, final score 0.99; three other trials (all train_freq 1, learning_starts 100) lie
# within 0.06 of it, the train_freq 4 and 8 trials at 0.07-0.08. Every shaping and
# demonstration use of this id runs with these settings.
lfd_gym/SitUpJoint-v0:
  <<: *continuous
  learning_rate: 0.0012902902879256717 # tuned
  batch_size: 256                  # tuned
  gamma: 0.95                      # tuned
  tau: 0.01                        # tuned
  train_freq: 1                    # tuned
  learning_starts: 100             # tuned
  env_wrapper:
    - baselines.sb3.DemoShaping: {shaping: none, mode: potential, gamma: 0.95}
    - lfd_gym.wrappers.PadSensorTrace
# Tuned once on the unshaped task (issue 21): the best of 10 Optuna trials, 4000 steps
# each, training seed 0, objective the AUC of the normalised score (record:
# baselines/hyperparams/tuning/sac-WalkJoint-v0.json, command inside): best trial 0, AUC
# 0.14, final score 0.14; the other nine lie at -0.03 to 0.06 (one seed each). Every shaping
# and demonstration use of this id runs with these settings.
lfd_gym/WalkJoint-v0:
  <<: *continuous
  learning_rate: 0.0006466422717414558 # tuned
  batch_size: 64                   # tuned
  gamma: 0.98                      # tuned
  tau: 0.01                        # tuned
  train_freq: 1                    # tuned
  learning_starts: 100             # tuned
  env_wrapper:
    - baselines.sb3.DemoShaping: {shaping: none, mode: potential, gamma: 0.98}
    - lfd_gym.wrappers.PadSensorTrace
# Tuned once on the unshaped task (issue 21): the best of 10 Optuna trials, 4000 steps each,
# training seed 0, objective the AUC of the normalised score (record:
# baselines/hyperparams/tuning/sac-BoxLift-v0.json, command inside): best trial 7, AUC 0.12, final
# score 0.15; trial 5 is next (0.11), the other eight -0.03 to 0.06: at 4000 steps (10 episodes)
# no trial gets far from a random policy, as PPO's study found at 8000. Every shaping and
# demonstration use of this id runs with these settings.
lfd_gym/BoxLift-v0:
  <<: *continuous
  learning_rate: 0.0019291109579038124 # tuned
  batch_size: 256                  # tuned
  gamma: 0.99                      # tuned
  tau: 0.005                       # tuned
  train_freq: 1                    # tuned
  learning_starts: 1000            # tuned
  env_wrapper:
    - baselines.sb3.DemoShaping: {shaping: none, mode: potential, gamma: 0.99}
    - lfd_gym.wrappers.PadSensorTrace
# Tuned once on the unshaped task (issue 21): the best of 10 Optuna trials, 4000 steps each,
# training seed 0, objective the AUC of the normalised score (record:
# baselines/hyperparams/tuning/sac-AppleReach-v0.json, command inside): best trial 3, AUC 0.29,
# final score 0.43; trial 2 ties it (0.28); final scores -0.22 to 0.64 over the ten, one seed
# each, so the study separates these settings no better than its noise. Every shaping and
# demonstration use of this id runs with these settings.
lfd_gym/AppleReach-v0:
  <<: *continuous
  learning_rate: 0.0002923653641656045 # tuned
  batch_size: 128                  # tuned
  gamma: 0.95                      # tuned
  tau: 0.01                        # tuned
  train_freq: 1                    # tuned
  learning_starts: 500             # tuned
  env_wrapper:
    - baselines.sb3.DemoShaping: {shaping: none, mode: potential, gamma: 0.95}
    - lfd_gym.wrappers.PadSensorTrace

# Gymnasium MuJoCo ids (lfd-bench wraps them in lfd_gym.wrappers.SensorTrace; configs/foreign.yaml):
# rl-zoo3 2.x's SAC entries for Hopper-v4 and Walker2d-v4 (both `<<: *mujoco-defaults`, the
# HalfCheetah-v4 anchor: MlpPolicy, learning_starts 10000, SB3's SAC defaults), for the v5 ids.
foreign: &foreign
  policy: 'MlpPolicy'            # zoo
  n_timesteps: !!float 1e5       # zoo: 1e6
  learning_starts: 1000          # zoo: 10000, more than a foreign.yaml cell's whole budget
  monitor_kwargs: "dict()"       # ours: no info['is_success'] to log (no success test)
  env_wrapper:                   # ours: the sensor trace, then the shaping (rl-zoo3 only)
    - lfd_gym.wrappers.SensorTrace
    - baselines.sb3.DemoShaping: {shaping: none, mode: potential, gamma: 0.99}
    - lfd_gym.wrappers.PadSensorTrace
Hopper-v5: *foreign
Walker2d-v5: *foreign
