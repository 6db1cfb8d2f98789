"""Cross-check (not project code): can a plain MLP quantile critic on clean data windows of this
file tell a fast crossing from a detour? Same data, horizon 32, 32 quantiles, quantile Huber.
Usage: mlp_critic.py FILE STEPS CSV…"""
import sys, numpy as np, torch
from windows import HORIZON, QUANTILES, windows, quantile_huber, plans
torch.manual_seed(0); np.random.seed(0); torch.set_num_threads(1)
steps = int(sys.argv[2])
win, R, mu, sd = windows(sys.argv[1], normalise=False)
win = win.reshape(len(win), -1)
net = torch.nn.Sequential(torch.nn.Linear(2 * (HORIZON + 1), 256), torch.nn.Mish(), torch.nn.Linear(256, 256),
                          torch.nn.Mish(), torch.nn.Linear(256, QUANTILES))
opt = torch.optim.Adam(net.parameters(), 1e-3)
for step in range(steps):
    b = torch.randint(0, len(win), (128,))
    loss = quantile_huber(net(win[b]).sort(-1).values, R[b])
    opt.zero_grad(); loss.backward(); opt.step()
for name in sys.argv[3:]:
    x = plans(name, mu, sd)
    with torch.no_grad(): z = net(x.reshape(len(x), -1)).sort(-1).values * 100
    print(f"{name.split('/')[-1]:28s} predicted CVaR_0.1 {z[:, :3].mean().item():7.1f}  mean {z.mean().item():7.1f}")
