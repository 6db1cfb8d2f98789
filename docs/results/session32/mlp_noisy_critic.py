"""Cross-check (not project code): the MLP quantile critic of mlp_critic.py trained as RS-Diffuser's
guiding critic is — on noisy plans x^t = α(t)·x + σ(t)·ε (VP linear schedule, β 0.1–20, t ~ U(1e-3, 1),
frame 0 kept clean), with t as an input — then scored at t_min. Does noisy training alone lose the
crossing's tail?"""
import math, sys, h5py, numpy as np, torch
torch.manual_seed(0); np.random.seed(0); torch.set_num_threads(1)
f = h5py.File(sys.argv[1], "r"); steps = int(sys.argv[2])
obs, rew = f["observations"][:, :2], f["rewards"][:]
mu, sd = obs.mean(0), obs.std(0)
ends = np.where((f["terminals"][:] > 0) | (f["timeouts"][:] > 0))[0]
S = len(obs); last = np.empty(S, int); rtg = np.empty(S)
for b, e in zip(np.r_[0, ends[:-1] + 1], ends + 1):
    last[b:e] = e - 1; g = 0.0
    for i in range(e - 1, b - 1, -1): g = rew[i] + 0.99 * g; rtg[i] = g
H = 32
idx = np.minimum(np.arange(S)[:, None] + np.arange(H + 1)[None], last[:, None])
win = torch.tensor(((obs[idx] - mu) / sd).astype(np.float32).tolist())  # [S, H+1, 2]
R = torch.tensor(rtg / 100.0, dtype=torch.float32)
N = 32; tau = (torch.arange(N) + 0.5) / N
def alpha_sigma(t):
    la = -0.25 * t * t * (20.0 - 0.1) - 0.5 * t * 0.1
    a = torch.exp(la); return a, torch.sqrt(1 - a * a)
net = torch.nn.Sequential(torch.nn.Linear(2 * (H + 1) + 1, 256), torch.nn.Mish(), torch.nn.Linear(256, 256), torch.nn.Mish(), torch.nn.Linear(256, N))
def critic(x, t): return net(torch.cat([x.reshape(len(x), -1), t[:, None]], -1)).sort(-1).values
opt = torch.optim.Adam(net.parameters(), 1e-3); kappa = 0.02
for step in range(steps):
    b = torch.randint(0, S, (128,)); x = win[b]
    t = 1e-3 + (1 - 1e-3) * torch.rand(128); a, s = alpha_sigma(t)
    xt = a[:, None, None] * x + s[:, None, None] * torch.randn_like(x); xt[:, 0] = x[:, 0]
    u = R[b, None] - critic(xt, t)
    hub = torch.where(u.abs() <= kappa, 0.5 * u * u / kappa, u.abs() - 0.5 * kappa)
    loss = ((tau - (u < 0).float()).abs() * hub).mean()
    opt.zero_grad(); loss.backward(); opt.step()
for name in sys.argv[3:]:
    a_ = np.loadtxt(name, delimiter=",", skiprows=1)
    plans = np.stack([a_[a_[:, 0] == p][:, 2:4] for p in np.unique(a_[:, 0])])
    x = torch.tensor(((plans - mu) / sd).astype(np.float32).tolist())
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
