# The lfd-gym leaderboard: every registered id x every shaping x the learners that apply x 5 seeds.
#   lfd-bench run leaderboard --workers 2      # writes results/leaderboard/
# Sized to finish in under 2 hours on 2 cores (the timed run is in configs/README.md). Cells that
# do not apply (DQN on a Box action space, Q-learning without state_index, shaping on a task
# without a teacher) are listed as skipped with their reason. A2C and TD3 are learners of the
# grid (lfd-bench list, tests, configs of your own) but not of this one: within the 2-hour budget
# PPO stands for the on-policy and SAC for the off-policy deep learners. Headline modes: the
# paper's learner (tabular Q) runs both the paper's form of the sub-goal reward and the
# potential-based one; the SB3 learners run the potential-based form only (policy-invariant,
# the form deep-RL users should start from); PI² and REPS (open-loop DMP policies,
# baselines/bench/episodic.py) run both forms, as tabular Q does.
experiment: leaderboard
description: every id x every shaping x applicable learners x 5 seeds
output: results/leaderboard
tasks: all
shapings:
  - name: none
  - name: pts-lcs
    modes: [paper, potential]
  - name: euclidean
    modes: [paper, potential]
  - name: time-warping
    modes: [paper, potential]
  - name: phase-likelihood   # STARHMM phase progress
    modes: [paper, potential]
learners:
  - name: qlearning          # the paper's protocol: stop after 3 consecutive successes
    # 40 and 1000 episodes (the paper's); the joint-torque, apple and box ids are listed so that
    # the report says why Q-learning does not apply there (Box actions)
    steps: {lfd_gym/SitUp-v0: 80, lfd_gym/Walk-v0: 4000, lfd_gym/SitUpJoint-v0: 80,
            lfd_gym/WalkJoint-v0: 80, lfd_gym/AppleReach-v0: 80, lfd_gym/BoxLift-v0: 80}
    kwargs: {n_consecutive: 3}
  - name: ppo
    modes: [potential]
    steps: {lfd_gym/SitUp-v0: 400, lfd_gym/Walk-v0: 800, lfd_gym/SitUpJoint-v0: 10000,
            lfd_gym/WalkJoint-v0: 10000, lfd_gym/AppleReach-v0: 10000, lfd_gym/BoxLift-v0: 4000}
  - name: dqn                # the Box ids are listed so that the report says why DQN is skipped
    modes: [potential]
    steps: {lfd_gym/SitUp-v0: 400, lfd_gym/Walk-v0: 800, lfd_gym/SitUpJoint-v0: 2000,
            lfd_gym/WalkJoint-v0: 2000, lfd_gym/AppleReach-v0: 2000, lfd_gym/BoxLift-v0: 1500}
  - name: sac                # learning_starts 1000 (sac.yml): the rest of the budget trains;
    modes: [potential]       # the keyframe ids are listed so that the report says why SAC is skipped
    steps: {lfd_gym/SitUpJoint-v0: 2000, lfd_gym/WalkJoint-v0: 2000,
            lfd_gym/AppleReach-v0: 2000, lfd_gym/BoxLift-v0: 1500, lfd_gym/SitUp-v0: 400,
            lfd_gym/Walk-v0: 800}
  # The papers' episodic learners. Budgets from one measured cell per task (configs/README.md):
  # ~10 CPU s a SitUpJoint cell, ~5.5 WalkJoint, ~12 AppleReach, so their 190 cells cost about
  # 1,500 CPU s. BoxLift-v0 is left out: its evaluation alone (10 episodes x 400 steps x 5
  # points) and one REPS iteration (20 x 400 steps) cost 54 CPU s a cell, so its 90 cells would
  # take ~4,900 CPU s, three times the learners' share. The keyframe ids are listed so that the
  # report says why PI² and REPS are skipped there (Discrete actions). Since issue 20 both start
  # from the DMP imitated from an action-space demonstration (init: demo, the default; the cells'
  # keys name it); the PI²/REPS rows of the committed results/leaderboard predate that (θ = 0,
  # today's init: zero) until the leaderboard is rerun. configs/init_demo.yaml compares the two.
  - name: pi2                # K = 10 roll-outs of H steps an iteration: 4 iterations on the
    steps: {lfd_gym/SitUpJoint-v0: 2400, lfd_gym/WalkJoint-v0: 2400,   # sit-up, 2 on the apple
            lfd_gym/AppleReach-v0: 4000, lfd_gym/SitUp-v0: 40, lfd_gym/Walk-v0: 40}
  - name: reps               # K = 20: 2 iterations on the sit-up, 1 on the apple
    steps: {lfd_gym/SitUpJoint-v0: 2400, lfd_gym/WalkJoint-v0: 2400,
            lfd_gym/AppleReach-v0: 4000, lfd_gym/SitUp-v0: 40, lfd_gym/Walk-v0: 40}
seeds: 5
evaluation: {episodes: 10, points: 4}
reference: {n_demos: 10, demo_seed: 0}
