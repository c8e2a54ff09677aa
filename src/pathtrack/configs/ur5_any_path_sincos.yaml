# UR5, velocity control, one general tracker for any path: ur5_any_path_log (the same reward, distribution, network and
# training) observing the joint angles as [sin q, cos q] (joint_pos_sincos) instead of q (session 15). At equal steps
# both seeds are more precise on validation than the log reward's (2.2 / 2.7 against 2.8 / 4.9 mm at 160k steps), and
# on the paper's RRT path seed 0 is at 48 mm where ur5_any_path_log is at 369. On the held-out suite seed 0 is no better
# than ur5_any_path_log (median 2.12, p95 7.33, max 24.2 mm on one RRT path), so it is not shipped: docs/any-path.md,
# "Session 15".
# python benchmarks/train_any_path.py --config ur5_any_path_sincos --minutes 60 --num-envs 8 --curriculum-steps 100000 --out RUN
name: ur5_any_path_sincos
env:
  robot: ur5
  control_mode: velocity
  controller: mujoco
  observation_terms: [joint_pos_sincos, joint_vel, joint_vel_ref, target_delta, path_velocity, prev_action]  # sin, cos of q: angles 2 pi apart alike
  reward: log_distance      # -ln(1 + d / reward_log_epsilon), epsilon 1 mm: pays for the last millimetres
  terminal_reward: false
  terminate_at_goal: false
  reset_noise: 0.2
  payload_kg: 0.5
  path:
    kind: sampler
    sampler: any_path_v1
sac:
  critic_layer_norm: true
  hidden_sizes: [256, 256]
  batch_size: 256
  gamma: 0.95
  learning_starts: 2000
train:
  backend: fast
  total_steps: 600000
  eval_every: 10000
  checkpoint_every: 50000
