"""Shared by the session-32 cross-checks (not project code): a PointMass file's 33-frame windows
of (x, y) — frames past an episode's end repeat its last state, as rsd's WindowSampler does — with
each window's discounted return-to-go (γ = 0.99) / 100, the quantile Huber loss, and plan CSVs."""
import h5py, numpy as np, torch

HORIZON, QUANTILES, KAPPA = 32, 32, 0.02
TAU = (torch.arange(QUANTILES) + 0.5) / QUANTILES


def windows(path, normalise):
    """(windows [S, H+1, 2], returns [S], mean, std); positions standardised when `normalise`."""
    f = h5py.File(path, "r")
    obs, rew = f["observations"][:, :2], f["rewards"][:]
    mu, sd = (obs.mean(0), obs.std(0)) if normalise else (np.zeros(2), np.ones(2))
    ends = np.where((f["terminals"][:] > 0) | (f["timeouts"][:] > 0))[0]
    S = len(obs); last = np.empty(S, int); rtg = np.empty(S)
    for b, e in zip(np.r_[0, ends[:-1] + 1], ends + 1):
        last[b:e] = e - 1; g = 0.0
        for i in range(e - 1, b - 1, -1): g = rew[i] + 0.99 * g; rtg[i] = g
    idx = np.minimum(np.arange(S)[:, None] + np.arange(HORIZON + 1)[None], last[:, None])
    win = torch.tensor(((obs[idx] - mu) / sd).astype(np.float32).tolist())
    return win, torch.tensor((rtg / 100.0).tolist(), dtype=torch.float32), mu, sd


def quantile_huber(z, returns):
    """Mean over batch and quantiles of |τ − 1{u < 0}|·Huber_κ(u), u = R − z (z [B, N] sorted)."""
    u = returns[:, None] - z
    hub = torch.where(u.abs() <= KAPPA, 0.5 * u * u / KAPPA, u.abs() - 0.5 * KAPPA)
    return ((TAU - (u < 0).float()).abs() * hub).mean()


def plans(csv, mu, sd):
    """The plans of an `rsd plan --score` CSV (plan,frame,s0,…) as [P, H+1, 2], standardised like the windows."""
    a = np.loadtxt(csv, delimiter=",", skiprows=1)
    p = np.stack([a[a[:, 0] == k][:, 2:4] for k in np.unique(a[:, 0])])
    return torch.tensor(((p - mu) / sd).astype(np.float32).tolist())
