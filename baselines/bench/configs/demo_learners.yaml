# Learning from the demonstrations, not only shaping with them (issue 20, items 3, 4, 6): behaviour
# cloning (bc) and SAC with the demonstrations in its replay buffer (sac-demo, RLPD's symmetric
# sampling), beside the same learners without demonstrations (ppo, sac: shaping none), 10 seeds.
#   lfd-bench run demo_learners --workers 2      # writes results/demo_learners/
# Demonstrations: lfd_gym.demos.action_demos(id, 10, seed=0, condition="learner"), the id's own
# demonstrator in its action space. P(improve) of `replay` is over sac's `none` (the same yml
# entry, the same kwargs), of `bc` over ppo's `none` (BC takes no environment step; PPO its budget
# below). Sized for a shared 2-core machine, so every budget is short and stated:
# - sac, sac-demo: 600 environment steps with learning_starts 100 (sac.yml: 1000, more than the
#   budget), i.e. 500 SAC updates; the same kwargs for both, so the rows differ in the buffer only.
# - bc: 500 gradient steps (batch 256, MLP 256-256), no environment step.
# - ppo: the leaderboard's budgets on the keyframe sit-up and the Box ids except BoxLift-v0
#   (1000 instead of 4000); not on Walk-v0 (a keyframe decision costs 0.7 s: 800 steps would be
#   560 CPU s a cell), where the bc row has no P(improve).
# - evaluation: 5 episodes at step 0 and at the end (points: 1), the leaderboard's 10 x 4 being
#   most of a BoxLift cell's cost.
# Cost (measured cells, CPU s): see results/demo_learners/leaderboard.md (column CPU s) and the
# total in its meta.json.
experiment: demo_learners
description: bc and sac-demo (replay) beside ppo and sac without demonstrations, every id, 10 seeds
output: results/demo_learners
tasks: all
shapings:
  - name: none
learners:
  - name: ppo
    steps: {lfd_gym/SitUp-v0: 200, lfd_gym/SitUpJoint-v0: 2000, lfd_gym/WalkJoint-v0: 2000,
            lfd_gym/AppleReach-v0: 2000, lfd_gym/BoxLift-v0: 1000}
  - name: sac
    steps: {lfd_gym/SitUpJoint-v0: 600, lfd_gym/WalkJoint-v0: 600,
            lfd_gym/AppleReach-v0: 600, lfd_gym/BoxLift-v0: 600}
    kwargs: {learning_starts: 100}
  - name: sac-demo
    steps: {lfd_gym/SitUpJoint-v0: 600, lfd_gym/WalkJoint-v0: 600,
            lfd_gym/AppleReach-v0: 600, lfd_gym/BoxLift-v0: 600}
    kwargs: {learning_starts: 100}
  - name: bc                 # gradient steps; the keyframe ids included (Discrete: cross-entropy)
    steps: 500
seeds: 10
evaluation: {episodes: 5, points: 1}
reference: {n_demos: 10, demo_seed: 0}
