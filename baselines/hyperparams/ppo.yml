# PPO hyperparameters for the lfd-gym tasks, in rl-zoo3's format:
#   python -m rl_zoo3.train --algo ppo --env lfd_gym/SitUpJoint-v0 --gym-packages lfd_gym \
#       --conf-file baselines/hyperparams/ppo.yml
# lfd-bench reads the same entries (baselines.sb3.make_model) and replaces `env_wrapper` by the
# cell's shaping; `n_timesteps` is rl-zoo3's budget only (lfd-bench uses the config's `steps`).
# Except the entries marked "tuned" (issue 21: one Optuna study per id on the unshaped task,
# records in baselines/hyperparams/tuning/, python -m baselines.bench.tune), every setting is an
# rl-zoo3 2.x default for a similar task, named in the comment above the anchor; deviations are
# listed line by line.
#
# Continuous (Box) joint-torque tasks: rl-zoo3's PPO entry for HalfCheetah-v4 (a MuJoCo
# locomotion task with a Box action space in [-1, 1]), copied as is except `n_timesteps`.
continuous: &continuous
  policy: 'MlpPolicy'
  n_timesteps: !!float 1e5       # zoo: 1e6; our tasks' episodes are 24-200 decisions long
  n_envs: 1                      # zoo
  normalize: true                # zoo (VecNormalize of observations and rewards)
  batch_size: 64                 # zoo
  n_steps: 512                   # zoo
  gamma: 0.98                    # zoo
  learning_rate: !!float 2.0633e-05  # zoo
  ent_coef: 0.000401762          # zoo
  clip_range: 0.1                # zoo
  n_epochs: 20                   # zoo
  gae_lambda: 0.92               # zoo
  max_grad_norm: 0.8             # zoo
  vf_coef: 0.58096               # zoo
  policy_kwargs: "dict(log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, net_arch=dict(pi=[256, 256], vf=[256, 256]))"  # zoo
  monitor_kwargs: "dict(info_keywords=('is_success',))"   # ours: log info['is_success']
  env_wrapper:                   # ours: edit `shaping` (none, pts-lcs, euclidean, time-warping)
    - baselines.sb3.DemoShaping: {shaping: none, mode: potential, gamma: 0.98}
    - lfd_gym.wrappers.PadSensorTrace

# Discrete keyframe tasks (2-4 decisions an episode, each ~0.4 s of simulated motion):
# rl-zoo3's PPO entry for CartPole-v1 (its small Discrete task).
discrete: &discrete
  policy: 'MlpPolicy'
  n_timesteps: !!float 2e4       # zoo: 1e5
  n_envs: 1                      # zoo: 8; one env so that a rollout costs 64 keyframe decisions
  n_steps: 64                    # zoo: 32 with 8 envs (256 a rollout); 64 with one env
  batch_size: 64                 # zoo: 256 (cannot exceed the rollout)
  gae_lambda: 0.8                # zoo
  gamma: 0.98                    # zoo
  n_epochs: 20                   # zoo
  ent_coef: 0.0                  # zoo
  learning_rate: lin_0.001       # zoo
  clip_range: lin_0.2            # zoo
  monitor_kwargs: "dict(info_keywords=('is_success',))"
  env_wrapper:
    - baselines.sb3.DemoShaping: {shaping: none, mode: potential, gamma: 0.98}
    - lfd_gym.wrappers.PadSensorTrace

# Tuned once on the unshaped task (issue 21): the best of 10 Optuna trials, 400 steps each,
# training seed 0 (record: baselines/hyperparams/tuning/ppo-SitUp-v0.json): trials [0, 4, 7, 9]
# tie at AUC 0.528 (final score 1.0); the first is taken. Rollouts longer than the
# budget (n_steps 512, 1024) never update and score below a random policy.
lfd_gym/SitUp-v0:
  <<: *discrete
  learning_rate: 0.00037561961444998357   # tuned (constant, not the zoo's lin_0.001)
  n_steps: 128                  # tuned
  batch_size: 128               # tuned
  n_epochs: 5                    # tuned
  gamma: 0.99                    # tuned
  gae_lambda: 0.95               # tuned
  ent_coef: 0.0014557916623227794  # tuned
  clip_range: 0.3                # tuned (constant, not the zoo's lin_0.2)
  env_wrapper:
    - baselines.sb3.DemoShaping: {shaping: none, mode: potential, gamma: 0.99}
    - lfd_gym.wrappers.PadSensorTrace
lfd_gym/Walk-v0: *discrete
# Tuned once on the unshaped task (issue 21): the best of 10 Optuna trials, 5000 steps each,
# training seed 0, objective the AUC of the normalised score (record:
# baselines/hyperparams/tuning/ppo-SitUpJoint-v0.json, command inside; best trial 8: AUC 0.50,
# final score 0.74, against 0.08-0.46 of the other nine). Every shaping and demonstration use
# of this id runs with these settings.
lfd_gym/SitUpJoint-v0:
  <<: *continuous
  learning_rate: 0.0007531814311851962   # tuned
  n_steps: 256                   # tuned
  batch_size: 128                # tuned
  n_epochs: 10                   # tuned
  gamma: 0.95                    # tuned
  gae_lambda: 0.95               # tuned
  ent_coef: 1.3949790122056413e-05  # tuned
  clip_range: 0.2                # tuned
  policy_kwargs: "dict(log_std_init=-1.0, ortho_init=False, activation_fn=nn.ReLU, net_arch=dict(pi=[256, 256], vf=[256, 256]))"  # tuned log_std_init
  env_wrapper:
    - baselines.sb3.DemoShaping: {shaping: none, mode: potential, gamma: 0.95}
    - lfd_gym.wrappers.PadSensorTrace
# Tuned once on the unshaped task (issue 21): the best of 10 Optuna trials, 10000 steps each,
# training seed 0 (record: baselines/hyperparams/tuning/ppo-WalkJoint-v0.json): best trial
# 9, AUC 0.142, final score 0.22; five trials lie within
# 0.022 of it (one seed each: the study tells these apart no better than its noise).
lfd_gym/WalkJoint-v0: &tuned_walkjoint
  <<: *continuous
  learning_rate: 0.00015079479089830122   # tuned
  n_steps: 256                   # tuned
  batch_size: 32                 # tuned
  n_epochs: 10                   # tuned
  gamma: 0.95                    # tuned
  gae_lambda: 0.95               # tuned
  ent_coef: 3.562014611055912e-05  # tuned
  clip_range: 0.3                # tuned
  policy_kwargs: "dict(log_std_init=-1.0, ortho_init=False, activation_fn=nn.ReLU, net_arch=dict(pi=[256, 256], vf=[256, 256]))"  # tuned log_std_init
  env_wrapper:
    - baselines.sb3.DemoShaping: {shaping: none, mode: potential, gamma: 0.95}
    - lfd_gym.wrappers.PadSensorTrace
# Tuned once on the unshaped task (issue 21): the best of 10 Optuna trials, 8000 steps each,
# training seed 0 (record: baselines/hyperparams/tuning/ppo-BoxLift-v0.json): best trial 6,
# AUC 0.083, final score 0.11; the other nine AUC -0.045 to 0.017. At 8000 steps (20 episodes)
# no trial gets far from a random policy: the box lift is the dearest id to learn from scratch.
lfd_gym/BoxLift-v0: &tuned_boxlift
  <<: *continuous
  learning_rate: 0.000128089988707509   # tuned
  n_steps: 512                   # tuned
  batch_size: 64                 # tuned
  n_epochs: 20                   # tuned
  gamma: 0.95                    # tuned
  gae_lambda: 0.98               # tuned
  ent_coef: 1.3766099423010996e-07  # tuned
  clip_range: 0.3                # tuned
  policy_kwargs: "dict(log_std_init=0.0, ortho_init=False, activation_fn=nn.ReLU, net_arch=dict(pi=[256, 256], vf=[256, 256]))"  # tuned log_std_init
  env_wrapper:
    - baselines.sb3.DemoShaping: {shaping: none, mode: potential, gamma: 0.95}
    - lfd_gym.wrappers.PadSensorTrace
# Tuned once on the unshaped task (issue 21): the best of 10 Optuna trials, 10000 steps each,
# training seed 0 (record: baselines/hyperparams/tuning/ppo-AppleReach-v0.json): best trial 7,
# AUC 0.275, final score 0.71; the other nine score AUC -0.25 to 0.07 (below 0: worse than a
# uniform random policy's task progress). The shaping reference of this id comes from the six
# human demonstrators' wrist paths replayed through the env (issue 20), as for the other ids.
lfd_gym/AppleReach-v0: &tuned_applereach
  <<: *continuous
  learning_rate: 0.0012484398885548977   # tuned
  n_steps: 1024                  # tuned
  batch_size: 128                # tuned
  n_epochs: 10                   # tuned
  gamma: 0.95                    # tuned
  gae_lambda: 0.9                # tuned
  ent_coef: 3.6818172485160546e-05  # tuned
  clip_range: 0.3                # tuned
  policy_kwargs: "dict(log_std_init=-1.0, ortho_init=False, activation_fn=nn.ReLU, net_arch=dict(pi=[256, 256], vf=[256, 256]))"  # tuned log_std_init
  env_wrapper:
    - baselines.sb3.DemoShaping: {shaping: none, mode: potential, gamma: 0.95}
    - lfd_gym.wrappers.PadSensorTrace

# Gymnasium MuJoCo ids (lfd-bench wraps them in lfd_gym.wrappers.SensorTrace; configs/foreign.yaml).
# rl-zoo3 2.x's PPO entries for Hopper-v4 and Walker2d-v4 (ppo.yml, "# 10 mujoco envs"), copied
# as is except `n_timesteps`, for the v5 ids (same models and rewards, v5's defaults).
foreign-wrapper: &foreign-wrapper
  monitor_kwargs: "dict()"       # ours: no info['is_success'] to log (no success test)
  env_wrapper:                   # ours: the sensor trace, then the shaping (rl-zoo3 only)
    - lfd_gym.wrappers.SensorTrace
    - baselines.sb3.DemoShaping: {shaping: none, mode: potential, gamma: 0.99}
    - lfd_gym.wrappers.PadSensorTrace
Hopper-v5:
  <<: *foreign-wrapper
  normalize: true                # zoo
  n_envs: 1                      # zoo
  policy: 'MlpPolicy'            # zoo
  n_timesteps: !!float 1e5       # zoo: 1e6
  batch_size: 32                 # zoo
  n_steps: 512                   # zoo
  gamma: 0.999                   # zoo
  learning_rate: 9.80828e-05     # zoo
  ent_coef: 0.00229519           # zoo
  clip_range: 0.2                # zoo
  n_epochs: 5                    # zoo
  gae_lambda: 0.99               # zoo
  max_grad_norm: 0.7             # zoo
  vf_coef: 0.835671              # zoo
  policy_kwargs: "dict(log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, net_arch=dict(pi=[256, 256], vf=[256, 256]))"  # zoo
Walker2d-v5:
  <<: *foreign-wrapper
  normalize: true                # zoo
  n_envs: 1                      # zoo
  policy: 'MlpPolicy'            # zoo
  n_timesteps: !!float 1e5       # zoo: 1e6
  batch_size: 32                 # zoo
  n_steps: 512                   # zoo
  gamma: 0.99                    # zoo
  learning_rate: 5.05041e-05     # zoo
  ent_coef: 0.000585045          # zoo
  clip_range: 0.1                # zoo
  n_epochs: 20                   # zoo
  gae_lambda: 0.95               # zoo
  max_grad_norm: 1               # zoo
  vf_coef: 0.871923              # zoo
# The v1 ids (issue 35: rewards whose optimum is the task) take their v0 id's tuned entry as it
# is: not re-tuned on the v1 reward (a study per v1 id is owed; the v1 slice,
# results/v1_slice, says so beside its numbers).
lfd_gym/WalkJoint-v1: *tuned_walkjoint
lfd_gym/AppleReach-v1: *tuned_applereach
lfd_gym/BoxLift-v1: *tuned_boxlift
