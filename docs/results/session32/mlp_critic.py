"""Cross-check (not project code): can a plain MLP quantile critic on clean data windows of this
file tell a fast crossing from a detour? Same data, horizon 32, 32 quantiles, quantile Huber."""
import sys, h5py, numpy as np, torch
torch.manual_seed(0); np.random.seed(0); torch.set_num_threads(1)
f = h5py.File(sys.argv[1], "r"); steps = int(sys.argv[2]) if len(sys.argv) > 2 else 10000
obs, rew = f["observations"][:, :2], f["rewards"][:]
ends = np.where((f["terminals"][:] > 0) | (f["timeouts"][:] > 0))[0]
S = len(obs); last = np.empty(S, int); rtg = np.empty(S)
starts = np.r_[0, ends[:-1] + 1]
for b, e in zip(starts, ends + 1):
    last[b:e] = e - 1; g = 0.0
    for i in range(e - 1, b - 1, -1): g = rew[i] + 0.99 * g; rtg[i] = g
H = 32
idx = np.minimum(np.arange(S)[:, None] + np.arange(H + 1)[None], last[:, None])
win = torch.tensor(obs[idx].reshape(S, -1), dtype=torch.float32)
R = torch.tensor(rtg / 100.0, dtype=torch.float32)
N = 32; tau = (torch.arange(N) + 0.5) / N
net = torch.nn.Sequential(torch.nn.Linear(2 * (H + 1), 256), torch.nn.Mish(), torch.nn.Linear(256, 256), torch.nn.Mish(), torch.nn.Linear(256, N))
opt = torch.optim.Adam(net.parameters(), 1e-3); kappa = 0.02
for step in range(steps):
    b = torch.randint(0, S, (128,))
    z = net(win[b]).sort(-1).values; u = R[b, None] - z
    hub = torch.where(u.abs() <= kappa, 0.5 * u * u / kappa, u.abs() - 0.5 * kappa)
    loss = ((tau - (u < 0).float()).abs() * hub).mean()
    opt.zero_grad(); loss.backward(); opt.step()
def score(csv):
    a = np.loadtxt(csv, delimiter=",", skiprows=1)
    plans = [a[a[:, 0] == p][:, 2:4] for p in np.unique(a[:, 0])]
    x = torch.tensor(np.stack([p.reshape(-1) for p in plans]), dtype=torch.float32)
    with torch.no_grad(): z = net(x).sort(-1).values * 100
    return z[:, :3].mean().item(), z.mean().item()
for name in sys.argv[3:]:
    c, m = score(name); print(f"{name.split('/')[-1]:28s} predicted CVaR_0.1 {c:7.1f}  mean {m:7.1f}")
