# DQN hyperparameters in rl-zoo3's format (see ppo.yml for how they are used). Not tuned.
# rl-zoo3's DQN entry for CartPole-v1 (its small Discrete task), with the deviations marked:
# our keyframe tasks step ~30-40 decisions a second, so the zoo's replay warm-up and update
# period (1000 and 256 steps) would exceed a leaderboard cell's budget.
discrete: &discrete
  policy: 'MlpPolicy'
  n_timesteps: !!float 2e4       # zoo: 5e4
  learning_rate: !!float 2.3e-3  # zoo
  batch_size: 64                 # zoo
  buffer_size: 100000            # zoo
  learning_starts: 100           # zoo: 1000
  gamma: 0.99                    # zoo
  target_update_interval: 10     # zoo
  train_freq: 16                 # zoo: 256
  gradient_steps: 8              # zoo: 128 (same 1:2 ratio of updates to collected steps)
  exploration_fraction: 0.16     # zoo
  exploration_final_eps: 0.04    # zoo
  policy_kwargs: "dict(net_arch=[256, 256])"  # zoo
  monitor_kwargs: "dict(info_keywords=('is_success',))"
  env_wrapper:
    - baselines.sb3.DemoShaping: {shaping: none, mode: potential, gamma: 0.99}
    - lfd_gym.wrappers.PadSensorTrace

lfd_gym/SitUp-v0: *discrete
lfd_gym/Walk-v0: *discrete
