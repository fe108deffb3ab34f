#!/usr/bin/python3
"""Golden fixture for one whole TQC update (libs/tqc/golden_test.cpp), computed with PyTorch.

    /usr/bin/python3 tests/golden/make_tqc_fixtures.py

One gradient step exactly as sb3-contrib's TQC.train() takes it (entropy coefficient, targets
from the target critics with the top quantiles dropped, quantile Huber critic loss, actor loss
through the updated critics, Polyak averaging), in float32 like the C++ agent, from fixed
weights, batch and reparameterisation noise, all written into the fixture. The format and the
writer are those of make_nn_fixtures.py; the file is fixtures/tqc_update.txt.
"""

import sys
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from make_nn_fixtures import OUT_DIR, Fixture, flat_params, quantile_huber  # noqa: E402

OBS, ACT, HIDDEN, N, M, DROP, B = 5, 2, [16, 16], 3, 5, 1, 8
GAMMA, TAU, LR, LOG_ALPHA0 = 0.99, 0.1, 1e-2, -0.7
TARGET_ENTROPY = -float(ACT)
LOG_STD_MIN, LOG_STD_MAX, SQUASH_EPS = -20.0, 2.0, 1e-6


def mlp(dims):
    layers = [torch.nn.Linear(i, o) for i, o in zip(dims[:-1], dims[1:])]
    def forward(x):
        for k, layer in enumerate(layers):
            x = layer(x)
            if k + 1 < len(layers):
                x = torch.relu(x)
        return x
    return layers, forward


def actor_sample(forward, obs, noise):
    head = forward(obs)
    mean, log_std = head[:, :ACT], torch.clamp(head[:, ACT:], LOG_STD_MIN, LOG_STD_MAX)
    std = log_std.exp()
    u = mean + std * noise
    a = torch.tanh(u)
    log_prob = torch.distributions.Normal(mean, std).log_prob(u).sum(1)
    log_prob = log_prob - torch.log(1 - a ** 2 + SQUASH_EPS).sum(1)
    return a, log_prob


def case_tqc_update():
    fx = Fixture("tqc_update", f"one TQC update: obs {OBS}, act {ACT}, actor and critics {HIDDEN}, "
                               f"{N} critics x {M} quantiles, {DROP} dropped per critic, batch {B}, "
                               f"gamma {GAMMA}, tau {TAU}, Adam lr {LR} for actor, critics and "
                               f"log alpha (initially {LOG_ALPHA0}), target entropy {TARGET_ENTROPY}.")
    fx.comment("Targets differ from the critics (perturbed) so that using the wrong nets shows.")
    torch.manual_seed(314)
    actor_layers, actor = mlp([OBS] + HIDDEN + [2 * ACT])
    critics = [mlp([OBS + ACT] + HIDDEN + [M]) for _ in range(N)]
    targets = [mlp([OBS + ACT] + HIDDEN + [M]) for _ in range(N)]
    with torch.no_grad():
        for (cl, _), (tl, _) in zip(critics, targets):
            for c, t in zip(cl, tl):
                t.weight.copy_(c.weight + 0.05 * torch.randn_like(c.weight))
                t.bias.copy_(c.bias + 0.05 * torch.randn_like(c.bias))
    obs = torch.randn(B, OBS)
    act = torch.empty(B, ACT).uniform_(-1, 1)
    reward = torch.rand(B)
    next_obs = torch.randn(B, OBS)
    terminal = torch.tensor([0, 0, 1, 0, 0, 0, 1, 0], dtype=torch.float32)
    noise_pi = torch.randn(B, ACT)
    noise_next = torch.randn(B, ACT)
    log_alpha = torch.tensor([LOG_ALPHA0], requires_grad=True)

    fx.add_vector("actor_params", flat_params(actor_layers))
    for n in range(N):
        fx.add_vector(f"critic{n}_params", flat_params(critics[n][0]))
        fx.add_vector(f"target{n}_params", flat_params(targets[n][0]))
    for name, t in (("obs", obs), ("act", act), ("next_obs", next_obs), ("noise_pi", noise_pi),
                    ("noise_next", noise_next)):
        fx.add_batch(name, t)
    fx.add_batch("reward", reward.reshape(-1, 1))
    fx.add_batch("terminal", terminal.reshape(-1, 1))

    adam = dict(lr=LR, betas=(0.9, 0.999), eps=1e-8)
    actor_opt = torch.optim.Adam([p for l in actor_layers for p in l.parameters()], **adam)
    critic_opt = torch.optim.Adam([p for cl, _ in critics for l in cl for p in l.parameters()], **adam)
    alpha_opt = torch.optim.Adam([log_alpha], **adam)

    # sb3-contrib TQC.train(), one gradient step.
    actions_pi, log_prob = actor_sample(actor, obs, noise_pi)
    ent_coef = torch.exp(log_alpha.detach())
    alpha_loss = -(log_alpha * (log_prob + TARGET_ENTROPY).detach()).mean()
    alpha_opt.zero_grad()
    alpha_loss.backward()
    alpha_opt.step()
    with torch.no_grad():
        next_actions, next_log_prob = actor_sample(actor, next_obs, noise_next)
        sa = torch.cat([next_obs, next_actions], 1)
        next_q = torch.stack([f(sa) for _, f in targets], 1)  # (B, N, M)
        next_q, _ = torch.sort(next_q.reshape(B, -1))
        next_q = next_q[:, : N * M - DROP * N]
        target_q = next_q - ent_coef * next_log_prob.reshape(-1, 1)
        target_q = reward.reshape(-1, 1) + (1 - terminal.reshape(-1, 1)) * GAMMA * target_q
    sa = torch.cat([obs, act], 1)
    current = torch.stack([f(sa) for _, f in critics], 1)
    critic_loss = quantile_huber(current, target_q, False)
    critic_opt.zero_grad()
    critic_loss.backward()
    critic_opt.step()
    sa_pi = torch.cat([obs, actions_pi], 1)
    qf_pi = torch.stack([f(sa_pi) for _, f in critics], 1).mean(2).mean(1, keepdim=True)
    actor_loss = (ent_coef * log_prob.reshape(-1, 1) - qf_pi).mean()
    actor_opt.zero_grad()
    actor_loss.backward()
    actor_opt.step()
    with torch.no_grad():
        for (cl, _), (tl, _) in zip(critics, targets):
            for c, t in zip(cl, tl):
                for pc, pt in ((c.weight, t.weight), (c.bias, t.bias)):
                    pt.mul_(1 - TAU).add_(pc, alpha=TAU)

    fx.add_scalar("critic_loss", critic_loss.item())
    fx.add_scalar("actor_loss", actor_loss.item())
    fx.add_scalar("alpha_loss", alpha_loss.item())
    fx.add_scalar("log_alpha_after", log_alpha.item())
    fx.add_vector("actor_params_after", flat_params(actor_layers))
    for n in range(N):
        fx.add_vector(f"critic{n}_params_after", flat_params(critics[n][0]))
        fx.add_vector(f"target{n}_params_after", flat_params(targets[n][0]))
    return fx


def main():
    torch.set_num_threads(1)
    OUT_DIR.mkdir(parents=True, exist_ok=True)
    written = case_tqc_update().write()  # the shared writer names it nn_<case>.txt
    path = written.with_name("tqc_update.txt")
    written.replace(path)
    print(f"wrote {path} ({path.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
