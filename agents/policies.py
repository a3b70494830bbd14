"""Custom SB3 policies for learning the tether tasks from scratch.

:class:`StartStdPolicy` is PPO's Gaussian MLP policy with exploration that is wider at the start
of the manoeuvre. Why: on the v2 tasks nearly every failure of a from-scratch PPO agent is a slack
tether in the first ~20 control steps, where a good policy must move its action far from the
sine law (the damper's first Deploy action is about -0.83) while the rest of the episode needs
small noise (white noise pumps the undamped breathing mode). With one state-independent std the
start is learned slowly: PPO's clip stops the mean of a Gaussian after it moves ~0.2 std per
update, so at std 0.03 a move of 0.8 takes more than a hundred consistent updates. A std that is
large at the start and small after it lets the start move fast without noise elsewhere.

Nothing here knows a baseline: the mean network starts at zero action (the sine law) and the
std depends only on the schedule phase, an entry of the observation.
"""

from __future__ import annotations

import math
from typing import Any

import torch as th
from stable_baselines3.common.distributions import DiagGaussianDistribution, Distribution
from stable_baselines3.common.policies import ActorCriticPolicy
from torch import nn

from tether_env.envs.rows import OBS_COL

# The schedule phase runs 0 -> 1 over the manoeuvre; on Deploy-v2 and Retrieve-v2 (tau 0.5-1.5
# orbits) control step 20 is at phase 0.04-0.075, on the stiff tasks at a tenth of that.
DEFAULT_PHASE_SCALE = 0.03
DEFAULT_START_LOG_STD = -1.0


class StartStdPolicy(ActorCriticPolicy):
    """Actor-critic MLP whose Gaussian log-std rises towards the start of the manoeuvre:

    ``log_std(s) = log_std + (start_log_std - log_std) * exp(-phase(s) / phase_scale)``

    with ``phase(s) = obs[phase_index]`` (the raw schedule phase in [0, 1]: use it without
    observation normalisation, as the shipped configs do) and both ``log_std`` (initialised to
    ``log_std_init``) and ``start_log_std`` (``start_log_std_init``) learned, one per action
    dimension. The mean network is SB3's. Only the diagonal Gaussian (no gSDE) is supported.
    """

    def __init__(
        self,
        *args: Any,
        start_log_std_init: float = DEFAULT_START_LOG_STD,
        phase_scale: float = DEFAULT_PHASE_SCALE,
        phase_index: int = OBS_COL.phase,
        **kwargs: Any,
    ) -> None:
        if kwargs.get("use_sde"):
            raise ValueError("StartStdPolicy: use_sde=True is not supported (diagonal Gaussian)")
        if not phase_scale > 0.0:
            raise ValueError(f"StartStdPolicy: phase_scale must be > 0, got {phase_scale!r}")
        # read by _build, which ActorCriticPolicy.__init__ calls
        self.start_log_std_init = float(start_log_std_init)
        self.phase_scale = float(phase_scale)
        self.phase_index = int(phase_index)
        super().__init__(*args, **kwargs)
        if not isinstance(self.action_dist, DiagGaussianDistribution):
            raise ValueError("StartStdPolicy needs a Box action space (diagonal Gaussian)")

    def _build(self, lr_schedule) -> None:
        # created before the optimizer, which ActorCriticPolicy._build makes from parameters()
        dim = int(self.action_space.shape[0])
        self.start_log_std = nn.Parameter(th.full(self._start_shape(dim), self.start_log_std_init))
        super()._build(lr_schedule)

    def _start_shape(self, dim: int) -> tuple[int, ...]:
        """Shape of ``start_log_std``: one per action entry."""
        return (dim,)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            start_log_std_init=self.start_log_std_init,
            phase_scale=self.phase_scale,
            phase_index=self.phase_index,
        )
        return data

    def state_log_std(self, obs: th.Tensor) -> th.Tensor:
        """(batch, action_dim) log-std at each observation."""
        phase = obs[:, self.phase_index : self.phase_index + 1].clamp(min=0.0)
        weight = th.exp(-phase / self.phase_scale)
        return self.log_std + (self.start_log_std - self.log_std) * weight

    def _distribution(self, obs: th.Tensor, latent_pi: th.Tensor) -> Distribution:
        mean_actions = self.action_net(latent_pi)
        return self.action_dist.proba_distribution(mean_actions, self.state_log_std(obs.float()))

    def _latents(self, obs: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        features = self.extract_features(obs)
        if self.share_features_extractor:
            return self.mlp_extractor(features)
        pi_features, vf_features = features
        return (
            self.mlp_extractor.forward_actor(pi_features),
            self.mlp_extractor.forward_critic(vf_features),
        )

    def forward(self, obs: th.Tensor, deterministic: bool = False):
        latent_pi, latent_vf = self._latents(obs)
        distribution = self._distribution(obs, latent_pi)
        actions = distribution.get_actions(deterministic=deterministic)
        log_prob = distribution.log_prob(actions)
        actions = actions.reshape((-1, *self.action_space.shape))
        return actions, self.value_net(latent_vf), log_prob

    def evaluate_actions(self, obs: th.Tensor, actions: th.Tensor):
        latent_pi, latent_vf = self._latents(obs)
        distribution = self._distribution(obs, latent_pi)
        return self.value_net(latent_vf), distribution.log_prob(actions), distribution.entropy()

    def get_distribution(self, obs: th.Tensor) -> Distribution:
        features = super(ActorCriticPolicy, self).extract_features(obs, self.pi_features_extractor)
        return self._distribution(obs, self.mlp_extractor.forward_actor(features))


class CommonModeGaussian(DiagGaussianDistribution):
    """A Gaussian over the action whose covariance is ``S = diag(sigma_j^2) + c^2 1 1^T``:
    independent noise of std sigma_j on each action entry plus one draw of std c shared by all
    entries. Sampled as ``mean + sigma * eps + c * eta``; its density in closed form
    (Sherman-Morrison and the matrix determinant lemma, elementwise: torch's
    ``LowRankMultivariateNormal`` gives the same numbers at several times the cost per call):

    ``d^T S^-1 d = sum_j d_j^2 / sigma_j^2 - c^2 (sum_j d_j / sigma_j^2)^2 / g``,
    ``log det S = sum_j log sigma_j^2 + log g``, with ``g = 1 + c^2 sum_j 1 / sigma_j^2``.
    """

    def proba_distribution(  # type: ignore[override]
        self, mean_actions: th.Tensor, log_std: th.Tensor, common_std: th.Tensor
    ) -> CommonModeGaussian:
        self.mean_actions, self.log_std = mean_actions, log_std
        self.common_std = common_std.reshape(-1, 1)
        precision = th.exp(-2.0 * log_std)
        self._c2 = self.common_std.square()
        self._gain = 1.0 + self._c2 * precision.sum(dim=1, keepdim=True)
        self._precision = precision
        self._log_det = 2.0 * log_std.sum(dim=1) + th.log(self._gain[:, 0])
        return self

    def log_prob(self, actions: th.Tensor) -> th.Tensor:
        d = actions - self.mean_actions
        weighted = d * self._precision
        quad = (d * weighted).sum(dim=1) - self._c2[:, 0] * weighted.sum(dim=1).square() / (
            self._gain[:, 0]
        )
        return -0.5 * (quad + self._log_det + self.action_dim * math.log(2.0 * math.pi))

    def entropy(self) -> th.Tensor:
        return 0.5 * (self._log_det + self.action_dim * (1.0 + math.log(2.0 * math.pi)))

    def sample(self) -> th.Tensor:
        eps = th.randn_like(self.mean_actions)
        eta = th.randn_like(self.common_std)
        return self.mean_actions + th.exp(self.log_std) * eps + self.common_std * eta

    def mode(self) -> th.Tensor:
        return self.mean_actions


class CommonStartPolicy(StartStdPolicy):
    """:class:`StartStdPolicy` whose wide start exploration is one draw shared by the three reels
    (common mode), on top of a small independent noise everywhere:

    ``a = mean(s) + sigma * eps + c(s) * eta * (1, 1, 1)``, ``c(s) = exp(start_log_std) *
    exp(-phase(s) / phase_scale)``, ``eps ~ N(0, I)``, ``eta ~ N(0, 1)``,

    with ``sigma = exp(log_std)`` (one per reel, from ``log_std_init``) and the scalar
    ``start_log_std`` (from ``start_log_std_init``) both learned. Why: with independent wide noise
    at the start (:class:`StartStdPolicy`), 2 of 10 Deploy-v2 seeds settled on an asymmetric
    formation (one or two tethers ending 70-150 m short, 0-31 % success) that never recovered;
    the start that the task asks for moves all three reels alike. The mean network is SB3's and
    knows no baseline.
    """

    def _build(self, lr_schedule) -> None:
        # before the nets: the action net and log_std come from DiagGaussianDistribution's
        # proba_distribution_net, which this distribution inherits
        self.action_dist = CommonModeGaussian(int(self.action_space.shape[0]))
        super()._build(lr_schedule)

    def _start_shape(self, dim: int) -> tuple[int, ...]:
        """Shape of ``start_log_std``: one shared draw."""
        return (1,)

    def common_std(self, obs: th.Tensor) -> th.Tensor:
        """(batch, 1) std of the shared draw at each observation."""
        phase = obs[:, self.phase_index : self.phase_index + 1].clamp(min=0.0)
        return th.exp(self.start_log_std - phase / self.phase_scale)

    def _distribution(self, obs: th.Tensor, latent_pi: th.Tensor) -> Distribution:
        mean_actions = self.action_net(latent_pi)
        log_std = self.log_std.expand_as(mean_actions)
        return self.action_dist.proba_distribution(
            mean_actions, log_std, self.common_std(obs.float())
        )


# Custom policies a config may name in its ``policy`` key (``policy: StartStdPolicy``).
POLICIES = {"StartStdPolicy": StartStdPolicy, "CommonStartPolicy": CommonStartPolicy}
