"""The fast SAC backend computes SB3's SAC: same targets, losses, gradients, Adam and polyak steps.

The check runs Stable-Baselines3's own ``SAC.train`` on a tiny network whose weights are copied from
a :class:`FastSAC`, feeding both the same minibatch and the same Gaussian noise, and compares every
parameter after each gradient step (an error in any gradient flips Adam's first step by ~2 * lr).
"""

import gymnasium as gym
import numpy as np
import pytest
import torch

from pathtrack.training.fast_sac import FastSAC
from pathtrack.training.numpy_policy import NumpyActor, actor_from_model

OBS, ACT, HIDDEN, BATCH = 3, 2, (8, 8), 5


class _Box(gym.Env):
    observation_space = gym.spaces.Box(-np.inf, np.inf, (OBS,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (ACT,), np.float32)

    def reset(self, *, seed=None, options=None):
        return np.zeros(OBS, np.float32), {}

    def step(self, action):
        return np.zeros(OBS, np.float32), 0.0, False, False, {}


def _linear_pairs(flat_params, stacked_index=None):
    pairs = []
    for w, b in zip(flat_params.W, flat_params.b):
        if stacked_index is not None:
            w, b = w[stacked_index], b[stacked_index, 0]
        pairs.append((w, b))
    return pairs


def _norm_pairs(flat_params, stacked_index):
    return [(g[stacked_index, 0], b[stacked_index, 0]) for g, b in zip(flat_params.g, flat_params.beta)]


def _copy_into_sb3(fast: FastSAC, sac) -> None:
    import torch.nn as nn

    with torch.no_grad():
        actor_lin = [m for m in sac.actor.latent_pi if isinstance(m, nn.Linear)]
        pairs = _linear_pairs(fast.actor)
        for m, (w, b) in zip(actor_lin, pairs[:-1]):
            m.weight.copy_(w.T)
            m.bias.copy_(b)
        w, b = pairs[-1]
        sac.actor.mu.weight.copy_(w[:, :ACT].T)
        sac.actor.mu.bias.copy_(b[:ACT])
        sac.actor.log_std.weight.copy_(w[:, ACT:].T)
        sac.actor.log_std.bias.copy_(b[ACT:])
        for net, source in ((sac.critic, fast.critic), (sac.critic_target, fast._target)):
            for i, qf in enumerate(net.q_networks):
                for m, (w, b) in zip([m for m in qf if isinstance(m, nn.Linear)], _linear_pairs(source, i)):
                    m.weight.copy_(w.T)
                    m.bias.copy_(b)
                norms = [m for m in qf if isinstance(m, nn.LayerNorm)]
                assert len(norms) == len(source.g)
                for m, (g, b) in zip(norms, _norm_pairs(source, i)):
                    m.weight.copy_(g)
                    m.bias.copy_(b)


def _assert_same_weights(fast: FastSAC, sac, atol=2e-6) -> None:
    import torch.nn as nn

    actor_lin = [m for m in sac.actor.latent_pi if isinstance(m, nn.Linear)]
    pairs = _linear_pairs(fast.actor)
    for m, (w, b) in zip(actor_lin, pairs[:-1]):
        torch.testing.assert_close(m.weight.T, w, atol=atol, rtol=1e-5)
        torch.testing.assert_close(m.bias, b, atol=atol, rtol=1e-5)
    w, b = pairs[-1]
    torch.testing.assert_close(sac.actor.mu.weight.T, w[:, :ACT], atol=atol, rtol=1e-5)
    torch.testing.assert_close(sac.actor.log_std.bias, b[ACT:], atol=atol, rtol=1e-5)
    for net, source in ((sac.critic, fast.critic), (sac.critic_target, fast._target)):
        for i, qf in enumerate(net.q_networks):
            for m, (w, b) in zip([m for m in qf if isinstance(m, nn.Linear)], _linear_pairs(source, i)):
                torch.testing.assert_close(m.weight.T, w, atol=atol, rtol=1e-5)
                torch.testing.assert_close(m.bias, b, atol=atol, rtol=1e-5)
            for m, (g, b) in zip([m for m in qf if isinstance(m, nn.LayerNorm)], _norm_pairs(source, i)):
                torch.testing.assert_close(m.weight, g, atol=atol, rtol=1e-5)
                torch.testing.assert_close(m.bias, b, atol=atol, rtol=1e-5)


@pytest.mark.parametrize(("ent_coef", "layer_norm"), [(0.2, False), ("auto", False), (0.2, True)])
def test_fast_sac_steps_match_sb3_sac_train(ent_coef, layer_norm, monkeypatch):
    from stable_baselines3 import SAC
    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.type_aliases import ReplayBufferSamples

    from pathtrack.training.critics import LayerNormSACPolicy

    fast = FastSAC(
        OBS, ACT, -np.ones(ACT), np.ones(ACT), hidden_sizes=HIDDEN, batch_size=BATCH, buffer_size=100,
        learning_rate=1e-3, gamma=0.9, tau=0.1, ent_coef=ent_coef, critic_layer_norm=layer_norm, seed=3,
    )  # fmt: skip
    if layer_norm:  # gains and shifts away from 1 and 0, so that a wrong gradient for them shows
        with torch.no_grad():
            for g, b in zip(fast.critic.g, fast.critic.beta):
                g.uniform_(0.5, 1.5, generator=fast.gen)
                b.uniform_(-0.3, 0.3, generator=fast.gen)
            fast.critic_target.copy_(fast.critic.data)
    rng = np.random.default_rng(0)
    for i in range(12):
        fast.replay_buffer.add(rng.normal(size=OBS), rng.uniform(-1, 1, ACT), rng.normal(), rng.normal(size=OBS), i % 4 == 0)

    sac = SAC(
        LayerNormSACPolicy if layer_norm else "MlpPolicy", _Box(), learning_rate=1e-3, batch_size=BATCH, gamma=0.9, tau=0.1, ent_coef=ent_coef,
        policy_kwargs={"net_arch": list(HIDDEN), "activation_fn": torch.nn.ReLU}, device="cpu", seed=0,
    )  # fmt: skip
    sac.set_logger(configure(None, []))
    _copy_into_sb3(fast, sac)

    for _ in range(3):
        # What FastSAC.update will draw: batch indices, then noise for obs, then for next_obs.
        gen = torch.Generator()
        gen.set_state(fast.gen.get_state())
        idx = torch.randint(0, fast.replay_buffer.size(), (BATCH,), generator=gen)
        noise = [torch.randn(BATCH, ACT, generator=gen), torch.randn(BATCH, ACT, generator=gen)]
        buf = fast.replay_buffer
        samples = ReplayBufferSamples(
            torch.from_numpy(buf.observations[idx]),
            torch.from_numpy(buf.actions[idx]),
            torch.from_numpy(buf.next_observations[idx]),
            torch.from_numpy(buf.dones[idx]).reshape(-1, 1),
            torch.from_numpy(buf.rewards[idx]).reshape(-1, 1),
        )
        monkeypatch.setattr(sac.replay_buffer, "sample", lambda *a, **k: samples)
        queue = list(noise)

        def action_log_prob(obs, actor=sac.actor):
            mean, log_std, kwargs = actor.get_action_dist_params(obs)
            dist = actor.action_dist.proba_distribution(mean, log_std)
            gaussian = mean + log_std.exp() * queue.pop(0)  # rsample with our noise
            action = torch.tanh(gaussian)
            return action, dist.log_prob(action, gaussian)

        monkeypatch.setattr(sac.actor, "action_log_prob", action_log_prob)
        sac.train(gradient_steps=1, batch_size=BATCH)
        fast.update()
        assert not queue
        _assert_same_weights(fast, sac)
        if ent_coef == "auto":
            assert float(fast.log_alpha) == pytest.approx(float(sac.log_ent_coef.detach()), abs=1e-6)


def test_target_and_losses_on_a_hand_checkable_case():
    """One transition, zero weights except the last biases: every quantity can be written down."""
    fast = FastSAC(1, 1, [-1.0], [1.0], hidden_sizes=(2,), batch_size=1, buffer_size=10, gamma=0.5, ent_coef=0.1)
    with torch.no_grad():
        fast.actor.data.zero_()
        fast.actor.b[-1].copy_(torch.tensor([0.0, np.log(0.5)]))  # mean 0, std 0.5
        fast.critic.data.zero_()
        fast.critic.b[-1].copy_(torch.tensor([1.0, 2.0]).view(2, 1, 1))  # Q1 = 1, Q2 = 2 everywhere
        fast.critic_target.copy_(fast.critic.data)
    fast.replay_buffer.add([0.3], [0.5], 1.0, [0.7], False)
    gen = torch.Generator()
    gen.set_state(fast.gen.get_state())
    torch.randint(0, 1, (1,), generator=gen)
    eps_pi, eps_next = float(torch.randn(1, 1, generator=gen)), float(torch.randn(1, 1, generator=gen))
    fast.update()
    a_next = np.tanh(0.5 * eps_next)
    logp_next = -0.5 * eps_next**2 - np.log(0.5) - 0.5 * np.log(2 * np.pi) - np.log(1 - a_next**2 + 1e-6)
    y = 1.0 + 0.5 * (min(1.0, 2.0) - 0.1 * logp_next)
    losses = fast.losses()
    assert losses["critic_loss"] == pytest.approx(0.5 * ((1.0 - y) ** 2 + (2.0 - y) ** 2), rel=1e-5)
    a_pi = np.tanh(0.5 * eps_pi)
    logp_pi = -0.5 * eps_pi**2 - np.log(0.5) - 0.5 * np.log(2 * np.pi) - np.log(1 - a_pi**2 + 1e-6)
    # The actor loss uses the critics after their Adam step: the last biases moved by -lr * sign(grad).
    q1_after = 1.0 - 1e-3 * np.sign(1.0 - y)
    q2_after = 2.0 - 1e-3 * np.sign(2.0 - y)
    assert losses["actor_loss"] == pytest.approx(0.1 * logp_pi - min(q1_after, q2_after), rel=1e-5)


def test_numpy_actor_matches_both_backends(tmp_path):
    from stable_baselines3 import SAC

    obs = np.random.default_rng(1).normal(size=(7, OBS)).astype(np.float32)
    fast = FastSAC(OBS, ACT, [-2.0, 0.0], [2.0, 1.0], hidden_sizes=HIDDEN, buffer_size=100)
    fast.save(tmp_path / "fast.zip")
    np.testing.assert_allclose(NumpyActor.load(tmp_path / "fast.zip")(obs), fast.predict(obs)[0], atol=1e-6)

    sac = SAC("MlpPolicy", _Box(), policy_kwargs={"net_arch": list(HIDDEN), "activation_fn": torch.nn.ReLU}, device="cpu")
    actor = actor_from_model(sac)
    actor.save(tmp_path / "sb3_actor.npz")
    loaded = NumpyActor.load(tmp_path / "sb3_actor.npz")
    np.testing.assert_allclose(loaded(obs), sac.predict(obs, deterministic=True)[0], atol=1e-6)
