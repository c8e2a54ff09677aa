# iiwa 7, velocity control, one general tracker for any path: iiwa7_any_path's network, observation and training with
# the UR5 sin/cos tracker's two changes (session 15): the joint angles observed as [sin q, cos q] (joint_pos_sincos)
# and the log-distance reward. Train with benchmarks/train_any_path.py (wall-clock budget), e.g. the UR5's 60-minute
# recipe (2 updates per 8-env step, UTD 0.25; docs/any-path.md, "Session 19"):
#   python benchmarks/train_any_path.py --config iiwa7_any_path_sincos --minutes 60 --num-envs 8 --gradient-steps 2 \
#       --curriculum-steps 100000 --distribution any_path_v6 --validation-paths 24 --out RUN
name: iiwa7_any_path_sincos
env:
  robot: iiwa7
  control_mode: velocity
  controller: mujoco
  observation_terms: [joint_pos_sincos, joint_vel, joint_vel_ref, target_delta, path_velocity, prev_action]  # sin, cos of q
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
