# The README's main job: UR5 velocity control, n=1, terminal reward (Table 2's best cell), a few minutes of SAC
name: demo
env:
  robot: ur5
  control_mode: velocity
  interval: 1
  terminal_reward: true
  payload_kg: 0.5
train:
  total_steps: 20000
  eval_every: 1000
  checkpoint_every: 5000
