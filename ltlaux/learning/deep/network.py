"""The task-conditioned Q-network: ``Q(observation features, automaton state) -> |A| values``.

The automaton state (one of the merged non-terminal states of every task, see
:class:`ltlaux.learning.states.TaskStates`) enters in one of two ways:

- ``heads=False`` (``DeepConfig(head="embedding")``): a learned embedding added to the
  first layer, which is exactly a linear layer over ``[features, one-hot(state)]``;
- ``heads=True`` (``head="state"``): the layers read the observation alone and the last one
  has ``|A|`` outputs per automaton state, so one forward pass values every state
  (:meth:`QNetwork.all_states`), as reward machines' QRM keeps one Q-function per state,
  here with a shared torso.

Initialisation draws from a ``torch.Generator`` seeded by the caller (no global state).

>>> import torch
>>> net = QNetwork(feature_dim=3, num_states=2, num_actions=4, hidden=(8,), seed=0)
>>> net(torch.zeros(5, 3), torch.tensor([0, 1, 0, 1, 1])).shape
torch.Size([5, 4])
>>> QNetwork(3, 2, 4, hidden=(8,), seed=0, heads=True).all_states(torch.zeros(5, 3)).shape
torch.Size([5, 2, 4])
"""

from __future__ import annotations

import math
from typing import Any

import torch
from torch import nn

__all__ = ["QNetwork", "Adam", "ChannelsFirst", "SplitInputs", "resolve_device"]


def resolve_device(device: str) -> torch.device:
    """``"auto"``: CUDA where torch sees a GPU, else the CPU; ``"cpu"``, ``"cuda"`` (or
    ``"cuda:1"``) as given.

    >>> resolve_device("cpu")
    device(type='cpu')
    >>> str(resolve_device("auto")) in ("cpu", "cuda")
    True
    """
    if device == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if str(device).startswith("cuda") and not torch.cuda.is_available():
        from ltlaux.errors import ConfigError

        raise ConfigError(f"expected a CUDA device torch can use for device={device!r}, got none (this torch build "
                          "or machine has no GPU; use device='auto' or 'cpu')")
    if device == "mps" and not (getattr(torch.backends, "mps", None) and torch.backends.mps.is_available()):
        from ltlaux.errors import ConfigError

        raise ConfigError("expected an Apple GPU for device='mps', got none; use device='auto' or 'cpu'")
    return torch.device(device)


class ChannelsFirst(nn.Module):
    """``(N, H, W, C) -> (N, C, H, W)``: Gymnasium's images into torch's convolutions.

    >>> ChannelsFirst()(torch.zeros(2, 7, 5, 3)).shape
    torch.Size([2, 3, 7, 5])
    """

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """The permuted view."""
        return x.permute(0, 3, 1, 2)


class SplitInputs(nn.Module):
    """Splits ``(N, sum of widths)`` into the entries of a ``Dict`` observation, reshapes
    each to its shape, runs its module (``None``: flattened as it is) and concatenates.

    >>> m = SplitInputs([None, nn.Linear(2, 1)], [(3,), (2,)]); m(torch.zeros(4, 5)).shape
    torch.Size([4, 4])
    """

    def __init__(self, modules: list[nn.Module | None], shapes: list[tuple[int, ...]]) -> None:
        super().__init__()
        self.parts = nn.ModuleList([m if m is not None else nn.Flatten() for m in modules])
        self.shapes = [tuple(s) for s in shapes]
        self.widths = [int(math.prod(s)) for s in self.shapes]

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Each entry through its module, concatenated."""
        chunks = torch.split(x, self.widths, dim=1)
        return torch.cat([m(c.reshape(-1, *s)).flatten(1) for m, c, s in zip(self.parts, chunks, self.shapes)], dim=1)


class QNetwork(nn.Module):
    """An MLP over ``[features, one-hot(state)]`` with ReLU hidden layers, after an optional
    feature ``extractor`` (the CNN of an image observation) that learns with it.

    >>> a = QNetwork(2, 3, 4, hidden=(16, 16), seed=7); b = QNetwork(2, 3, 4, hidden=(16, 16), seed=7)
    >>> all(torch.equal(x, y) for x, y in zip(a.state_dict().values(), b.state_dict().values()))
    True
    >>> from ltlaux.learning.deep.features import Image
    >>> cnn = QNetwork(Image((5, 5, 3)).dim, 2, 3, hidden=(8,), seed=0, extractor=Image((5, 5, 3)).module)
    >>> cnn(torch.zeros(4, 5, 5, 3), torch.tensor([0, 1, 0, 1])).shape
    torch.Size([4, 3])

    With ``heads=True`` there is no state embedding; the output layer has ``num_states x
    num_actions`` units and ``forward`` reads each row's state's block of them.
    """

    def __init__(self, feature_dim: int, num_states: int, num_actions: int, hidden: tuple[int, ...] = (256, 256),
                 seed: int = 0, sparse: bool = False, extractor: Any = None, heads: bool = False) -> None:
        super().__init__()
        self.heads = bool(heads)
        self.num_states, self.num_actions = max(int(num_states), 1), int(num_actions)
        g = torch.Generator().manual_seed(int(seed))
        width = hidden[0]
        #: ``extractor(generator)`` makes the module before the first layer (``None``: none)
        made = extractor(g) if extractor is not None else None
        self.extractor: nn.Module | None = made
        #: ``sparse``: the input is the positions of the ones of a one-hot feature
        #: vector, ``(N, k)`` long, looked up (the same function as the dense layer)
        self.sparse = bool(sparse)
        self.obs_in: nn.Module = nn.Embedding(feature_dim, width) if sparse else nn.Linear(feature_dim, width)
        if sparse:
            self.obs_bias = nn.Parameter(torch.zeros(width))
        self.state_in: nn.Embedding | None = None if self.heads else nn.Embedding(self.num_states, width)
        layers: list[nn.Module] = []
        for a, b in zip(hidden[:-1], hidden[1:]):
            layers += [nn.ReLU(), nn.Linear(a, b)]
        layers += [nn.ReLU(), nn.Linear(hidden[-1], num_actions * (self.num_states if self.heads else 1))]
        self.body = nn.Sequential(*layers)
        # PyTorch's default Linear initialisation, drawn from our generator; the
        # embedding is the one-hot block of the first layer, so the same bound
        fan_in = feature_dim + (0 if self.heads else self.num_states)
        bound = 1.0 / math.sqrt(fan_in)
        with torch.no_grad():
            w = torch.empty(width, feature_dim).uniform_(-bound, bound, generator=g)   # the dense layout
            self.obs_in.weight.copy_(w.T if sparse else w)
            (self.obs_bias if sparse else self.obs_in.bias).uniform_(-bound, bound, generator=g)
            if self.state_in is not None:
                self.state_in.weight.uniform_(-bound, bound, generator=g)
            for m in self.body:
                if isinstance(m, nn.Linear):
                    b = 1.0 / math.sqrt(m.in_features)
                    m.weight.uniform_(-b, b, generator=g)
                    m.bias.uniform_(-b, b, generator=g)

    def forward(self, features: torch.Tensor, states: torch.Tensor) -> torch.Tensor:
        """Q-values ``(N, A)`` of ``features (N, F)`` (or ``(N, k)`` positions when sparse)
        in automaton ``states (N,)`` (long).

        >>> dense = QNetwork(4, 1, 2, hidden=(3,), seed=1); sparse = QNetwork(4, 1, 2, hidden=(3,), seed=1, sparse=True)
        >>> x = torch.tensor([[0.0, 0.0, 1.0, 0.0]]); u = torch.tensor([0])
        >>> torch.allclose(dense(x, u), sparse(torch.tensor([[2]]), u))
        True
        """
        h = self._first(features)
        if self.state_in is None:
            out = self.body(h).view(-1, self.num_states, self.num_actions)
            return out[torch.arange(out.shape[0], device=out.device), states]
        return self.body(h + self.state_in(states))

    def all_states(self, features: torch.Tensor) -> torch.Tensor:
        """Q-values ``(N, U, A)`` of every automaton state (``heads=True`` only): one pass.

        >>> net = QNetwork(2, 3, 4, hidden=(5,), seed=0, heads=True); x = torch.ones(2, 2)
        >>> torch.equal(net.all_states(x)[:, 2], net(x, torch.tensor([2, 2])))
        True
        """
        if self.state_in is not None:
            from ltlaux.errors import ConfigError

            raise ConfigError("expected a network with one head per automaton state (heads=True), got heads=False")
        return self.body(self._first(features)).view(-1, self.num_states, self.num_actions)

    def _first(self, features: torch.Tensor) -> torch.Tensor:
        """The first layer's pre-activation of the observation."""
        if self.sparse:
            return self.obs_in(features).sum(dim=1) + self.obs_bias
        if self.extractor is not None:
            return self.obs_in(self.extractor(features))
        return self.obs_in(features)


class Adam:
    """Adam (Kingma and Ba; the update of ``torch.optim.Adam`` without weight decay or
    AMSGrad), written out so that importing it does not load ``torch._dynamo`` (which
    ``torch.optim`` does on first use, seconds of start-up on a busy CPU).

    >>> p = torch.nn.Parameter(torch.tensor([1.0])); opt = Adam([p], lr=0.1)
    >>> (p ** 2).sum().backward(); opt.step(); round(float(p.detach()), 4)
    0.9
    >>> again = Adam([torch.nn.Parameter(torch.tensor([0.9]))], lr=0.1); again.load_state_dict(opt.state_dict())
    >>> again.t, torch.equal(again.m[0], opt.m[0])
    (1, True)
    """

    def __init__(self, params: list[torch.nn.Parameter] | object, lr: float = 1e-3, betas: tuple[float, float] = (0.9, 0.999),
                 eps: float = 1e-8) -> None:
        self.params = list(params)  # type: ignore[call-overload]
        self.lr, self.betas, self.eps = float(lr), (float(betas[0]), float(betas[1])), float(eps)
        self.m = [torch.zeros_like(p) for p in self.params]
        self.v = [torch.zeros_like(p) for p in self.params]
        self.t = 0

    def zero_grad(self) -> None:
        """Drop the gradients."""
        for p in self.params:
            p.grad = None

    @torch.no_grad()
    def step(self) -> None:
        """One Adam step on every parameter that has a gradient."""
        self.t += 1
        b1, b2 = self.betas
        c1, c2 = 1.0 - b1 ** self.t, 1.0 - b2 ** self.t
        live = [(p, m, v) for p, m, v in zip(self.params, self.m, self.v) if p.grad is not None]
        if not live:
            return
        ps, ms, vs = (list(x) for x in zip(*live))
        gs = [p.grad for p in ps]
        # the same update as one loop per parameter, one multi-tensor call per operation
        torch._foreach_mul_(ms, b1)
        torch._foreach_add_(ms, gs, alpha=1.0 - b1)
        torch._foreach_mul_(vs, b2)
        torch._foreach_addcmul_(vs, gs, gs, value=1.0 - b2)
        denom = torch._foreach_sqrt(vs)
        torch._foreach_div_(denom, math.sqrt(c2))
        torch._foreach_add_(denom, self.eps)
        torch._foreach_addcdiv_(ps, ms, denom, value=-self.lr / c1)

    def state_dict(self) -> dict[str, object]:
        """Moments and step count (tensors copied)."""
        return {"m": [x.clone() for x in self.m], "v": [x.clone() for x in self.v], "t": self.t}

    def load_state_dict(self, state: dict[str, object]) -> None:
        """Restore :meth:`state_dict` output."""
        for dst, src in zip(self.m, state["m"]):  # type: ignore[call-overload]
            dst.copy_(src)
        for dst, src in zip(self.v, state["v"]):  # type: ignore[call-overload]
            dst.copy_(src)
        self.t = int(state["t"])  # type: ignore[call-overload]
