# The README's main job: UR5 velocity control, n=1, terminal reward (Table 2's best cell), a few minutes of SAC
# (the fast backend: SB3's SAC step for step, ~2.5x the updates per second; docs/training-backends.md)
name: demo
env:
  robot: ur5
  control_mode: velocity
  interval: 1
  terminal_reward: true
  payload_kg: 0.5
train:
  backend: fast
  total_steps: 30000
  eval_every: 1000
  checkpoint_every: 5000
