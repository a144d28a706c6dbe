"""Physical verdicts: task facts from the simulated state (facts), a plan's rollout (rollout), the
``v2a compare`` sweep (compare) and videos of rollouts (video)."""
