# A2C hyperparameters in rl-zoo3's format (see ppo.yml for how they are used). Not tuned.
# Continuous: rl-zoo3's A2C MuJoCo defaults (the HalfCheetah-v4 anchor: normalize, MlpPolicy,
# everything else SB3's A2C defaults: n_steps 5, learning_rate 7e-4, gamma 0.99).
continuous: &continuous
  policy: 'MlpPolicy'
  n_timesteps: !!float 1e5       # zoo: 1e6
  normalize: true                # zoo
  monitor_kwargs: "dict(info_keywords=('is_success',))"
  env_wrapper:
    - baselines.sb3.DemoShaping: {shaping: none, mode: potential, gamma: 0.99}
    - lfd_gym.wrappers.PadSensorTrace
# Discrete: rl-zoo3's A2C entry for CartPole-v1.
discrete: &discrete
  policy: 'MlpPolicy'
  n_timesteps: !!float 2e4       # zoo: 5e5
  n_envs: 1                      # zoo: 8 (one env: each decision is ~0.4 s of simulated motion)
  ent_coef: 0.0                  # zoo
  monitor_kwargs: "dict(info_keywords=('is_success',))"
  env_wrapper:
    - baselines.sb3.DemoShaping: {shaping: none, mode: potential, gamma: 0.99}
    - lfd_gym.wrappers.PadSensorTrace

lfd_gym/SitUp-v0: *discrete
lfd_gym/Walk-v0: *discrete
lfd_gym/SitUpJoint-v0: *continuous
lfd_gym/WalkJoint-v0: *continuous
lfd_gym/BoxLift-v0: *continuous  # the continuous defaults above, not tuned for the box lift
lfd_gym/AppleReach-v0: *continuous  # its shaping reference: the human wrist paths (issue 20)
