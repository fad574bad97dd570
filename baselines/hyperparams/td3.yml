# TD3 hyperparameters in rl-zoo3's format (see ppo.yml for how they are used). Not tuned.
# rl-zoo3's TD3 MuJoCo defaults (the HalfCheetah-v4 anchor), with one deviation:
continuous: &continuous
  policy: 'MlpPolicy'
  n_timesteps: !!float 1e5       # zoo: 1e6
  learning_starts: 1000          # zoo: 10000, more than a leaderboard cell's whole budget
  noise_type: 'normal'           # zoo
  noise_std: 0.1                 # zoo
  train_freq: 1                  # zoo
  gradient_steps: 1              # zoo
  learning_rate: !!float 1e-3    # zoo
  batch_size: 256                # zoo
  policy_kwargs: "dict(net_arch=[400, 300])"  # zoo
  monitor_kwargs: "dict(info_keywords=('is_success',))"
  env_wrapper:
    - baselines.sb3.DemoShaping: {shaping: none, mode: potential, gamma: 0.99}
    - lfd_gym.wrappers.PadSensorTrace

lfd_gym/SitUpJoint-v0: *continuous
lfd_gym/WalkJoint-v0: *continuous
lfd_gym/BoxLift-v0: *continuous  # the continuous defaults above, not tuned for the box lift
lfd_gym/AppleReach-v0: *continuous  # its shaping reference: the human wrist paths (issue 20)
