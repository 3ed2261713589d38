"""Dense neural networks of [GROM] sec. 2.3 (ML) and 2.4 (POD-ML), in PyTorch.

The network maps the inputs ``x = (beta_d, beta_m, beta_p, p)`` (eq. 11) through ``ND``
hidden layers of ``LS`` sigmoid units (eq. 12) to a linear output layer: the full
displacement vector (ML) or the first l POD coefficients (POD-ML). Training: Adam
(learning rate 1e-3, TensorFlow's default), full batch, mean squared error (eqs. 13, 16),
a fixed number of epochs (1024 in the paper), Glorot-uniform weights and zero biases
(TensorFlow's Dense defaults), seeded.

Scaling (fitted on the training rows only): inputs are standardised per feature; outputs
have their training mean subtracted and are divided by one overall standard deviation, so
the loss is the paper's MSE up to a constant factor (``TrainSettings.output_scaling =
"per_output"`` standardises each output instead: the converged recipe, which also holds
back validation rows for early stopping; see :class:`TrainSettings`).

``BatchedMLP`` trains B independent networks at once (stacked weights, ``torch.bmm``):
POD-ML trains every basis size of a fold together. Member k has ``n_out[k]`` outputs; its
output layer is zero-padded to the largest size and masked in the loss, so its padding
never receives a gradient and stays zero, and Adam (elementwise) keeps the members
independent: a member trains exactly as the same network alone (tested).

Device (``TrainSettings.device``, config ``ml.device``): the scaled data and the batched
members are moved to the device once; the losses of every epoch stay there (the one value
that crosses to the host per epoch is early stopping's decision, a boolean); the trained
model comes back to the CPU, where it predicts (online times stay CPU times). On the CPU
the device path gives the same bytes as the code before it (compared when it was written,
docs/results.md); ``auto`` without a GPU is that path (tested). On a GPU the float32
matrix products run at PyTorch's default "highest" precision (no TF32), so the results
differ from the CPU's by summation order only (tested, where a GPU is present, to 1e-4).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import torch

from rombench.errors import ConfigError
from rombench.rom.selection import random_rows
from rombench.util.progress import progress


@dataclass(frozen=True)
class Architecture:
    width: int  # LS
    depth: int  # ND

    def __post_init__(self) -> None:
        if self.width < 1 or self.depth < 1:
            raise ValueError(f"network width and depth must be >= 1, got {self}")

    @property
    def name(self) -> str:
        return f"{self.width}x{self.depth}"


#: L-BFGS iterations per epoch (per call of its step, each with its own line searches).
LBFGS_ITERATIONS = 20


#: Where a network trains (config ``ml.device``).
DEVICES = ("cpu", "cuda", "auto")


def resolve_device(name: str) -> torch.device:
    """The torch device of ``ml.device``: ``cpu``; ``cuda`` (refused, naming the key, on a
    machine where ``torch.cuda.is_available()`` is False); ``auto``: cuda where available,
    else cpu."""
    if name not in DEVICES:
        raise ConfigError(f"ml.device: {name!r} is not one of {list(DEVICES)}")
    cuda = torch.cuda.is_available()
    if name == "cuda" and not cuda:
        raise ConfigError(
            "ml.device: cuda asked for, but torch.cuda.is_available() is False on this "
            "machine (no GPU, or a CPU build of torch); use cpu or auto"
        )
    return torch.device("cuda" if name == "cuda" or (name == "auto" and cuda) else "cpu")


def device_name(device: torch.device) -> str:
    """What a fold file and metrics.csv record: ``cpu``, or ``cuda:`` and the GPU's name."""
    if device.type == "cuda":
        return f"cuda:{torch.cuda.get_device_name(device)}"
    return device.type


@dataclass(frozen=True)
class TrainSettings:
    """The paper's recipe by default (1024 epochs of Adam at 1e-3, one output scale).

    The converged recipe (issue 16) adds: ``output_scaling="per_output"`` (each output
    standardised on its own, so POD-ML's small coefficients weigh as much as the first);
    ``validation_fraction`` of the training rows held back (seeded) and the weights of
    the epoch with the least validation loss kept, training stopping once ``patience``
    epochs have passed without a new least (per network: a batched member keeps its own
    best epoch); and a learning rate decaying geometrically from ``learning_rate`` to
    ``final_learning_rate`` over ``decay_epochs`` (``epochs`` when None) and held there
    up to the cap ``epochs`` (a fixed schedule, so batched members still train exactly as
    alone, and a network that stops before ``decay_epochs`` trains the same under any
    cap). ``optimizer="lbfgs"``: full-batch L-BFGS (PyTorch's, strong
    Wolfe line search) in place of Adam, an epoch being :data:`LBFGS_ITERATIONS`
    iterations (one iteration per call restarts its line search badly: measured, a
    40-point fit stalls at 0.95 of its initial loss, where 20 per call reach 1e-5), one
    network at a time (its line search and curvature pairs would couple batched
    members)."""

    epochs: int = 1024
    learning_rate: float = 1e-3
    seed: int = 0
    dtype: str = "float32"
    output_scaling: str = "global"  # or "per_output"
    validation_fraction: float = 0.0
    patience: int | None = None
    final_learning_rate: float | None = None
    decay_epochs: int | None = None
    optimizer: str = "adam"  # or "lbfgs"
    device: str = "cpu"  # or "cuda", "auto" (cuda where available): resolve_device

    def __post_init__(self) -> None:
        if self.device not in DEVICES:
            raise ValueError(f"device must be one of {DEVICES}, not {self.device!r}")
        if self.optimizer not in ("adam", "lbfgs"):
            raise ValueError(f"optimizer must be adam or lbfgs, not {self.optimizer!r}")
        if self.optimizer == "lbfgs" and self.final_learning_rate is not None:
            raise ValueError("final_learning_rate is Adam's schedule; L-BFGS takes none")
        if self.decay_epochs is not None and (
            self.final_learning_rate is None or not 1 <= self.decay_epochs <= self.epochs
        ):
            raise ValueError(
                f"decay_epochs ({self.decay_epochs}) needs a final_learning_rate and must "
                f"lie in [1, epochs = {self.epochs}]"
            )
        if self.output_scaling not in ("global", "per_output"):
            raise ValueError(
                f"output_scaling must be global or per_output, not {self.output_scaling!r}"
            )
        if not 0.0 <= self.validation_fraction < 1.0:
            raise ValueError(
                f"validation_fraction must be in [0, 1), got {self.validation_fraction}"
            )
        if self.patience is not None and self.validation_fraction == 0.0:
            raise ValueError("patience (early stopping) needs a validation_fraction > 0")

    @property
    def torch_dtype(self) -> torch.dtype:
        return {"float32": torch.float32, "float64": torch.float64}[self.dtype]


@dataclass(frozen=True)
class Scaler:
    """``(y - mean) / scale``; ``scale`` per feature (inputs) or one number (outputs)."""

    mean: np.ndarray
    scale: np.ndarray

    @classmethod
    def fit_inputs(cls, x: np.ndarray) -> Scaler:
        std = x.std(axis=0)
        return cls(x.mean(axis=0), np.where(std > 0, std, 1.0))

    @classmethod
    def fit_outputs(cls, y: np.ndarray, per_output: bool = False) -> Scaler:
        """Training mean off, then one overall standard deviation (the paper: the loss is
        its MSE up to a factor) or each output's own (outputs that do not vary keep 1)."""
        mean = y.mean(axis=0)
        if per_output:
            std = y.std(axis=0)
            return cls(mean, np.where(std > 1e-12 * max(std.max(), 1e-300), std, 1.0))
        std = float(np.sqrt(np.mean((y - mean) ** 2)))
        return cls(mean, np.array(std if std > 0 else 1.0))

    def transform(self, y: np.ndarray) -> np.ndarray:
        return (y - self.mean) / self.scale

    def inverse(self, z: np.ndarray) -> np.ndarray:
        return z * self.scale + self.mean


def _glorot(generator: torch.Generator, n_in: int, n_out: int, dtype) -> torch.Tensor:
    limit = np.sqrt(6.0 / (n_in + n_out))
    return (
        (torch.rand(n_in, n_out, generator=generator, dtype=torch.float64) * 2 - 1)
        .mul(limit)
        .to(dtype)
    )


def init_network(arch: Architecture, n_in: int, n_out: int, seed: int, dtype) -> list:
    """[(W, b), ...] of one network: W (fan_in, fan_out) Glorot-uniform, b = 0."""
    g = torch.Generator().manual_seed(seed)
    sizes = [n_in] + [arch.width] * arch.depth + [n_out]
    return [
        (_glorot(g, a, b, dtype), torch.zeros(b, dtype=dtype)) for a, b in itertools.pairwise(sizes)
    ]


class BatchedMLP(torch.nn.Module):
    """B independent MLPs with the same hidden architecture; member k has n_out[k] outputs."""

    def __init__(self, arch: Architecture, n_in: int, n_out: list[int], seeds: list[int], dtype):
        super().__init__()
        if len(n_out) != len(seeds):
            raise ValueError("one seed per member")
        n_max = max(n_out)
        members = [init_network(arch, n_in, n, s, dtype) for n, s in zip(n_out, seeds)]
        self.weights = torch.nn.ParameterList()
        self.biases = torch.nn.ParameterList()
        for layer in range(arch.depth + 1):
            W = [m[layer][0] for m in members]
            b = [m[layer][1] for m in members]
            if layer == arch.depth:  # zero-pad the output layer to n_max
                W = [torch.nn.functional.pad(w, (0, n_max - w.shape[1])) for w in W]
                b = [torch.nn.functional.pad(v, (0, n_max - v.shape[0])) for v in b]
            self.weights.append(torch.nn.Parameter(torch.stack(W)))
            self.biases.append(torch.nn.Parameter(torch.stack(b)[:, None, :]))
        mask = torch.zeros(len(n_out), 1, n_max, dtype=dtype)
        for k, n in enumerate(n_out):
            mask[k, :, :n] = 1.0
        self.register_buffer("mask", mask)
        self.register_buffer("n_out", torch.tensor(n_out, dtype=dtype))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """x (B, n, n_in) or (n, n_in) -> (B, n, n_max)."""
        h = x if x.dim() == 3 else x.expand(self.weights[0].shape[0], *x.shape)
        last = len(self.weights) - 1
        for i, (W, b) in enumerate(zip(self.weights, self.biases)):
            h = torch.baddbmm(b, h, W)
            if i < last:
                h = torch.sigmoid(h)
        return h

    def member_losses(self, x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
        """(B,) each member's MSE (mean over its samples and outputs)."""
        r = (self.forward(x) - y) * self.mask
        return r.pow(2).sum(dim=(1, 2)) / (x.shape[-2] * self.n_out)

    def loss(self, x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
        """Sum over members of each member's MSE."""
        return self.member_losses(x, y).sum()


@dataclass
class TrainedModel:
    """Trained batched networks with their scalers; ``predict`` returns unscaled outputs."""

    net: BatchedMLP
    x_scaler: Scaler
    y_scalers: list[Scaler]
    n_out: list[int]
    dtype: torch.dtype
    loss_history: np.ndarray  # (epochs run,) total training loss (scaled units)
    validation_history: np.ndarray | None = None  # (epochs run, B) per member, if any
    best_epoch: np.ndarray | None = None  # (B,) epoch whose weights each member kept
    trained_on: str = "cpu"  # device_name of the device it trained on; it predicts on the CPU

    def predict(self, x: np.ndarray, member: int = 0) -> np.ndarray:
        """Outputs of one member network: only its own weights are used (as if alone)."""
        n = self.n_out[member]
        h = torch.as_tensor(self.x_scaler.transform(x), dtype=self.dtype)
        last = len(self.net.weights) - 1
        with torch.no_grad():
            for i, (W, b) in enumerate(zip(self.net.weights, self.net.biases)):
                Wk, bk = (
                    (W[member], b[member]) if i < last else (W[member, :, :n], b[member, :, :n])
                )
                h = torch.addmm(bk, h, Wk)
                if i < last:
                    h = torch.sigmoid(h)
        return self.y_scalers[member].inverse(h.double().numpy())

    def predict_all(self, x: np.ndarray) -> list[np.ndarray]:
        """Outputs of every member at once (one batched forward pass)."""
        with torch.no_grad():
            z = self.net(torch.as_tensor(self.x_scaler.transform(x), dtype=self.dtype))
        return [
            s.inverse(z[k, :, :n].double().numpy())
            for k, (n, s) in enumerate(zip(self.n_out, self.y_scalers))
        ]


def train(
    x: np.ndarray,
    targets: list[np.ndarray],
    arch: Architecture,
    settings: TrainSettings,
    seeds: list[int] | None = None,
    scaled: bool = True,
    validation: np.ndarray | None = None,
) -> TrainedModel:
    """Train one network per target array (n, n_out_k) on the same inputs x (n, n_in).

    ``validation``: the positions (rows of ``x``) held back for early stopping, in place of
    a seeded random ``settings.validation_fraction`` of them (a grouped split holds back a
    group: rombench.rom.selection.validation_rows). ``scaled=False`` feeds the raw inputs
    and outputs (the stability study's comparison); the study always scales."""
    if not np.all(np.isfinite(x)) or not all(np.all(np.isfinite(t)) for t in targets):
        raise ValueError("training data contain NaN or inf")
    dtype = settings.torch_dtype
    seeds = [settings.seed] * len(targets) if seeds is None else seeds
    if validation is None and settings.validation_fraction > 0:
        validation = random_rows(x.shape[0], settings.validation_fraction, settings.seed)
    if validation is not None:
        validation = np.unique(np.asarray(validation, int))
        if settings.validation_fraction == 0 or not 1 <= validation.size < x.shape[0]:
            raise ValueError(
                f"validation rows: {validation.size} of {x.shape[0]} given, for a recipe with "
                f"validation_fraction {settings.validation_fraction}"
            )
        keep = np.setdiff1d(np.arange(x.shape[0]), validation)
        x_val, targets_val = x[validation], [t[validation] for t in targets]
        x, targets = x[keep], [t[keep] for t in targets]
    if scaled:
        per_output = settings.output_scaling == "per_output"
        x_scaler = Scaler.fit_inputs(x)
        y_scalers = [Scaler.fit_outputs(t, per_output) for t in targets]
    else:
        x_scaler = Scaler(np.zeros(x.shape[1]), np.ones(x.shape[1]))
        y_scalers = [Scaler(np.zeros(t.shape[1]), np.ones(1)) for t in targets]
    n_out = [t.shape[1] for t in targets]

    def tensors(x, targets):
        Y = np.zeros((len(targets), x.shape[0], max(n_out)))
        for k, (t, sc) in enumerate(zip(targets, y_scalers)):
            Y[k, :, : t.shape[1]] = sc.transform(t)
        xt = torch.as_tensor(x_scaler.transform(x), dtype=dtype, device=device)
        return xt.expand(len(targets), *xt.shape), torch.as_tensor(Y, dtype=dtype, device=device)

    device = resolve_device(settings.device)
    xb, yt = tensors(x, targets)
    net = BatchedMLP(arch, x.shape[1], n_out, seeds, dtype).to(device)
    if settings.optimizer == "lbfgs":
        if len(targets) > 1:
            raise ValueError("optimizer lbfgs trains one network at a time: one target array")
        opt = torch.optim.LBFGS(
            net.parameters(),
            lr=1.0,
            max_iter=LBFGS_ITERATIONS,
            history_size=50,
            line_search_fn="strong_wolfe",
            tolerance_grad=1e-14,
            tolerance_change=1e-16,
        )
    else:
        opt = torch.optim.Adam(net.parameters(), lr=settings.learning_rate)

    def closure():
        opt.zero_grad(set_to_none=True)
        loss = net.loss(xb, yt)
        loss.backward()
        return loss

    decay, decay_epochs = 1.0, settings.decay_epochs or settings.epochs
    if settings.final_learning_rate is not None:
        decay = (settings.final_learning_rate / settings.learning_rate) ** (1 / decay_epochs)
    history = torch.empty(settings.epochs, dtype=torch.float64, device=device)
    stopper = None if validation is None else _EarlyStopping(net, *tensors(x_val, targets_val))
    epoch = 0
    with progress(total=settings.epochs, desc=f"training {arch}", unit="epoch") as bar:
        for epoch in range(settings.epochs):
            loss = opt.step(closure)  # Adam: one step; L-BFGS: LBFGS_ITERATIONS iterations
            if epoch < decay_epochs:
                for group in opt.param_groups:
                    group["lr"] *= decay
            history[epoch] = loss.detach()
            bar.update()
            if stopper is not None and stopper.update(epoch, settings.patience):
                break
    history = history[: epoch + 1].cpu().numpy()
    if not np.all(np.isfinite(history)):
        raise FloatingPointError("training loss became non-finite")
    if stopper is None:
        return TrainedModel(
            net.cpu(), x_scaler, y_scalers, n_out, dtype, history, trained_on=device_name(device)
        )
    stopper.restore()
    return TrainedModel(
        net.cpu(),
        x_scaler,
        y_scalers,
        n_out,
        dtype,
        history,
        *stopper.history(),
        trained_on=device_name(device),
    )


class _EarlyStopping:
    """Each member's validation MSE after every epoch, and its weights at its least one,
    kept on the network's device."""

    def __init__(self, net: BatchedMLP, x_val: torch.Tensor, y_val: torch.Tensor) -> None:
        self.net, self.x, self.y = net, x_val, y_val
        B, device = net.mask.shape[0], net.mask.device
        self.best = torch.full((B,), torch.inf, dtype=torch.float64, device=device)
        self.best_epoch = torch.zeros(B, dtype=torch.int64, device=device)
        self.saved = [p.detach().clone() for p in net.parameters()]
        self._history: list[torch.Tensor] = []

    def update(self, epoch: int, patience: int | None) -> bool:
        """Record this epoch; True when every member has waited ``patience`` epochs
        (never with ``patience=None``: then the least epoch is kept, training runs on)."""
        with torch.no_grad():
            loss = self.net.member_losses(self.x, self.y).double().clone()
            self._history.append(loss)
            better = loss < self.best
            self.best = torch.where(better, loss, self.best)
            self.best_epoch = torch.where(better, epoch, self.best_epoch)
            for saved, p in zip(self.saved, self.net.parameters()):
                keep = better.view(-1, *([1] * (p.dim() - 1)))
                saved.copy_(torch.where(keep, p.detach(), saved))
        if patience is None:
            return False
        return bool(torch.all(epoch - self.best_epoch >= patience))  # the host's one sync

    def restore(self) -> None:
        with torch.no_grad():
            for saved, p in zip(self.saved, self.net.parameters()):
                p.copy_(saved)

    def history(self) -> tuple[np.ndarray, np.ndarray]:
        """(epochs, B) validation losses and (B,) the epoch whose weights each member kept."""
        return torch.stack(self._history).cpu().numpy(), self.best_epoch.cpu().numpy()
