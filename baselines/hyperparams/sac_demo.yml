# sac-demo in rl-zoo3's format: SAC with the task's action-space demonstrations kept in its
# replay buffer, half of every mini-batch (RLPD's symmetric sampling; baselines.demo_replay):
#   python -m rl_zoo3.train --algo sac --env lfd_gym/SitUpJoint-v0 --gym-packages lfd_gym \
#       --conf-file baselines/hyperparams/sac_demo.yml
# Every entry is its id's sac.yml entry (copied, not tuned; lfd-bench's sac-demo reads sac.yml
# itself) plus three keys only (tests/baselines/test_demo_replay_zoo.py checks both):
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

lfd_gym/SitUpJoint-v0: *continuous
lfd_gym/WalkJoint-v0: *continuous
lfd_gym/BoxLift-v0: *continuous
lfd_gym/AppleReach-v0: *continuous
