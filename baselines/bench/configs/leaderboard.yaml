# The lfd-gym leaderboard, headline tier (issue 21): every registered id x the shapings x the
# learners that learn at its budgets x 10 seeds, the graded score (lfd_gym.scores).
#   lfd-bench run leaderboard --workers 2 --resume-committed   # writes results/leaderboard/
# --resume-committed first imports the committed raw cells (results/leaderboard/cells.jsonl.gz)
# the store lacks, so a run on a new machine continues where the committed one stopped. The
# longer tier for clusters is leaderboard_cluster.yaml (lfd-bench run leaderboard_cluster
# --backend ray).
#
# Budgets. PPO: the tuned entry of each id (baselines/hyperparams/ppo.yml, "tuned"; the studies'
# records in baselines/hyperparams/tuning/) at the budget where the unshaped tuned baseline's
# mean normalised score is nearest 0.5 on its slope (results/calibration/budgets.md, from
# lfd-bench run calibration): SitUpJoint-v0 2500 (0.51), WalkJoint-v0 8000 (0.22, its plateau
# is 0.25); AppleReach-v0 takes the cheapest budget on the slope, 10000 (0.23; 0.47 at 16000
# would cost 60% more a cell). BoxLift-v0: the tuned baseline's best trial reached 0.11 at 8000
# steps (its study) and no affordable budget gets it to 0.2 (results/calibration); its best
# learner at this tier is PI² started from the demonstrations. SitUp-v0: 200 (its study's 400
# steps end at 1.0). Tabular Q: the paper's protocol (stop after 3 consecutive
# successes; 40 and 1000 episodes at most), whose measure is the episodes to convergence. PI²
# and REPS with the iterations of the previous leaderboard (PI² K = 10: 4 on the sit-up, 3 on
# the walk, 2 on the apple; REPS K = 20: half as many), in two rows of starts: from the DMP
# imitated from the action-space demonstration (init: demo, the papers' procedure), unshaped;
# and from θ = 0 (init: zero) with every shaping. Started from the demonstration, both sit up
# at the ceiling from the first iteration (the first 242 cells of this run: IQM 1.0, AUC 0.98,
# PI²'s shaping rows P(improve) 0.50 [0.50, 0.50]), so a shaping cannot show there; from θ = 0
# a 4-seed pilot ends near 1.0 on the sit-up with AUC 0.5-0.8 and near 0.1 on the walk. On the
# apple both starts end below the random policy at 4000 steps (a 3-seed pilot, PTS-LCS too):
# unshaped only. bc: 1000 gradient steps on the 10 action-space demonstrations, no env step.
#
# Compute (cpu_hours below): the cells' CPU seconds measured on 2 cores (one torch thread a
# cell); per task the report's "Compute" section gives the measured hours, and
# python -m baselines.bench.cost leaderboard --from results/leaderboard prices the cells not
# run yet from those run. Per cell, as measured before the run: PPO ~24 s on SitUp-v0, ~20 s
# SitUpJoint-v0, ~60 s WalkJoint-v0, ~110 s AppleReach-v0, ~230 s BoxLift-v0 (half of it
# evaluation: 5 episodes x 400 steps x 5 points); PI²/REPS 5 s, 2.5 s, 11 s; tabular Q 7 s on
# SitUp-v0, and on Walk-v0 190-200 CPU s, measured on its first cells (4000 decisions in ~1530
# episodes, none converged; the estimate before the run, 57 s, was 3.5 times too low); bc 5-40 s.
# What the headline tier leaves to the cluster tier, for its cost: SAC,
# TD3, A2C and sac-demo (SB3's SAC trains at ~50 steps/s on one core: a budget where it learns
# costs ~10 min a cell), DQN, PPO on Walk-v0, the potential form of tabular Q on Walk-v0 and its
# phase likelihood (not in the walk paper; 20 runs of it in results/walk_learning), the potential
# form of PI²/REPS on AppleReach-v0, PPO with Euclidean and time warping on AppleReach-v0, PPO on
# BoxLift-v0 (its unshaped tuned baseline reaches 0.11 at 8000 steps: results/calibration; PI²
# started from the demonstrations is this tier's learner of the box, with PTS-LCS and the phase
# likelihood), and REPS on BoxLift-v0 (its start is PI²'s).
#
# python -m baselines.bench.cost leaderboard --from results/leaderboard results/calibration
# results/quick results/demo_learners --rate pi2=100 prices the grid from the measured cells
# (Walk-v0's tabular Q from its first 8, BoxLift-v0's PI² at 100 steps a CPU second) at 7.6 CPU h,
# plus bc on Walk-v0 (~0.05): cpu_hours 7.7, about 3.9 hours on 2 cores, half again the
# issue's 2.5 (the 9.3 stated before, with PPO on the box and Walk-v0's phase likelihood, failed
# this tier's test, <= 8). Walk-v0's tabular Q is a third of it, the box lift's cells a fifth.
# Its raw cells are committed as it goes, so that it spans sessions.
experiment: leaderboard
description: >-
  Headline tier: every id x shapings x the learners that learn at these budgets (tuned PPO on
  the calibrated slope, tabular Q, demo-started PI² and REPS, BC) x 10 seeds, graded score
output: results/leaderboard
tasks:                       # cheapest first, so that a stopped run has whole tasks done
  - id: lfd_gym/SitUp-v0
  - id: lfd_gym/SitUpJoint-v0
  - id: lfd_gym/WalkJoint-v0
  - id: lfd_gym/AppleReach-v0
  - id: lfd_gym/Walk-v0
  - id: lfd_gym/BoxLift-v0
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
  - name: qlearning          # the paper's protocol: both forms of the sub-goal reward
    steps: {lfd_gym/SitUp-v0: 80}
    kwargs: {n_consecutive: 3}
  - name: qlearning          # listed unshaped so that the report says why it does not apply
    shapings: [none]
    steps: {lfd_gym/SitUpJoint-v0: 80, lfd_gym/WalkJoint-v0: 80, lfd_gym/AppleReach-v0: 80,
            lfd_gym/BoxLift-v0: 80}
    kwargs: {n_consecutive: 3}
  - name: qlearning          # Walk-v0: the paper's form only (~195 CPU s a cell), the walk
    steps: {lfd_gym/Walk-v0: 4000}  # paper's shapings (phase-likelihood: results/walk_learning)
    modes: [paper]
    shapings: [none, pts-lcs, euclidean, time-warping]
    kwargs: {n_consecutive: 3}
  - name: ppo                # the potential form only (policy-invariant: where deep RL starts)
    modes: [potential]
    steps: {lfd_gym/SitUp-v0: 200, lfd_gym/SitUpJoint-v0: 2500, lfd_gym/WalkJoint-v0: 8000}
  - name: ppo                # the apple: PTS-LCS and the phase likelihood beside none
    modes: [potential]
    shapings: [none, pts-lcs, phase-likelihood]
    steps: {lfd_gym/AppleReach-v0: 10000}
  - name: pi2                # started from θ = 0: every shaping, both forms (from the demo
    kwargs: {init: zero}     # the sit-up is at the ceiling: IQM 1.0, AUC 0.98)
    steps: {lfd_gym/SitUpJoint-v0: 2400, lfd_gym/WalkJoint-v0: 2400}
  - name: pi2                # started from the demonstration (the papers' start), unshaped
    shapings: [none]
    kwargs: {init: demo}
    steps: {lfd_gym/SitUpJoint-v0: 2400, lfd_gym/WalkJoint-v0: 2400}
  - name: pi2                # listed unshaped so that the report says why not (Discrete actions)
    shapings: [none]
    steps: {lfd_gym/SitUp-v0: 40, lfd_gym/Walk-v0: 40}
  - name: pi2                # the apple: unshaped, from the demonstration and from θ = 0 (a
    shapings: [none]         # pilot of 3 seeds: both end below the random policy at 4000
    kwargs: {init: demo}     # steps, with PTS-LCS too; the shapings wait for the cluster tier)
    steps: {lfd_gym/AppleReach-v0: 4000}
  - name: pi2
    shapings: [none]
    kwargs: {init: zero}
    steps: {lfd_gym/AppleReach-v0: 4000}
  - name: reps               # as PI²: θ = 0 with every shaping, the demonstration unshaped
    kwargs: {init: zero}
    steps: {lfd_gym/SitUpJoint-v0: 2400, lfd_gym/WalkJoint-v0: 2400}
  - name: reps
    shapings: [none]
    kwargs: {init: demo}
    steps: {lfd_gym/SitUpJoint-v0: 2400, lfd_gym/WalkJoint-v0: 2400}
  - name: reps
    shapings: [none]
    kwargs: {init: demo}
    steps: {lfd_gym/AppleReach-v0: 4000}
  - name: reps
    shapings: [none]
    kwargs: {init: zero}
    steps: {lfd_gym/AppleReach-v0: 4000}
  - name: pi2                # BoxLift-v0: 2 iterations of K = 10 x 400 steps; the paper's
    modes: [paper]           # form of PTS-LCS and of the box paper's phase likelihood
    shapings: [none, pts-lcs, phase-likelihood]
    steps: {lfd_gym/BoxLift-v0: 8000}
  - name: bc                 # gradient steps, no environment step
    shapings: [none]
    steps: 1000
seeds: 10
evaluation: {episodes: 5, points: 4}
reference: {n_demos: 10, demo_seed: 0}
cpu_hours: 7.7
