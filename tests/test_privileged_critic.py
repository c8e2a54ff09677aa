"""The asymmetric critic (``sac.privileged_critic``): the critics read the episode's dynamics draw, the actor does not."""

import numpy as np
import pytest
import torch

from pathtrack.config import ConfigError, load_run_config
from pathtrack.envs import make_env
from pathtrack.envs.perturbation import Perturbation
from pathtrack.envs.randomization import PRIVILEGED_SCALES, privileged_features
from pathtrack.training.backends import check_backend
from pathtrack.training.fast_sac import FastSAC

MIXTURE = "ur5_velocity_residual_mixture"


def _mixture_env():
    return make_env(load_run_config(MIXTURE).env)


def test_the_draw_is_a_fixed_length_vector_zero_on_the_nominal_arm_and_constant_through_the_episode():
    env = _mixture_env()
    wrapper = env.get_wrapper_attr("privileged_dim")
    seen_nominal = seen_weak = seen_delay = False
    for seed in range(40):
        obs, info = env.reset(seed=seed)
        features, draw = info["privileged"], info["dynamics"]
        assert features.shape == (wrapper,) and features.dtype == np.float32
        if "payload_kg" not in draw:  # a nominal episode (nominal_probability 0.5)
            np.testing.assert_array_equal(features, 0.0)
            seen_nominal = True
        else:
            assert np.any(features != 0.0)
        if "torque_limit_scale" in draw:
            lost = 1.0 - np.asarray(draw["torque_limit_scale"])
            assert np.count_nonzero(lost) == 1
            assert np.isclose(features, lost[np.nonzero(lost)][0], rtol=0, atol=1e-6).any()
            seen_weak = True
        if draw.get("delay_steps"):
            assert float(draw["delay_steps"]) in features
            seen_delay = True
        _, _, _, _, step_info = env.step(np.zeros(env.action_space.shape, np.float32))
        np.testing.assert_array_equal(step_info["privileged"], features)
    assert seen_nominal and seen_weak and seen_delay


def test_each_part_of_a_draw_lands_in_its_place_with_its_scale():
    env = _mixture_env()
    base = env.unwrapped
    links, dof, obs_dim = 7, base.robot.dof, env.observation_space.shape[0]
    calibration = {"forearm": (np.array([0.01, 0.0, -0.005]), np.deg2rad([0.0, 1.0, 0.0]))}
    weak = np.ones(dof)
    weak[3] = 0.25
    p = Perturbation(payload_kg=3.0, delay_steps=2, calibration=calibration, torque_limit_scale=weak, gain_scale=np.full(dof, 0.7))
    f = privileged_features(p, base, links, obs_dim, nominal_payload_kg=0.5)
    at = 1 + 2 * links + 2 * dof  # after payload, link masses, inertias, damping, friction
    assert f[0] == pytest.approx(2.5 / base.robot.max_payload_kg)
    np.testing.assert_allclose(f[at : at + dof], -0.3 / PRIVILEGED_SCALES["pid_gains"], rtol=1e-6)
    np.testing.assert_allclose(f[at + dof : at + 2 * dof], [0, 0, 0, 0.75, 0, 0])
    assert f[at + 2 * dof] == 2.0
    np.testing.assert_allclose(f[at + 2 * dof + 1 : at + 2 * dof + 7], [1.0, 0.0, -0.5, 0.0, 1.0, 0.0], atol=1e-6)
    np.testing.assert_array_equal(privileged_features(Perturbation(), base, links, obs_dim, 0.5), 0.0)


def _mlp(x, weights, biases):
    for i, (w, b) in enumerate(zip(weights, biases)):
        x = torch.baddbmm(b, x, w) if w.dim() == 3 else x @ w + b
        if i < len(weights) - 1:
            x = torch.relu(x)
    return x


def test_gradients_with_a_privileged_critic_are_autograds_and_the_actor_ignores_the_draw():
    obs_dim, priv_dim, act_dim, batch = 3, 2, 2, 6
    fast = FastSAC(
        obs_dim, act_dim, -np.ones(act_dim), np.ones(act_dim), hidden_sizes=(8, 8), batch_size=batch, buffer_size=50,
        gamma=0.9, tau=0.1, ent_coef=0.2, privileged_dim=priv_dim, seed=5,
    )  # fmt: skip
    assert fast.critic.W[0].shape == (2, obs_dim + priv_dim + act_dim, 8) and fast.actor.W[0].shape == (obs_dim, 8)
    rng = np.random.default_rng(1)
    for i in range(12):
        fast.replay_buffer.add(
            rng.normal(size=obs_dim), rng.uniform(-1, 1, act_dim), rng.normal(), rng.normal(size=obs_dim), i % 5 == 0,
            privileged=rng.normal(size=priv_dim) * 3,
        )  # fmt: skip
    gen = torch.Generator()
    gen.set_state(fast.gen.get_state())
    idx = torch.randint(0, fast.replay_buffer.size(), (batch,), generator=gen)
    eps_pi, eps_next = torch.randn(batch, act_dim, generator=gen), torch.randn(batch, act_dim, generator=gen)
    buf = fast.replay_buffer
    obs, act, rew, next_obs, done, priv = (torch.from_numpy(getattr(buf, k)[idx]) for k in
                                           ("observations", "actions", "rewards", "next_observations", "dones", "privileged"))  # fmt: skip

    def params(flat):
        return [w.detach().clone().requires_grad_() for w in flat.W], [b.detach().clone().requires_grad_() for b in flat.b]

    def policy(aw, ab, o, eps):
        out = _mlp(o, aw, ab)
        mean, log_std = out[:, :act_dim], out[:, act_dim:].clamp(-20, 2)
        a = torch.tanh(mean + log_std.exp() * eps)
        logp = (-0.5 * eps**2 - log_std - 0.5 * np.log(2 * np.pi)).sum(1) - torch.log(1 - a**2 + 1e-6).sum(1)
        return a, logp

    aw, ab = params(fast.actor)
    cw, cb = params(fast.critic)
    tw, tb = [w.detach().clone() for w in fast._target.W], [b.detach().clone() for b in fast._target.b]
    with torch.no_grad():
        next_a, next_logp = policy(aw, ab, next_obs, eps_next)
        next_q = _mlp(torch.cat([next_obs, priv, next_a], 1).expand(2, batch, -1), tw, tb).squeeze(-1)
        y = rew + 0.9 * (1 - done) * (next_q.min(0).values - 0.2 * next_logp)
    q = _mlp(torch.cat([obs, priv, act], 1).expand(2, batch, -1), cw, cb).squeeze(-1)
    (0.5 * ((q - y) ** 2).mean(1).sum()).backward()
    critic_grad = torch.cat([t.grad.reshape(-1) for t in [*cw, *cb]])

    fast.update()
    fast_critic_grad = torch.cat([g.reshape(-1) for g in [*fast.critic.gW, *fast.critic.gb]])
    torch.testing.assert_close(fast_critic_grad, critic_grad, rtol=1e-5, atol=1e-6)

    # The actor's loss uses the critics after their step (as SB3): rebuild it from fast's updated weights.
    cw2 = [w.detach().clone() for w in fast.critic.W]
    cb2 = [b.detach().clone() for b in fast.critic.b]
    a_pi, logp = policy(aw, ab, obs, eps_pi)
    q_pi = _mlp(torch.cat([obs, priv, a_pi], 1).expand(2, batch, -1), cw2, cb2).squeeze(-1)
    (0.2 * logp - q_pi.min(0).values).mean().backward()
    actor_grad = torch.cat([t.grad.reshape(-1) for t in [*aw, *ab]])
    fast_actor_grad = torch.cat([g.reshape(-1) for g in [*fast.actor.gW, *fast.actor.gb]])
    torch.testing.assert_close(fast_actor_grad, actor_grad, rtol=1e-5, atol=1e-6)


def _tiny_fast(config, env):
    config = config.model_copy(update={"sac": config.sac.model_copy(update={"learning_starts": 20, "buffer_size": 1000, "hidden_sizes": (16, 16)})})
    return FastSAC.from_config(config.sac, env, seed=3)


def test_training_stores_each_episodes_draw_and_resumes_bit_identically(tmp_path):
    config = load_run_config(MIXTURE, ["sac.privileged_critic=true"])
    env = _mixture_env()
    model = _tiny_fast(config, env)
    assert model.privileged_dim == env.get_wrapper_attr("privileged_dim")
    model.learn(env, 150)
    stored = model.replay_buffer.privileged[:150]
    # Episodes are 99 steps or shorter: the draw is constant within one and is what the env reports for it.
    changes = np.flatnonzero(np.any(np.diff(stored, axis=0) != 0, axis=1))
    assert 1 <= len(changes) <= 3
    np.testing.assert_array_equal(stored[-1], env.get_wrapper_attr("_privileged"))
    assert np.any(stored != 0.0)

    straight = _tiny_fast(config, _mixture_env())
    straight.learn(_mixture_env(), 120)
    first = _tiny_fast(config, _mixture_env())
    first.learn(_mixture_env(), 70)  # stops mid-episode
    first.save(tmp_path / "model.zip")
    resumed = FastSAC.load(tmp_path / "model.zip")
    assert resumed.privileged_dim == first.privileged_dim
    resumed.replay_buffer = first.replay_buffer  # what the trainer restores from replay.npz
    resumed.learn(_mixture_env(), 120)
    torch.testing.assert_close(resumed.actor.data, straight.actor.data, rtol=0, atol=0)
    torch.testing.assert_close(resumed.critic.data, straight.critic.data, rtol=0, atol=0)
    # The policy reads the observation only: its exports have the paper's shape.
    assert resumed.numpy_actor.obs_dim == env.observation_space.shape[0]


def test_privileged_critic_without_randomisation_or_on_sb3_is_refused_by_name():
    with pytest.raises(ConfigError, match="privileged_critic needs env.randomization.enabled"):
        check_backend(load_run_config("ur5_velocity", ["sac.privileged_critic=true", "train.backend=fast"]))
    with pytest.raises(ConfigError, match="train.backend 'fast' only"):
        check_backend(load_run_config(MIXTURE, ["sac.privileged_critic=true", "train.backend=sb3"]))
    check_backend(load_run_config(MIXTURE, ["sac.privileged_critic=true"]))  # the combination that works


def test_vector_training_stores_each_environments_own_draw():
    from pathtrack.envs.vector_env import make_vector_env

    config = load_run_config(MIXTURE, ["sac.privileged_critic=true", "env.randomization.nominal_probability=0.0"])
    venv = make_vector_env(config.env, 2)  # randomised arms: the single envs stepped in turn
    model = _tiny_fast(config, venv)
    model.learn(venv, 240)
    stored = model.replay_buffer.privileged[:240]
    for i, env in enumerate(venv.envs):
        rows = stored[i::2]  # a vector step stores its transitions in environment order
        assert np.all(np.any(rows != 0.0, axis=1))  # no nominal episodes here: every draw is non-zero
        changes = np.flatnonzero(np.any(np.diff(rows, axis=0) != 0, axis=1))
        assert 1 <= len(changes) <= 2 and np.all(np.diff(changes) >= 50)  # only between episodes of <= 99 steps
        np.testing.assert_array_equal(rows[-1], env.get_wrapper_attr("_privileged"))
    assert not np.array_equal(stored[0], stored[1])  # the two envs drew different arms
