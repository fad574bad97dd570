# sac-demo in rl-zoo3's format: SAC with the task's action-space demonstrations kept in its
# replay buffer, half of every mini-batch (RLPD's symmetric sampling; baselines.demo_replay):
#   python -m rl_zoo3.train --algo sac --env lfd_gym/SitUpJoint-v0 --gym-packages lfd_gym \
#       --conf-file baselines/hyperparams/sac_demo.yml
# Every entry is its id's sac.yml entry (copied, the tuned ones too; lfd-bench's sac-demo reads
# sac.yml itself) plus three keys only (tests/baselines/test_demo_replay_zoo.py checks both):
# - replay_buffer_class: baselines.demo_replay.DemoReplayBuffer. rl-zoo3 passes the string to
#   `eval`, in whose scope its own get_class_by_name is (lfd-bench reads it as data,
#   baselines.safe_literal: no other class may be named);
# - replay_buffer_kwargs: demo_fraction 0.5 (RLPD);
# - callback: baselines.zoo_callbacks.AddDemonstrations, which at the start of learn() makes the
#   id's n_demos action-space demonstrations from demo_seed (the learner's condition, as an
#   lfd-bench cell's reference n_demos, demo_seed) and keeps them in the buffer, replayed through
#   `shaping`/`mode` for their rewards: edit them with env_wrapper's DemoShaping (the callback
#   refuses a shaping other than the training env's).
# Only the lfd-gym ids of sac.yml: those with action-space demonstrations (lfd_gym.demos.
# action_demos); the Gymnasium ids (Hopper-v5, Walker2d-v5) have none.
continuous: &continuous
  # sac.yml's `continuous`, as is
  policy: 'MlpPolicy'
  n_timesteps: !!float 1e5       # zoo: 1e6
  learning_starts: 1000          # zoo: 10000, more than a leaderboard cell's whole budget
  monitor_kwargs: "dict(info_keywords=('is_success',))"
  env_wrapper:
    - baselines.sb3.DemoShaping: {shaping: none, mode: potential, gamma: 0.99}
    - lfd_gym.wrappers.PadSensorTrace
  # the demonstrations
  replay_buffer_class: "get_class_by_name('baselines.demo_replay.DemoReplayBuffer')"
  replay_buffer_kwargs: {demo_fraction: 0.5}
  callback:
    - baselines.zoo_callbacks.AddDemonstrations:
        {n_demos: 10, demo_seed: 0, shaping: none, mode: potential}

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
