"""Training: PPO loss functions, advantage baselines, the training loop with checkpoints and resume."""
