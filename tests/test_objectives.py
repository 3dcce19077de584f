import math

import pytest
import torch
import torch.distributions as D
from tensordict import TensorDict

from vdemo.config import load_config
from vdemo.objectives.action_scaling import env_to_policy, move_affine, policy_to_env
from vdemo.objectives.losses import gail_action, gail_reward, linear, make_losses
from vdemo.objectives.models import GRIP, MOVE
from vdemo.training.agent import Agent


@pytest.fixture
def agent_and_losses():
    torch.manual_seed(0)
    cfg = load_config(["preset=tiny"])
    agent = Agent(53, cfg.algo)
    return agent, make_losses(agent.actor, agent.critic, agent.discriminator, cfg.algo), cfg


def test_hybrid_log_prob_and_entropy(agent_and_losses):
    agent, _, _ = agent_and_losses
    td = TensorDict({"observation": torch.randn(6, 53)}, [6])
    with torch.no_grad():
        out = agent.actor(td)
    loc, scale, logit = agent.policy_net(td["observation"])
    move_lp = D.Normal(loc, scale).log_prob(out[MOVE]).sum(-1)
    grip_lp = D.Bernoulli(logits=logit).log_prob(out[GRIP]).sum(-1)
    assert torch.allclose(out["action", "move_log_prob"], move_lp, atol=1e-5)
    assert torch.allclose(out["action", "grip_log_prob"], grip_lp, atol=1e-5)
    dist = agent.actor.get_dist(td)
    ent = dist.entropy()
    expected = D.Normal(loc, scale).entropy().sum(-1) + D.Bernoulli(logits=logit).entropy().sum(-1)
    assert torch.allclose(ent["action", "move_entropy"] + ent["action", "grip_entropy"], expected, atol=1e-5)
    assert set(out[GRIP].unique().tolist()) <= {0.0, 1.0}


def test_deterministic_mode_is_mean_and_threshold(agent_and_losses):
    from tensordict.nn import InteractionType, set_interaction_type

    agent, _, _ = agent_and_losses
    td = TensorDict({"observation": torch.randn(4, 53)}, [4])
    with torch.no_grad(), set_interaction_type(InteractionType.DETERMINISTIC):
        out = agent.actor(td)
    loc, _, logit = agent.policy_net(td["observation"])
    assert torch.allclose(out[MOVE], loc) and torch.equal(out[GRIP], (logit > 0).float())


@pytest.mark.parametrize("mode", ["RANDOM", "DETERMINISTIC", None])
def test_the_collectors_policy_writes_the_actors_samples_bit_for_bit(agent_and_losses, mode):
    import contextlib

    from tensordict.nn import InteractionType, set_interaction_type

    agent, _, _ = agent_and_losses
    obs = torch.randn(8, 53)
    outs = []
    for policy in (agent.actor, agent.collection_policy):
        torch.manual_seed(3)
        chosen = set_interaction_type(getattr(InteractionType, mode)) if mode else contextlib.nullcontext()
        with torch.no_grad(), chosen:
            outs.append(policy(TensorDict({"observation": obs}, [8])))
    actor, ours = outs
    assert set(actor.keys(True, True)) == set(ours.keys(True, True))
    for key in actor.keys(True, True):
        assert actor[key].dtype == ours[key].dtype and torch.equal(actor[key], ours[key]), key
    agent.policy_net.log_std.data.fill_(0.5)  # it holds the actor's own weights
    assert torch.equal(agent.collection_policy(TensorDict({"observation": obs}, [8]))["params", "move", "scale"],
                       torch.full((8, 7), 0.5).exp())


def test_ppo_objective_is_clipped(agent_and_losses):
    agent, losses, cfg = agent_and_losses
    td = TensorDict({"observation": torch.randn(8, 53)}, [8])
    with torch.no_grad():
        td = agent.actor(td)
        td["state_value"] = torch.zeros(8, 1)
    td["action", "move_log_prob"] = td["action", "move_log_prob"] - 5.0  # ratio e^5 >> 1 + eps
    td["advantage"] = torch.ones(8, 1)
    td["value_target"] = torch.zeros(8, 1)
    out = losses.ppo(td)
    assert out["loss_objective"].item() == pytest.approx(-(1 + cfg.algo.ppo.clip), abs=1e-5)
    out["loss_objective"].backward()
    grads = [p.grad for p in agent.policy_params() if p.grad is not None]
    assert all(torch.count_nonzero(g) == 0 for g in grads)  # clipped: no policy gradient


def test_gail_discriminator_separates_and_reward_rises(agent_and_losses):
    agent, losses, _ = agent_and_losses
    opt = torch.optim.Adam(agent.disc_params(), lr=3e-3)
    expert_obs, random_obs = torch.randn(256, 53) * 0.1 + 2.0, torch.randn(256, 53)
    act = torch.zeros(256, 8)
    for _ in range(120):
        td = TensorDict({"observation": expert_obs, "gail_action": act,
                         "collector_observation": random_obs, "collector_action": act}, [256])
        loss = losses.gail(td)["loss"]
        opt.zero_grad()
        loss.backward()
        opt.step()
    identity = torch.nn.Identity()
    d_exp = agent.discriminator.module(expert_obs, act).mean().item()
    d_rand = agent.discriminator.module(random_obs, act).mean().item()
    assert d_exp > 0.8 and d_rand < 0.25
    r_exp = gail_reward(agent.discriminator, identity, expert_obs, 0.025).mean().item()
    r_rand = gail_reward(agent.discriminator, identity, random_obs, 0.025).mean().item()
    assert r_exp > r_rand > 0.0
    d = torch.tensor([0.1, 0.5, 0.9])
    assert torch.all(torch.diff(-torch.log(1 - d)) > 0)  # the reward rises with D


def test_bc_loss_is_torchrls_two_bc_losses_from_one_pass(agent_and_losses):
    import torch.nn.functional as F
    from tensordict.nn import TensorDictModule
    from torchrl.objectives import BCLoss

    _, losses, _ = agent_and_losses
    expert = TensorDict({"observation": torch.randn(64, 53), "action": {
        "move": torch.rand(64, 7) * 2 - 1, "grip": torch.randint(0, 2, (64, 1)).float()}}, [64])
    head = TensorDictModule(losses.bc.head, in_keys=["observation"], out_keys=[MOVE, GRIP])
    move, grip = BCLoss(head, loss_function="mse"), BCLoss(head, loss_function=F.binary_cross_entropy_with_logits)
    move.set_keys(action=MOVE)
    grip.set_keys(action=GRIP)
    torch.manual_seed(5)  # the move's sample is the first draw in both
    theirs = move(expert)["loss_bc"] + grip(expert)["loss_bc"]
    torch.manual_seed(5)
    assert torch.allclose(losses.bc(expert), theirs, rtol=1e-6)


def test_bc_loss_falls_and_moves_the_policy(agent_and_losses):
    agent, losses, _ = agent_and_losses
    expert = TensorDict({"observation": torch.randn(64, 53), "action": {
        "move": torch.rand(64, 7) * 2 - 1, "grip": torch.randint(0, 2, (64, 1)).float()}}, [64])
    agent.norm.update(expert["observation"])
    before = agent.policy_net(expert["observation"])[0].detach().clone()
    opt = torch.optim.Adam(agent.policy_params(), lr=3e-3)
    history = []
    torch.manual_seed(1)
    for _ in range(150):
        loss = losses.bc(expert)
        opt.zero_grad()
        loss.backward()
        opt.step()
        history.append(loss.item())
    assert sum(history[-10:]) / 10 < 0.5 * sum(history[:10]) / 10
    assert not torch.allclose(before, agent.policy_net(expert["observation"])[0])  # same weights as the actor


def test_bc_weight_schedule_decays_linearly_to_zero():
    assert linear(0.125, 0.0, 0.0) == 0.125
    assert linear(0.125, 0.0, 0.5) == pytest.approx(0.0625)
    assert linear(0.125, 0.0, 1.0) == 0.0 and linear(0.125, 0.0, 2.0) == 0.0


def test_action_scaling_round_trip():
    scale, offset = move_affine(0.005, 1.0)
    u = torch.tensor([[1.0, -0.5, 0.2, -1.0, 0.3, 0.0, -0.7]])
    env = policy_to_env(u, scale, offset)
    assert env[0, :3].norm() <= 0.005 * math.sqrt(3) + 1e-9
    assert torch.allclose(env_to_policy(env, scale, offset), u, atol=1e-5)
    assert torch.allclose(policy_to_env(torch.full((1, 7), 9.0), scale, offset), policy_to_env(torch.ones(1, 7), scale, offset))


def test_gail_action_concatenates_move_and_grip():
    td = TensorDict({"action": {"move": torch.ones(3, 7), "grip": torch.zeros(3, 1)}}, [3])
    assert gail_action(td).shape == (3, 8)


@pytest.mark.slow
def test_onnx_matches_pytorch(agent_and_losses, tmp_path):
    ort = pytest.importorskip("onnxruntime")
    from vdemo.training.export import export_onnx

    agent, _, _ = agent_and_losses
    agent.norm.update(torch.randn(100, 53) * 2 + 1)
    path = export_onnx(agent.policy_net, 53, tmp_path / "p.onnx")
    obs = torch.randn(7, 53)
    move, grip = ort.InferenceSession(str(path)).run(None, {"observation": obs.numpy()})
    loc, _, logit = agent.policy_net(obs)
    assert torch.allclose(torch.from_numpy(move), loc.detach(), atol=1e-5)
    assert torch.equal(torch.from_numpy(grip), (logit > 0).float())


def test_t_interval():
    from vdemo.training.evaluate import t_interval

    mean, half = t_interval([0.9, 1.0, 0.95, 0.85, 1.0])
    assert mean == pytest.approx(0.94)
    assert half == pytest.approx(2.7764 * 0.0651920 / math.sqrt(5), rel=1e-3)


def test_grasp_type_router_answers_with_each_types_net(tmp_path):
    from vdemo.envs.observations import GRASP_LAYOUT
    from vdemo.objectives.models import PolicyNet, RunningNorm
    from vdemo.objectives.routing import GraspTypeRouter
    from vdemo.training.export import export_onnx

    size = GRASP_LAYOUT.size
    nets = {t: PolicyNet(RunningNorm(size), size, [16]) for t in ("top", "side")}
    router = GraspTypeRouter(nets).eval()  # a training-mode norm would update on every call
    obs = torch.randn(6, size)
    obs[:, GRASP_LAYOUT.slice("grasp_type")] = torch.tensor([[1.0, 0.0], [0.0, 1.0]]).repeat(3, 1)
    loc, _, logit = router(obs)
    for t, rows in (("top", [0, 2, 4]), ("side", [1, 3, 5])):
        want = nets[t](obs[rows])
        # a sub-batch runs other matmul kernels: equal to float rounding, not bit for bit
        assert torch.allclose(loc[rows], want[0], atol=1e-6) and torch.allclose(logit[rows], want[2], atol=1e-6)
    one = router(obs[1])  # a single observation, as deployment calls it
    assert torch.allclose(one[0], nets["side"](obs[1])[0], atol=1e-6)
    with pytest.raises(ValueError, match="grasp type"):
        GraspTypeRouter({"top": nets["top"]})
    ort = pytest.importorskip("onnxruntime")
    path = export_onnx(router, size, tmp_path / "r.onnx")
    move, _ = ort.InferenceSession(str(path)).run(None, {"observation": obs.numpy()})
    assert torch.allclose(torch.from_numpy(move), loc.detach(), atol=1e-5)
