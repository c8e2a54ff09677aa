"""Residual tracking: the action is the Jacobian IK command plus a bounded learned correction.

:class:`ResidualIKAction` wraps a path-tracking environment: each step it computes the Jacobian
IK baseline's command ``a_ik`` (:class:`~pathtrack.baselines.JacobianIKTracker`, from the
environment's kinematic model) and applies ``clip(a_ik + scale * a, -1, 1)``, where ``a`` in
[-1, 1] is the policy's action. A zero residual is the baseline exactly. With ``observe_ik`` the
policy also sees ``a_ik`` (the ``ik_action`` term appended to the observation), so it knows
what the IK is about to do and learns only what the IK's model gets wrong. With ``history = k``
it also sees the last k commands sent to the arm (``command_history``, newest first): under an
actuation delay those are the commands still on their way, which a policy without memory
cannot otherwise know. With ``penalty_weight = w`` each step's reward loses ``w * mean(a^2)``, so the
learned residual has a reason to stay at zero where the IK is right (its nominal precision). With
``deadband = d`` the policy's output first goes through :func:`soft_threshold`: within +-d it is
sent as exactly zero (the actor's mean is never exactly zero, and a few hundredths of the bound
every step cost millimetres), beyond it shrinks towards zero so that +-1 stays reachable; the
penalty is on what is sent. With ``velocity_history = k`` it sees the joint velocities of its last
k observations (``joint_vel_history``, newest first, taken from the observation as the policy got
it): beside the commands sent, how the arm answered them, which is where a delay or a weak motor
shows. With ``reference_history = k`` it sees the velocity reference of its last k observations
(``joint_vel_ref_history``): the change from one to the next is the increment the controller
applied, which is the command just sent on a prompt arm and the one before it under one step of
actuation delay, so with the command history the delay is observable exactly. With ``delay_vote`` it
sees that comparison already made and remembered (velocity control): after each step the applied
increment of the velocity reference is compared with the command just sent and the one before, and
where the two tell apart a vote moves 0.2 of the way towards 1 (the one before: a delayed arm) or 0.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from pathtrack.baselines import JacobianIKTracker
from pathtrack.config import ConfigError


def soft_threshold(residual: np.ndarray, deadband: np.float32) -> np.ndarray:
    """``sign(a) * max(|a| - d, 0) / (1 - d)``: exactly zero within the dead band, +-1 still reachable."""
    shrunk = np.maximum(np.abs(residual) - deadband, np.float32(0.0)) / (np.float32(1.0) - deadband)
    return (np.sign(residual) * shrunk).astype(np.float32)


def widen_through_deadband(residual: np.ndarray, deadband: float) -> np.ndarray:
    """The inverse of :func:`soft_threshold`: the output it sends as ``residual``; zero stays zero.

    ``sign(r) * (d + |r| * (1 - d))``: what a policy must output for a wanted residual (the
    labels of a residual cloned through the band, a hand-written residual run through it).
    """
    residual = np.asarray(residual, dtype=np.float32)
    widened = np.sign(residual) * (np.float32(deadband) + np.abs(residual) * (np.float32(1.0) - np.float32(deadband)))
    return np.where(residual == 0.0, np.float32(0.0), widened).astype(np.float32)


def delay_vote_step(vote, increment: np.ndarray, sent_now: np.ndarray, sent_before: np.ndarray):
    """The delay vote after one control step: where the increment the controller applied tells the command
    just sent from the one before (they differ by more than 1e-3), ``0.8 * vote + 0.2`` if it was the one
    before (a delayed arm), ``0.8 * vote`` if it was the one just sent; otherwise ``vote`` unchanged.
    Keeps ``vote``'s type (a float32 vote stays float32)."""
    prompt = float(np.linalg.norm(increment - sent_now))
    late = float(np.linalg.norm(increment - sent_before))
    if max(prompt, late) > 1e-3:
        return 0.8 * vote + 0.2 * float(late < prompt)
    return vote


class ResidualIKAction(gym.Wrapper):
    """``action -> clip(a_ik + scale * action, -1, 1)``; ``info['ik_action']`` and ``info['applied_action']`` say what was sent."""

    def __init__(
        self,
        env,
        scale: float,
        observe_ik: bool = True,
        history: int = 0,
        velocity_history: int = 0,
        reference_history: int = 0,
        ik: JacobianIKTracker | None = None,
        penalty_weight: float = 0.0,
        deadband: float = 0.0,
        delay_vote: bool = False,
    ) -> None:
        super().__init__(env)
        base = env.unwrapped
        if base.discrete_table is not None:
            raise ConfigError("env.action_mode 'residual' needs continuous actions (env.discrete_actions: false)")
        if not scale > 0:
            raise ConfigError(f"env.residual_scale must be > 0, got {scale}")
        self.ik = ik or JacobianIKTracker()
        self.scale = np.float32(scale)
        self.observe_ik = observe_ik
        dof = base.robot.dof
        if penalty_weight < 0:
            raise ConfigError(f"env.residual_penalty_weight must be >= 0, got {penalty_weight}")
        self.penalty_weight = float(penalty_weight)
        if not 0 <= deadband < 1:
            raise ConfigError(f"env.residual_deadband must be in [0, 1), got {deadband}")
        self.deadband = np.float32(deadband)
        if history < 0:
            raise ConfigError(f"env.residual_observe_history must be >= 0, got {history}")
        inner_terms = tuple(env.get_wrapper_attr("observation_terms"))
        # Each remembered term: (name appended, slice of the inner observation, buffer of the last k, newest first).
        self._remembered: list[tuple[str, slice, np.ndarray]] = []
        for option, term, k in (("residual_observe_velocity_history", "joint_vel", velocity_history),
                                ("residual_observe_reference_history", "joint_vel_ref", reference_history)):
            if k < 0:
                raise ConfigError(f"env.{option} must be >= 0, got {k}")
            if not k:
                continue
            if term not in inner_terms:
                raise ConfigError(f"env.{option} = {k} needs the {term} observation term; "
                                  f"env.observation_terms is {list(inner_terms)}")
            from pathtrack.envs.observations import observation_size

            start = observation_size(inner_terms[: inner_terms.index(term)], dof, base.robot.task_dim)
            self._remembered.append((f"{term}_history", slice(start, start + dof), np.zeros((int(k), dof), dtype=np.float32)))
        self.delay_vote = bool(delay_vote)
        if self.delay_vote and base.reference.mode.value != "velocity":
            raise ConfigError("env.residual_observe_delay_vote needs env.control_mode 'velocity' (it compares the "
                              f"velocity reference's increments with the commands sent), got {base.reference.mode.value!r}")
        added = (
            (("ik_action",) if observe_ik else ())
            + (("command_history",) if history else ())
            + tuple(name for name, _, _ in self._remembered)
            + (("delay_vote",) if self.delay_vote else ())
        )
        self.observation_terms = inner_terms + added
        self.observation_term_sizes = {"ik_action": dof, "command_history": history * dof, "delay_vote": 1,
                                       **{name: buffer.size for name, _, buffer in self._remembered}}
        size = env.observation_space.shape[0] + sum(self.observation_term_sizes[t] for t in added)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(size,), dtype=np.float32)
        self.history = int(history)
        self._ik_action = np.zeros(dof, dtype=np.float32)
        self._sent = np.zeros((self.history, dof), dtype=np.float32)  # newest first
        self._last_inner_obs: np.ndarray | None = None
        self._vote = np.zeros(1, dtype=np.float32)
        self._previous_applied = np.zeros(dof, dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        self._sent[:] = 0.0
        self._vote[:] = 0.0
        self._previous_applied[:] = 0.0
        for _, _, buffer in self._remembered:
            buffer[:] = 0.0  # the arm starts at rest, its velocity reference at zero
        self.ik.reset(self.env)
        self._ik_action = np.asarray(self.ik.act(obs, self.env), dtype=np.float32)
        info["ik_action"] = self._ik_action.copy()
        return self._observe(obs), info

    def step(self, action):
        residual = np.asarray(action, dtype=np.float32).reshape(-1)
        if residual.shape != self._ik_action.shape:
            raise ValueError(f"action must have shape {self._ik_action.shape}, got {np.shape(action)}")
        if self.deadband:
            residual = soft_threshold(residual, self.deadband)
        applied = np.clip(self._ik_action + self.scale * residual, -1.0, 1.0)
        previous = self._last_inner_obs
        if self.delay_vote:
            reference = self.env.unwrapped.reference
            reference_before = reference.dq_ref.copy()
        obs, reward, terminated, truncated, info = self.env.step(applied)
        if self.delay_vote:
            increment = (reference.dq_ref - reference_before) / reference.max_increment
            self._vote[0] = delay_vote_step(self._vote[0], increment, applied, self._previous_applied)
            self._previous_applied = applied.copy()
        for _, part, buffer in self._remembered:
            buffer[1:] = buffer[:-1]
            buffer[0] = previous[part]
        if self.history:
            self._sent[1:] = self._sent[:-1]
            self._sent[0] = applied
        info["ik_action"] = self._ik_action
        info["applied_action"] = applied
        if self.penalty_weight:
            penalty = self.penalty_weight * float(np.mean(residual.astype(np.float64) ** 2))
            info["residual_penalty"] = penalty
            reward = reward - penalty
        # The IK command for the next step, from the state this step left (what the policy will see).
        self._ik_action = np.asarray(self.ik.act(obs, self.env), dtype=np.float32)
        return self._observe(obs), reward, terminated, truncated, info

    def _observe(self, obs: np.ndarray) -> np.ndarray:
        self._last_inner_obs = obs
        if not self.observe_ik and not self.history and not self._remembered and not self.delay_vote:
            return obs
        parts = [np.asarray(obs, dtype=np.float32)]
        if self.observe_ik:
            parts.append(self._ik_action)
        if self.history:
            parts.append(self._sent.ravel())
        parts.extend(buffer.ravel() for _, _, buffer in self._remembered)
        if self.delay_vote:
            parts.append(self._vote.copy())
        return np.concatenate(parts)
