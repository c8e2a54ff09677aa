# UR5, velocity control, one general tracker for any path: ur5_any_path_log (the same distribution, observation,
# network and training) with the reward log_linear_distance, -20 d - ln(1 + d / 1 mm) (session 15). The log reward
# alone sharpened the typical path (held-out median 2.07 mm) but lost the paths outside the training distribution
# (the paper's RRT path: 0.37 m), where its slope has flattened; the linear term keeps paying for coming back.
# python benchmarks/train_any_path.py --config ur5_any_path_loglin --minutes 60 --num-envs 8 --curriculum-steps 100000 --out RUN
name: ur5_any_path_loglin
env:
  robot: ur5
  control_mode: velocity
  controller: mujoco
  observation_terms: [joint_pos, joint_vel, joint_vel_ref, target_delta, path_velocity, prev_action]
  reward: log_linear_distance   # -20 d - ln(1 + d / 1 mm): the log term pays for millimetres, the linear one for coming back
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
