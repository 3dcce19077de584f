"""A batch of dm_control environments stepped in one process as one TorchRL ``EnvBase``.

Why by hand: TorchRL's ``SerialEnv`` pays its per-step TensorDict machinery once per
sub-environment, which for our ~0.1 ms physics step costs more than the physics itself. Here
the k dm_control envs are stepped in a plain loop and their outputs gathered into one
TensorDict per step (as TorchRL does for gym's vector envs), and ``ParallelEnv`` spreads such
batches over processes. Specs are the single ``VdemoEnv``'s with a leading batch dimension.
"""

from __future__ import annotations

import numpy as np
import torch
from tensordict import TensorDict
from torchrl.data import Binary, Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from vdemo.envs.observations import GRIP, MOVE


def make_specs(obs_size: int, batch: tuple[int, ...]):
    """(observation, action, reward, done) specs shared by the single and batched envs."""
    obs = Composite(
        observation=Unbounded((*batch, obs_size), dtype=torch.float32),
        success=Unbounded((*batch, 1), dtype=torch.bool),
        target_pose=Unbounded((*batch, 7), dtype=torch.float32),
        shape=batch,
    )
    action = Composite(
        action=Composite(
            move=Bounded(-1.0, 1.0, shape=(*batch, 7), dtype=torch.float32),
            grip=Binary(n=1, shape=(*batch, 1), dtype=torch.float32),
            shape=batch,
        ),
        shape=batch,
    )
    reward = Unbounded((*batch, 1), dtype=torch.float32)
    flag = Categorical(2, shape=(*batch, 1), dtype=torch.bool)
    done = Composite(done=flag, terminated=flag.clone(), truncated=flag.clone(), shape=batch)
    return obs, action, reward, done


class VdemoVecEnv(EnvBase):
    def __init__(self, dm_envs: list, obs_size: int):
        super().__init__(batch_size=torch.Size([len(dm_envs)]))
        self._envs = dm_envs
        k = len(dm_envs)
        obs, action, reward, done = make_specs(obs_size, (k,))
        self.observation_spec, self.full_action_spec = obs, action
        self.reward_spec, self.full_done_spec = reward, done
        self._obs = np.zeros((k, obs_size), np.float32)
        self._success = np.zeros((k, 1), bool)
        self._target = np.zeros((k, 7), np.float32)

    @property
    def dm_envs(self):
        return self._envs

    def _store(self, i: int, observation) -> None:
        self._obs[i] = observation["observation"]
        self._success[i] = observation["success"]
        self._target[i] = observation["target_pose"]

    def _obs_td(self, extra: dict) -> TensorDict:
        data = dict(
            observation=torch.from_numpy(self._obs.copy()),
            success=torch.from_numpy(self._success.copy()),
            target_pose=torch.from_numpy(self._target.copy()),
            **extra,
        )
        return TensorDict(data, batch_size=self.batch_size)

    def _reset(self, tensordict=None, **kwargs):
        k = self.batch_size[0]
        mask = np.ones(k, bool)
        if tensordict is not None and "_reset" in tensordict.keys():
            mask = tensordict["_reset"].reshape(k).numpy()
        for i in np.flatnonzero(mask):
            self._store(i, self._envs[i].reset().observation)
        false = torch.zeros((k, 1), dtype=torch.bool)
        return self._obs_td(dict(done=false, terminated=false.clone(), truncated=false.clone()))

    def _step(self, tensordict):
        k = self.batch_size[0]
        actions = torch.cat([tensordict[MOVE], tensordict[GRIP]], dim=-1).numpy()
        reward = np.zeros((k, 1), np.float32)
        terminated = np.zeros((k, 1), bool)
        truncated = np.zeros((k, 1), bool)
        for i, env in enumerate(self._envs):
            ts = env.step(actions[i])
            self._store(i, ts.observation)
            reward[i] = ts.reward
            if ts.last():
                terminated[i] = ts.discount == 0.0
                truncated[i] = ts.discount != 0.0
        done = terminated | truncated
        return self._obs_td(dict(
            reward=torch.from_numpy(reward), done=torch.from_numpy(done),
            terminated=torch.from_numpy(terminated), truncated=torch.from_numpy(truncated),
        ))

    def _set_seed(self, seed: int | None):
        if seed is None:
            return None
        for i, env in enumerate(self._envs):
            env.task._random = np.random.RandomState(seed + i)
            env.reset()  # as DMControlWrapper does, so both envs give the same episodes
        return seed + len(self._envs)
