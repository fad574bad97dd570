"""Learners: tabular Q, DMP + PI², REPS, SB3 agents and the benchmark runner."""
