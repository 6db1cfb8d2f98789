"""Cross-check (not project code): the MLP quantile critic of mlp_critic.py trained as RS-Diffuser's
guiding critic is — on noisy plans x^t = α(t)·x + σ(t)·ε (VP linear schedule, β 0.1–20, t ~ U(1e-3, 1),
frame 0 kept clean), with t as an input — then scored at t_min. Does noisy training alone lose the
crossing's tail?"""
import sys, numpy as np, torch
from windows import HORIZON as H, QUANTILES as N, windows, quantile_huber, plans
torch.manual_seed(0); np.random.seed(0); torch.set_num_threads(1)
steps = int(sys.argv[2])
win, R, mu, sd = windows(sys.argv[1], normalise=True)
S = len(win)
def alpha_sigma(t):
    la = -0.25 * t * t * (20.0 - 0.1) - 0.5 * t * 0.1
    a = torch.exp(la); return a, torch.sqrt(1 - a * a)
net = torch.nn.Sequential(torch.nn.Linear(2 * (H + 1) + 1, 256), torch.nn.Mish(), torch.nn.Linear(256, 256), torch.nn.Mish(), torch.nn.Linear(256, N))
def critic(x, t): return net(torch.cat([x.reshape(len(x), -1), t[:, None]], -1)).sort(-1).values
opt = torch.optim.Adam(net.parameters(), 1e-3)
for step in range(steps):
    b = torch.randint(0, S, (128,)); x = win[b]
    t = 1e-3 + (1 - 1e-3) * torch.rand(128); a, s = alpha_sigma(t)
    xt = a[:, None, None] * x + s[:, None, None] * torch.randn_like(x); xt[:, 0] = x[:, 0]
    loss = quantile_huber(critic(xt, t), R[b])
    opt.zero_grad(); loss.backward(); opt.step()
for name in sys.argv[3:]:
    x = plans(name, mu, sd)
    out = []
    for tt in (1e-3, 0.1, 0.3):
        t = torch.full((len(x),), tt); a, s = alpha_sigma(t)
        g = torch.Generator().manual_seed(1); zs = []
        for r in range(16):
            xt = a[:, None, None] * x + s[:, None, None] * torch.randn(x.shape, generator=g); xt[:, 0] = x[:, 0]
            with torch.no_grad(): zs.append(critic(xt, t) * 100)
        z = torch.stack(zs).mean(0)
        out.append(f"t={tt:g}: CVaR_0.1 {z[:, :3].mean():7.1f} mean {z.mean():6.1f}")
    print(f"{name.split('/')[-1]:24s} " + " | ".join(out))
