"""Cross-check (not project code): rsd's critic shape in miniature — frames embedded (2 → d) with a
learned position embedding, one transformer layer (4 heads), then the frames' features either
mean-pooled (as rsd's QuantileCritic) or flattened, into an MLP head of 32 quantiles; clean
windows, the same data, loss and budget as mlp_critic.py. Usage: pooled_critic.py FILE STEPS POOL D CSV..."""
import sys, numpy as np, torch
from windows import HORIZON as H, QUANTILES as N, windows, quantile_huber, plans
torch.manual_seed(0); np.random.seed(0); torch.set_num_threads(1)
steps = int(sys.argv[2]); pool = sys.argv[3]; d = int(sys.argv[4])
win, R, mu, sd = windows(sys.argv[1], normalise=True)
S = len(win)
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
net = Critic(); opt = torch.optim.Adam(net.parameters(), 1e-3)
for step in range(steps):
    b = torch.randint(0, S, (128,)); loss = quantile_huber(net(win[b]), R[b])
    opt.zero_grad(); loss.backward(); opt.step()
for name in sys.argv[5:]:
    x = plans(name, mu, sd)
    with torch.no_grad(): z = net(x) * 100
    print(f"{pool} d={d} {name.split('/')[-1]:24s} predicted CVaR_0.1 {z[:, :3].mean():7.1f}  mean {z.mean():6.1f}")
