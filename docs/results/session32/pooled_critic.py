"""Cross-check (not project code): rsd's critic shape in miniature — frames embedded (2 → d) with a
learned position embedding, one transformer layer (4 heads), then the frames' features either
mean-pooled (as rsd's QuantileCritic) or flattened, into an MLP head of 32 quantiles; clean
windows, the same data, loss and budget as mlp_critic.py. Usage: pooled_critic.py FILE STEPS POOL D CSV..."""
import sys, h5py, numpy as np, torch
torch.manual_seed(0); np.random.seed(0); torch.set_num_threads(1)
f = h5py.File(sys.argv[1], "r"); steps = int(sys.argv[2]); pool = sys.argv[3]; d = int(sys.argv[4])
obs, rew = f["observations"][:, :2], f["rewards"][:]
mu, sd = obs.mean(0), obs.std(0)
ends = np.where((f["terminals"][:] > 0) | (f["timeouts"][:] > 0))[0]
S = len(obs); last = np.empty(S, int); rtg = np.empty(S)
for b, e in zip(np.r_[0, ends[:-1] + 1], ends + 1):
    last[b:e] = e - 1; g = 0.0
    for i in range(e - 1, b - 1, -1): g = rew[i] + 0.99 * g; rtg[i] = g
H = 32
idx = np.minimum(np.arange(S)[:, None] + np.arange(H + 1)[None], last[:, None])
win = torch.tensor(((obs[idx] - mu) / sd).astype(np.float32).tolist())
R = torch.tensor((rtg / 100.0).tolist(), dtype=torch.float32)
N = 32; tau = (torch.arange(N) + 0.5) / N
class Critic(torch.nn.Module):
    def __init__(self):
        super().__init__()
        self.embed = torch.nn.Linear(2, d); self.pos = torch.nn.Parameter(torch.zeros(H + 1, d))
        self.layer = torch.nn.TransformerEncoderLayer(d, 4, 4 * d, 0.0, batch_first=True, norm_first=True, activation="gelu")
        width = d * (H + 1) if pool == "flatten" else d
        self.head = torch.nn.Sequential(torch.nn.Linear(width, d), torch.nn.Mish(), torch.nn.Linear(d, N))
    def forward(self, x):
        h = self.layer(self.embed(x) + self.pos)
        h = h.flatten(1) if pool == "flatten" else h.mean(1)
        return self.head(h).sort(-1).values
net = Critic(); opt = torch.optim.Adam(net.parameters(), 1e-3); kappa = 0.02
for step in range(steps):
    b = torch.randint(0, S, (128,)); u = R[b, None] - net(win[b])
    hub = torch.where(u.abs() <= kappa, 0.5 * u * u / kappa, u.abs() - 0.5 * kappa)
    loss = ((tau - (u < 0).float()).abs() * hub).mean()
    opt.zero_grad(); loss.backward(); opt.step()
for name in sys.argv[5:]:
    a_ = np.loadtxt(name, delimiter=",", skiprows=1)
    plans = np.stack([a_[a_[:, 0] == p][:, 2:4] for p in np.unique(a_[:, 0])])
    x = torch.tensor(((plans - mu) / sd).astype(np.float32).tolist())
    with torch.no_grad(): z = net(x) * 100
    print(f"{pool} d={d} {name.split('/')[-1]:24s} predicted CVaR_0.1 {z[:, :3].mean():7.1f}  mean {z.mean():6.1f}")
