# UR5, velocity control, one general tracker for any path: ur5_any_path_log (the same reward, distribution, network and
# training) observing the joint angles as [sin q, cos q] (joint_pos_sincos) instead of q (session 15). At equal steps
# both seeds are more precise on validation than the log reward's (2.2 / 2.7 against 2.8 / 4.9 mm at 160k steps).
# The shipped tracker of this name (the UR5 default of pathtrack track since session 16) is this config trained for
# 60 min, then continued for 60 min on any_path_v6 (RRT paths weighted up, obstacles the links would touch left out):
#   python benchmarks/train_any_path.py --config ur5_any_path_sincos --minutes 60 --num-envs 8 --curriculum-steps 100000 --out RUN
#   python benchmarks/train_any_path.py --config ur5_any_path_sincos --minutes 60 --num-envs 8 --distribution any_path_v6 \
#       --init-from RUN --validation-paths 24 --out RUN2
# Held-out v1: median 1.24, p95 4.64, max 13.6 mm; the paper's path 24 mm (docs/any-path.md, "Session 16").
# The shipped ur5_any_path_sincos_utd05 (the UR5 default since session 18) is this config with 4 updates per 8-env step
# (UTD 0.5), 60 min on any_path_v6, then continued 60 min on it:
#   python benchmarks/train_any_path.py --config ur5_any_path_sincos --minutes 60 --num-envs 8 --gradient-steps 4 \
#       --curriculum-steps 100000 --distribution any_path_v6 --validation-paths 24 --out RUN
#   python benchmarks/train_any_path.py --config ur5_any_path_sincos --minutes 60 --num-envs 8 --gradient-steps 4 \
#       --distribution any_path_v6 --init-from RUN --validation-paths 24 --out RUN2
# Held-out v1 1.09 / 5.67 / 17.4, v2 1.09 / 3.98 / 6.53, v3 1.63 / 3.67 / 8.21 mm; the paper's path 62.5 mm ("Session 18").
# The shipped ur5_any_path_sincos_utd025 is one 60-minute leg at 2 updates per 8-env step (UTD 0.25):
#   python benchmarks/train_any_path.py --config ur5_any_path_sincos --minutes 60 --num-envs 8 --gradient-steps 2 \
#       --curriculum-steps 100000 --distribution any_path_v6 --validation-paths 24 --out RUN
# Held-out v1 1.37 / 4.22 / 9.40, v2 1.37 / 3.42 / 5.35, v3 1.55 / 3.04 / 4.46 mm (every accuracy target); paper's path 199 mm.
# The shipped ur5_any_path_sincos_long is that 60-minute run continued 60 min on any_path_v7 (v6 + long fast RRT paths):
#   python benchmarks/train_any_path.py --config ur5_any_path_sincos --minutes 60 --num-envs 8 --gradient-steps 2 \
#       --distribution any_path_v7 --init-from RUN --validation-paths 24 --out RUN2
# Held-out v1 0.91 / 3.58 / 17.7, v2 0.94 / 3.22 / 4.07, v3 1.14 / 2.98 / 3.58 mm; paper's path 20.3 mm ("Session 19").
# The shipped ur5_any_path_sincos_near_axis (the UR5 default since session 20) is that run continued 60 min on any_path_v8
# (v7 + paths that swing past the base axis, where the base turns fastest):
#   python benchmarks/train_any_path.py --config ur5_any_path_sincos --minutes 60 --num-envs 8 --gradient-steps 2 \
#       --distribution any_path_v8 --init-from RUN2 --validation-paths 24 --out RUN3
# Held-out v1 0.94 / 3.38 / 10.3, v2 0.95 / 2.81 / 4.91, v3 1.14 / 2.66 / 3.94 mm; paper's path 9.5 mm ("Session 20").
# The shipped ur5_any_path_sincos_touch_60min (session 22) is one 60-minute leg from scratch on any_path_v9 (v8 + RRT
# scenes where a link touches an obstacle lightly):
#   python benchmarks/train_any_path.py --config ur5_any_path_sincos --minutes 60 --num-envs 8 --gradient-steps 2 \
#       --curriculum-steps 100000 --distribution any_path_v9 --validation-paths 24 --out RUN
# Held-out v1 1.31 / 3.97 / 7.27, v2 1.35 / 3.75 / 4.07, v3 1.29 / 4.17 / 5.49 mm (every target); paper's path 8.8 mm.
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
