"""SB3's SAC policy with LayerNorm in the critics (``sac.critic_layer_norm``; not in the paper).

Each critic hidden layer becomes ``Linear -> LayerNorm -> ReLU`` (the actor is unchanged), as in
the fast backend (:mod:`pathtrack.training.fast_sac`). Normalising the critics' hidden layers
bounds how far Q extrapolates to actions the replay buffer has not seen, the failure that lets
SAC's value estimates run away (Ball et al. 2023, "Efficient Online RL with Offline Data").
"""

from __future__ import annotations

from stable_baselines3.common.policies import ContinuousCritic
from stable_baselines3.common.preprocessing import get_action_dim
from stable_baselines3.common.torch_layers import create_mlp
from stable_baselines3.sac.policies import SACPolicy
from torch import nn


class LayerNormCritic(ContinuousCritic):
    """SB3's twin Q networks with a LayerNorm after each hidden linear layer."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        features_dim, net_arch = kwargs["features_dim"], kwargs["net_arch"]
        activation_fn = kwargs.get("activation_fn", nn.ReLU)
        action_dim = get_action_dim(self.action_space)
        self.q_networks = []
        for idx in range(self.n_critics):
            layers = create_mlp(features_dim + action_dim, 1, net_arch, activation_fn, post_linear_modules=[nn.LayerNorm])
            q_net = nn.Sequential(*layers)
            self.add_module(f"qf{idx}", q_net)  # replaces the plain network of the same name
            self.q_networks.append(q_net)


class LayerNormSACPolicy(SACPolicy):
    """``MlpPolicy`` for SAC whose critics (and their targets) are :class:`LayerNormCritic`."""

    def make_critic(self, features_extractor=None) -> LayerNormCritic:
        critic_kwargs = self._update_features_extractor(self.critic_kwargs, features_extractor)
        return LayerNormCritic(**critic_kwargs).to(self.device)
