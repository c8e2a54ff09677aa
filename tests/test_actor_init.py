"""Starting SAC from a given actor: sac.actor_init, actor_init_log_std, critic_warmup_steps, warmup_actions."""

import gymnasium as gym
import numpy as np
import pytest

from pathtrack.config import ConfigError, load_run_config
from pathtrack.envs import make_env
from pathtrack.training.backends import build_algorithm
from pathtrack.training.fast_sac import FastSAC
from pathtrack.training.numpy_policy import NumpyActor

OBS, ACT, HIDDEN = 3, 2, (8, 8)


class _RandomObs(gym.Env):
    """Observations that vary (so actions do), reward = -|a|: any update moves the networks."""

    observation_space = gym.spaces.Box(-np.inf, np.inf, (OBS,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (ACT,), np.float32)

    def reset(self, *, seed=None, options=None):
        self._rng = np.random.default_rng(seed)
        self._t = 0
        return self._rng.standard_normal(OBS).astype(np.float32), {}

    def step(self, action):
        self._t += 1
        return self._rng.standard_normal(OBS).astype(np.float32), -float(np.abs(action).sum()), False, self._t >= 20, {}


def _actor_file(tmp_path, sizes=(OBS, *HIDDEN, 2 * ACT), seed=3):
    rng = np.random.default_rng(seed)
    weights = [rng.standard_normal((i, o)).astype(np.float32) * 0.5 for i, o in zip(sizes[:-1], sizes[1:])]
    biases = [rng.standard_normal(o).astype(np.float32) * 0.1 for o in sizes[1:]]
    actor = NumpyActor(weights, biases, -np.ones(ACT, np.float32), np.ones(ACT, np.float32))
    return actor, actor.save(tmp_path / "actor.npz")


def _model(**kw):
    return FastSAC(OBS, ACT, -np.ones(ACT), np.ones(ACT), hidden_sizes=HIDDEN, batch_size=8, learning_starts=10, seed=0, **kw)


def test_initialised_actor_acts_as_the_file_and_its_log_std_can_be_replaced(tmp_path):
    source, path = _actor_file(tmp_path)
    obs = np.random.default_rng(0).standard_normal((5, OBS)).astype(np.float32)
    model = _model()
    assert not np.allclose(model.predict(obs)[0], source(obs), atol=1e-3)  # a random actor acts otherwise
    model.initialise_actor(path)
    np.testing.assert_allclose(model.predict(obs)[0], source(obs), atol=1e-6)
    model.initialise_actor(path, log_std=-2.0)
    np.testing.assert_allclose(model.predict(obs)[0], source(obs), atol=1e-6)  # the mean head is untouched
    out = obs @ model.actor.W[0].numpy() + model.actor.b[0].numpy()
    out = np.maximum(out, 0) @ model.actor.W[1].numpy() + model.actor.b[1].numpy()
    out = np.maximum(out, 0) @ model.actor.W[2].numpy() + model.actor.b[2].numpy()
    np.testing.assert_array_equal(out[:, ACT:], -2.0)
    assert model.hyper["actor_init"] == str(path) and model.hyper["actor_init_log_std"] == -2.0


def test_an_actor_of_another_shape_is_refused_with_both_shapes_named(tmp_path):
    _, path = _actor_file(tmp_path, sizes=(OBS, 16, 16, 2 * ACT))
    with pytest.raises(ValueError, match=r"\[3, 16, 16, 4\].*needs \[3, 8, 8, 4\]"):
        _model().initialise_actor(path)
    with pytest.raises(ValueError, match="cannot read an actor from"):
        _model().initialise_actor(tmp_path / "missing.npz")


def test_critic_warmup_holds_the_actor_and_then_releases_it(tmp_path):
    _, path = _actor_file(tmp_path)
    model = _model(critic_warmup_steps=30)
    model.initialise_actor(path)
    actor0, critic0 = model.actor.data.clone(), model.critic.data.clone()
    env = _RandomObs()
    model.learn(env, total_timesteps=40)  # 30 updates (after the 10 warm-up steps): all in the critic warm-up
    assert model.n_updates == 30
    assert np.array_equal(model.actor.data.numpy(), actor0.numpy())
    assert not np.allclose(model.critic.data.numpy(), critic0.numpy())
    model.learn(env, total_timesteps=45)
    assert not np.allclose(model.actor.data.numpy(), actor0.numpy())


def test_policy_warmup_actions_come_from_the_initial_actor(tmp_path):
    source, path = _actor_file(tmp_path)
    for warmup, same in (("policy", True), ("uniform", False)):
        model = _model(warmup_actions=warmup)
        model.initialise_actor(path, log_std=-20.0)  # noise e^-20: the stochastic action is the mean
        model.learn(_RandomObs(), total_timesteps=10)  # only warm-up steps, no update
        stored = model.replay_buffer.last(10)
        assert np.allclose(stored["actions"], source.squashed(stored["observations"]), atol=1e-5) == same


def test_a_saved_model_keeps_its_weights_and_provenance_without_the_file(tmp_path):
    source, path = _actor_file(tmp_path)
    model = _model(critic_warmup_steps=5, warmup_actions="policy", actor_anchor_weight=0.3)
    model.initialise_actor(path, log_std=-3.0)
    model.learn(_RandomObs(), total_timesteps=20)  # the actor moves, its anchor does not
    model.save(tmp_path / "model.zip")
    path.unlink()
    loaded = FastSAC.load(tmp_path / "model.zip")
    assert loaded.hyper == model.hyper
    np.testing.assert_array_equal(loaded.actor_anchor.data.numpy(), model.actor_anchor.data.numpy())
    assert not np.array_equal(loaded.actor_anchor.data.numpy(), loaded.actor.data.numpy())
    obs = np.ones((1, OBS), np.float32)
    np.testing.assert_array_equal(loaded.predict(obs)[0], model.predict(obs)[0])


def test_run_config_wires_actor_init_and_refuses_it_on_sb3(tmp_path):
    overrides = ["sac.hidden_sizes=[8,8]", "train.backend=fast"]
    config = load_run_config("ur5_velocity", overrides)
    env = make_env(config.env)
    obs_dim, act_dim = env.observation_space.shape[0], env.action_space.shape[0]
    rng = np.random.default_rng(1)
    sizes = (obs_dim, 8, 8, 2 * act_dim)
    actor = NumpyActor([rng.standard_normal((i, o)).astype(np.float32) for i, o in zip(sizes[:-1], sizes[1:])],
                       [np.zeros(o, np.float32) for o in sizes[1:]], env.action_space.low, env.action_space.high)
    path = actor.save(tmp_path / "ur5.npz")
    model = build_algorithm(load_run_config("ur5_velocity", [*overrides, f"sac.actor_init={path}"]), env)
    obs, _ = env.reset(seed=0)
    np.testing.assert_allclose(model.predict(obs)[0], actor(obs), atol=1e-6)
    with pytest.raises(ConfigError, match=r"sac\.actor_init.*train\.backend 'fast' only"):
        build_algorithm(load_run_config("ur5_velocity", ["sac.hidden_sizes=[8,8]", "train.backend=sb3", f"sac.actor_init={path}"]), env)
    with pytest.raises(ValueError, match="actor_init_log_std replaces"):
        load_run_config("ur5_velocity", ["sac.actor_init_log_std=-2"])


def test_a_run_keeps_its_own_copy_of_the_initial_actor_and_resumes_without_the_original(tmp_path):
    from pathtrack.training import train
    from pathtrack.training.run_dir import RunDirectory

    tiny = ["sac.hidden_sizes=[8,8]", "train.backend=fast", "train.total_steps=120", "train.eval_every=60",
            "train.checkpoint_every=60", "sac.learning_starts=20", "sac.buffer_size=5000", "sac.batch_size=16"]
    env = make_env(load_run_config("ur5_velocity", tiny).env)
    obs_dim, act_dim = env.observation_space.shape[0], env.action_space.shape[0]
    sizes = (obs_dim, 8, 8, 2 * act_dim)
    rng = np.random.default_rng(2)
    actor = NumpyActor([0.3 * rng.standard_normal((i, o)).astype(np.float32) for i, o in zip(sizes[:-1], sizes[1:])],
                       [np.zeros(o, np.float32) for o in sizes[1:]], env.action_space.low, env.action_space.high)
    source = actor.save(tmp_path / "clone.npz")
    config = load_run_config("ur5_velocity", [*tiny, f"sac.actor_init={source}", "sac.critic_warmup_steps=1000",
                                              "sac.warmup_actions=policy", "train.total_steps=60"])
    run_dir = tmp_path / "run"
    train(config, run_dir, show_progress=False)
    run = RunDirectory(run_dir)
    assert (run_dir / "actor_init.npz").is_file() and "actor_init: actor_init.npz" in run.config_file.read_text()
    source.unlink()
    resumed = run.load_config().model_copy(update={"train": config.train.model_copy(update={"total_steps": 120})})
    result = train(resumed, run_dir, resume=True, show_progress=False)
    assert result.steps == 120
    model = FastSAC.load(run_dir / "model.zip")
    # 100 updates so far, all inside the critic warm-up: the actor is still the initial one.
    obs, _ = env.reset(seed=0)
    np.testing.assert_allclose(model.predict(obs)[0], actor(obs), atol=1e-6)
    assert model.hyper["critic_warmup_steps"] == 1000


def test_the_anchor_term_adds_the_gradient_autograd_gives(tmp_path):
    import torch

    from pathtrack.training.fast_sac import HALF_LOG_2PI, SQUASH_EPS

    _, path = _actor_file(tmp_path)
    weight = 0.5
    model = _model(actor_anchor_weight=weight)
    model.initialise_actor(path)
    model.actor.data.add_(0.05 * torch.randn(model.actor.data.shape, generator=torch.Generator().manual_seed(1)))
    model.learn(_RandomObs(), total_timesteps=30)  # 20 updates: the critics are not at their initial draw
    actor_before, state = model.actor.data.clone(), model.gen.get_state()
    captured, step = {}, model.actor_opt.step
    model.actor_opt.step = lambda: (captured.setdefault("grad", model.actor.grad.clone()), step())
    model.update()

    gen = torch.Generator()
    gen.set_state(state)
    obs, *_ = model.replay_buffer.sample(model.hyper["batch_size"], gen)
    eps = torch.randn(obs.shape[0], ACT, generator=gen)

    def forward(ws, bs, x):
        for w, b in zip(ws[:-1], bs[:-1]):
            x = torch.relu(x @ w + b)
        return x @ ws[-1] + bs[-1]

    probe = _model(actor_anchor_weight=weight)  # the same layout, for views of the actor as it was before the step
    probe.actor.data.copy_(actor_before)
    ws = [w.clone().requires_grad_() for w in probe.actor.W]
    bs = [b.clone().requires_grad_() for b in probe.actor.b]
    out = forward(ws, bs, obs)
    mean, log_std = out[:, :ACT], out[:, ACT:].clamp(-20, 2)
    a = torch.tanh(mean + log_std.exp() * eps)
    logp = (-0.5 * eps**2 - log_std).sum(1) - ACT * HALF_LOG_2PI - torch.log(1 - a**2 + SQUASH_EPS).sum(1)
    x = torch.cat([obs, a], 1)
    q = torch.stack([forward([w[i] for w in model.critic.W], [b[i, 0] for b in model.critic.b], x) for i in range(2)]).squeeze(-1)
    min_q = q.min(0).values
    anchor = torch.tanh(forward(model.actor_anchor.W, model.actor_anchor.b, obs)[:, :ACT])
    c = weight * float(min_q.detach().abs().mean())
    sac_loss = (model.hyper["ent_coef"] * logp - min_q).mean()
    params = [t for pair in zip(ws, bs) for t in pair]
    anchored = torch.autograd.grad(sac_loss + c * ((torch.tanh(mean) - anchor) ** 2).mean(), params, retain_graph=True)
    plain = torch.autograd.grad(sac_loss, params)
    torch.testing.assert_close(captured["grad"], torch.cat([g.reshape(-1) for g in anchored]), rtol=1e-4, atol=1e-6)
    # The term is not negligible here: without it the gradient is another one.
    assert not torch.allclose(captured["grad"], torch.cat([g.reshape(-1) for g in plain]), rtol=1e-2, atol=1e-4)
