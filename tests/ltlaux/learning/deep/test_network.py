"""The network's pieces against torch's own: Adam (differential), the state embedding as a linear layer."""

from __future__ import annotations

import torch

from ltlaux.learning.deep.network import Adam, QNetwork

torch.set_num_threads(1)


def test_adam_is_torch_optim_adam() -> None:
    torch.manual_seed(0)
    ours = torch.nn.Sequential(torch.nn.Linear(5, 16), torch.nn.ReLU(), torch.nn.Linear(16, 3))
    ref = torch.nn.Sequential(torch.nn.Linear(5, 16), torch.nn.ReLU(), torch.nn.Linear(16, 3))
    ref.load_state_dict(ours.state_dict())
    ours[2].bias.requires_grad_(False)              # a parameter without a gradient is skipped by both
    ref[2].bias.requires_grad_(False)
    a = Adam(ours.parameters(), lr=1e-2, betas=(0.8, 0.99), eps=1e-6)
    b = torch.optim.Adam([p for p in ref.parameters() if p.requires_grad], lr=1e-2, betas=(0.8, 0.99), eps=1e-6)
    x = torch.randn(32, 5)
    for _ in range(60):
        for net, opt in ((ours, a), (ref, b)):
            opt.zero_grad()
            (net(x) ** 2).sum().backward()
            opt.step()
    assert all(torch.allclose(p, q, atol=1e-6) for p, q in zip(ours.parameters(), ref.parameters()))
    assert not torch.equal(ours[0].weight, torch.nn.Sequential(torch.nn.Linear(5, 16))[0].weight)


def test_the_state_embedding_is_a_linear_layer_over_the_one_hot_state() -> None:
    net = QNetwork(feature_dim=3, num_states=4, num_actions=2, hidden=(5,), seed=3)
    x, u = torch.randn(6, 3), torch.tensor([0, 1, 2, 3, 1, 0])
    first = torch.cat([net.obs_in.weight, net.state_in.weight.T], dim=1)        # (width, F + U)
    h = torch.cat([x, torch.nn.functional.one_hot(u, 4).float()], dim=1) @ first.T + net.obs_in.bias
    assert torch.allclose(net(x, u), net.body(h), atol=1e-6)
