#!/usr/bin/python3
"""Golden fixtures for rdip::nn (libs/nn/golden_test.cpp), computed with PyTorch.

Run with Debian's python3-torch (scripts/setup.sh --with-torch installs it):
    /usr/bin/python3 tests/golden/make_nn_fixtures.py            # every case
    /usr/bin/python3 tests/golden/make_nn_fixtures.py mlp        # some cases
The C++ tests read the committed output and need no PyTorch. Re-running reproduces the files
byte for byte (fixed seeds, single thread).

Inputs and weights are drawn in float32 from fixed torch seeds and written into the fixture, so
the C++ side loads exactly the same numbers; the references are then computed in float64 from
those float32 values. The C++ double instantiation must match them to rounding, the float one
to float32 accuracy.

Fixture format (one text file per case, tests/golden/fixtures/nn_<case>.txt):
  - lines starting with '#' are comments (the first ones say what the case is);
  - a record is a line "<name> <rows> <cols>" followed by rows*cols numbers, whitespace-
    separated, listed in COLUMN-MAJOR order, i.e. in rdip::nn's layout: a batch is features x
    batch (the memory of torch's (batch, features) tensor), W is out x in, a scalar is 1 x 1;
  - numbers are printed with %.17g, so float32 inputs and float64 results read back exactly;
  - an MLP's parameters (and their gradients and Adam moments) are one record n x 1 in
    rdip::nn's flat layout: layer after layer, W (out x in, column-major), then b.

Adding a case (a whole TQC update for libs/tqc, say): write `def case_<name>() -> Fixture`
that builds its records with the helpers below, and register it in CASES. Nothing else changes;
the C++ loader (libs/nn/golden_fixture.h) reads any case.
"""

import sys
from pathlib import Path

import torch

OUT_DIR = Path(__file__).resolve().parent / "fixtures"
F64 = torch.float64


class Fixture:
    def __init__(self, name, description):
        self.name = name
        self.comments = [description]
        self.records = []  # (name, 2-D float64 tensor in the C++ (column-major) orientation)

    def comment(self, text):
        self.comments.append(text)

    def add_batch(self, name, t):
        """A (batch, features) tensor, stored as features x batch."""
        self.records.append((name, t.detach().to(F64).reshape(t.shape[0], -1).t()))

    def add_matrix(self, name, t):
        """A matrix stored as is (rows x cols), e.g. a weight W (out x in)."""
        self.records.append((name, t.detach().to(F64).reshape(t.shape[0], -1)))

    def add_vector(self, name, t):
        self.records.append((name, t.detach().to(F64).reshape(-1, 1)))

    def add_scalar(self, name, value):
        self.records.append((name, torch.tensor([[float(value)]], dtype=F64)))

    def write(self):
        path = OUT_DIR / f"nn_{self.name}.txt"
        lines = [f"# {c}" for c in self.comments]
        lines.append("# Written by tests/golden/make_nn_fixtures.py; format described there.")
        for name, m in self.records:
            rows, cols = m.shape
            lines.append(f"{name} {rows} {cols}")
            values = m.t().reshape(-1).tolist()  # column-major
            for k in range(0, len(values), 4):
                lines.append(" ".join(f"{v:.17g}" for v in values[k : k + 4]))
        path.write_text("\n".join(lines) + "\n")
        return path


def flat_params(layers, attr=None):
    """rdip::nn's flat layout: per layer W column-major (= W^T row-major) then b."""
    parts = []
    for layer in layers:
        w, b = layer.weight, layer.bias
        if attr is not None:
            w, b = attr(w), attr(b)
        parts += [w.detach().t().reshape(-1), b.detach().reshape(-1)]
    return torch.cat(parts)


# ---------------------------------------------------------------------------------------------
# MLP: forward, parameter and input gradients of a scalar loss, three Adam steps.

MLP_DIMS = [7, 24, 16, 5]
MLP_BATCH = 10
ADAM = dict(lr=1e-2, betas=(0.9, 0.999), eps=1e-8)
ADAM_STEPS = 3


def case_mlp():
    fx = Fixture("mlp", f"MLP {MLP_DIMS} (ReLU between layers, none after the last), batch "
                        f"{MLP_BATCH}; loss = 0.5 * mean((y - target)^2); "
                        f"Adam lr {ADAM['lr']} for {ADAM_STEPS} steps.")
    torch.manual_seed(20261213)
    layers32 = [torch.nn.Linear(i, o) for i, o in zip(MLP_DIMS[:-1], MLP_DIMS[1:])]
    x32 = torch.randn(MLP_BATCH, MLP_DIMS[0])
    target32 = torch.randn(MLP_BATCH, MLP_DIMS[-1])

    layers = [torch.nn.Linear(i, o).to(F64) for i, o in zip(MLP_DIMS[:-1], MLP_DIMS[1:])]
    with torch.no_grad():
        for l64, l32 in zip(layers, layers32):
            l64.weight.copy_(l32.weight.to(F64))
            l64.bias.copy_(l32.bias.to(F64))
    x = x32.to(F64).requires_grad_(True)
    target = target32.to(F64)

    def forward(inp):
        h = inp
        for k, layer in enumerate(layers):
            h = layer(h)
            if k + 1 < len(layers):
                h = torch.relu(h)
        return h

    fx.add_matrix("dims", torch.tensor([MLP_DIMS], dtype=F64).t())
    fx.add_vector("params", flat_params(layers))
    fx.add_batch("x", x)
    fx.add_batch("target", target)

    y = forward(x)
    loss = 0.5 * ((y - target) ** 2).mean()
    loss.backward()
    fx.add_batch("y", y)
    fx.add_scalar("loss", loss.item())
    fx.add_vector("grads", flat_params(layers, attr=lambda p: p.grad))
    fx.add_batch("dx", x.grad)

    params = [p for layer in layers for p in (layer.weight, layer.bias)]
    opt = torch.optim.Adam(params, **ADAM)
    x_const = x.detach()
    for step in range(1, ADAM_STEPS + 1):
        opt.zero_grad()
        loss = 0.5 * ((forward(x_const) - target) ** 2).mean()
        loss.backward()
        opt.step()
        if step == 1 or step == ADAM_STEPS:
            fx.add_vector(f"params_after_{step}", flat_params(layers))
    fx.add_vector("adam_m", flat_params(layers, attr=lambda p: opt.state[p]["exp_avg"]))
    fx.add_vector("adam_v", flat_params(layers, attr=lambda p: opt.state[p]["exp_avg_sq"]))
    fx.add_scalar("adam_step", ADAM_STEPS)
    fx.add_scalar("adam_lr", ADAM["lr"])
    return fx


# ---------------------------------------------------------------------------------------------
# tanh-squashed Gaussian policy head (sb3's SquashedDiagGaussianDistribution and its TQC actor).

ACT_DIM = 3
HEAD_BATCH = 8
LOG_STD_MIN, LOG_STD_MAX = -20.0, 2.0
SQUASH_EPS = 1e-6


def case_tanh_gaussian():
    fx = Fixture("tanh_gaussian", f"tanh-Gaussian head, action dim {ACT_DIM}, batch {HEAD_BATCH}: "
                                  "head = [mean; log_std] (2A x B), log_std clamped to [-20, 2], "
                                  "u = mean + exp(log_std) * noise, a = tanh(u), log pi(a) as sb3; "
                                  "loss = sum(d_action * a) + sum(d_log_prob * log pi).")
    fx.comment("Some log_std lie outside the clamp (zero gradient) or exactly on a bound.")
    torch.manual_seed(7)
    mean = 0.6 * torch.randn(HEAD_BATCH, ACT_DIM)
    log_std = torch.empty(HEAD_BATCH, ACT_DIM).uniform_(-2.5, 0.5)
    log_std[2, 0] = 2.5     # above the clamp
    log_std[5, 1] = -21.0   # below the clamp
    log_std[6, 2] = -20.0   # on the lower bound (gradient passes, as torch.clamp's does)
    log_std[7, 0] = 2.0     # on the upper bound
    noise = torch.randn(HEAD_BATCH, ACT_DIM)
    d_action = torch.randn(HEAD_BATCH, ACT_DIM)
    d_log_prob = 0.5 * torch.randn(HEAD_BATCH)
    # Where std = e^-20, PyTorch's own float64 result is inaccurate: Normal.log_prob recomputes
    # (u - mean) / std from u, and autograd cancels two ~1/std = 5e8 terms in d(mean). A zero
    # mean keeps u - mean exact, and no log-prob gradient in those columns avoids the
    # cancellation, so the reference stays accurate to rounding.
    mean[5, 1] = 0.0
    mean[6, 2] = 0.0
    d_log_prob[5] = 0.0
    d_log_prob[6] = 0.0
    head32 = torch.cat([mean, log_std], dim=1)  # (B, 2A) = rows [mean; log_std] per column

    head = head32.to(F64).requires_grad_(True)
    mu, ls = head[:, :ACT_DIM], head[:, ACT_DIM:]
    ls = torch.clamp(ls, LOG_STD_MIN, LOG_STD_MAX)
    std = torch.ones_like(mu) * ls.exp()
    dist = torch.distributions.Normal(mu, std)
    u = mu + std * noise.to(F64)  # rsample with the given noise
    a = torch.tanh(u)
    log_prob = dist.log_prob(u).sum(dim=1) - torch.log(1 - a ** 2 + SQUASH_EPS).sum(dim=1)
    loss = (d_action.to(F64) * a).sum() + (d_log_prob.to(F64) * log_prob).sum()
    loss.backward()

    fx.add_batch("head", head32)
    fx.add_batch("noise", noise)
    fx.add_batch("d_action", d_action)
    fx.add_batch("d_log_prob", d_log_prob.reshape(-1, 1))
    fx.add_batch("action", a)
    fx.add_batch("log_prob", log_prob.reshape(-1, 1))
    fx.add_batch("d_head", head.grad)
    return fx


# ---------------------------------------------------------------------------------------------
# Quantile Huber loss (tqc_pytorch's quantile_huber_loss_f; sb3-contrib's quantile_huber_loss).

N_CRITICS, N_QUANTILES, N_TARGETS, QR_BATCH = 2, 5, 8, 4


def quantile_huber(current, target, sum_over_quantiles):
    """current: (B, N, M); target: (B, K), constant. Mean over B, N, M, K (or sum over M)."""
    m = current.shape[-1]
    tau = (torch.arange(m, dtype=current.dtype) + 0.5) / m
    delta = target[:, None, None, :] - current[:, :, :, None]  # (B, N, M, K)
    huber = torch.where(delta.abs() > 1, delta.abs() - 0.5, 0.5 * delta ** 2)
    weight = torch.abs(tau[None, None, :, None] - (delta.detach() < 0).to(current.dtype))
    loss = weight * huber
    return loss.sum(dim=-2).mean() if sum_over_quantiles else loss.mean()


def case_quantile_huber():
    fx = Fixture("quantile_huber", f"quantile Huber loss, {N_CRITICS} critics x {N_QUANTILES} "
                                   f"quantiles, {N_TARGETS} sorted targets, batch {QR_BATCH}; "
                                   "pred is (N M) x B with critic n's quantile i in row n M + i.")
    fx.comment("loss_mean/d_pred_mean: mean over all pairs (TQC); loss_sum/d_pred_sum: "
               "sum over quantiles, mean over the rest (sb3-contrib sum_over_quantiles=True).")
    torch.manual_seed(11)
    pred32 = 1.5 * torch.randn(QR_BATCH, N_CRITICS, N_QUANTILES)
    target32, _ = torch.sort(1.5 * torch.randn(QR_BATCH, N_TARGETS) + 0.3, dim=1)
    fx.add_batch("pred", pred32.reshape(QR_BATCH, -1))
    fx.add_batch("target", target32)
    for mode, flag in (("mean", False), ("sum", True)):
        pred = pred32.to(F64).requires_grad_(True)
        loss = quantile_huber(pred, target32.to(F64), flag)
        loss.backward()
        fx.add_scalar(f"loss_{mode}", loss.item())
        fx.add_batch(f"d_pred_{mode}", pred.grad.reshape(QR_BATCH, -1))
    return fx


# ---------------------------------------------------------------------------------------------

CASES = {
    "mlp": case_mlp,
    "tanh_gaussian": case_tanh_gaussian,
    "quantile_huber": case_quantile_huber,
    # "tqc_update": case_tqc_update,  # libs/tqc: one whole TQC update from fixed nets and batch
}


def main(argv):
    torch.set_num_threads(1)
    names = argv[1:] or list(CASES)
    unknown = [n for n in names if n not in CASES]
    if unknown:
        sys.exit(f"unknown case(s) {unknown}; known: {list(CASES)}")
    OUT_DIR.mkdir(parents=True, exist_ok=True)
    for name in names:
        path = CASES[name]().write()
        print(f"wrote {path.relative_to(Path.cwd()) if path.is_relative_to(Path.cwd()) else path}"
              f" ({path.stat().st_size} bytes)")


if __name__ == "__main__":
    main(sys.argv)
