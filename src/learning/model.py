"""The action-conditional predictive model (book chapter "The predictive model and training").

Paper, Fig. 2: each image o_t (3 x 256) goes through a Conv1D encoder to a 3-d code c_t;
[c_t, a_t] enters an LSTM cell whose 3-d hidden state carries over time; after the n - 1
input pairs, the final hidden state z is decoded by a ConvTranspose1D decoder (a mirror
of the encoder) into the predicted image, compared with o_n by MSE.

The paper gives no layer sizes; ours are in :class:`ModelConfig` (all small: 18,302 weights).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import torch
from torch import nn

from ..world.camera import RESOLUTION

TARGETS = ("next", "delta")
"""What the decoder predicts: the next image o_n, or the change o_n - o_{n-1}."""


@dataclass
class ModelConfig:
    """Every architectural choice, with our defaults (the paper fixes only the 3-d code,
    the 3-d LSTM state, the 3 x 256 images, 2-d actions and n = 15)."""

    code_dim: int = 3
    """size of the encoder's code c_t (paper: 3)"""
    state_dim: int = 3
    """size of the LSTM hidden state z (paper: 3)"""
    action_dim: int = 2
    """(v, w), scaled to [-1, 1]"""
    extra_dim: int = 0
    """extra inputs per step beside the action (the ladder's privileged inputs: a stop flag,
    the pose); 0 in every label-free model"""
    head: int = 0
    """hidden units of a two-layer MLP between the LSTM state z and the decoder (0: none, the
    decoder reads z itself)"""
    change_head: bool = False
    """a linear head on z that predicts whether o_n differs from o_{n-1} (a logit)"""
    skip: bool = False
    """the decoder also sees the last input image o_{n-1}: a two-layer convolution of
    [decoded image, o_{n-1}] predicts the change, added to o_{n-1} (a U-Net-like skip, so
    the decoder need not rebuild o_{n-1} from the state to move its edges)"""
    channels: tuple[int, ...] = (16, 32, 32)
    """conv channels per encoder layer; the decoder mirrors them"""
    kernels: tuple[int, ...] = (8, 8, 4)
    """kernel size per encoder layer"""
    strides: tuple[int, ...] = (4, 4, 4)
    """stride per encoder layer: 256 -> 64 -> 16 -> 4 pixels"""
    resolution: int = RESOLUTION
    """pixels per image"""
    target: str = "next"
    """what the decoder predicts: 'next', the image o_n (sigmoid output in [0, 1]), or 'delta',
    the change o_n - o_{n-1} (tanh output in [-1, 1])"""

    def __post_init__(self):
        self.channels, self.kernels, self.strides = tuple(self.channels), tuple(self.kernels), tuple(self.strides)

    @property
    def flat(self) -> int:
        length = self.resolution
        for s in self.strides:
            length //= s
        return self.channels[-1] * length

    def to_dict(self) -> dict:
        return asdict(self)


def _padding(k: int, s: int) -> int:
    return (k - s) // 2  # with this, each layer divides the length exactly by s


class Encoder(nn.Module):
    """(B, 3, 256) image -> (B, code_dim) code."""

    def __init__(self, cfg: ModelConfig):
        super().__init__()
        layers, c_in = [], 3
        for c, k, s in zip(cfg.channels, cfg.kernels, cfg.strides):
            layers += [nn.Conv1d(c_in, c, k, s, _padding(k, s)), nn.ELU()]
            c_in = c
        self.conv = nn.Sequential(*layers)
        self.fc = nn.Linear(cfg.flat, cfg.code_dim)

    def forward(self, x):  # x: (B, 3, R)
        return self.fc(self.conv(x).flatten(1))  # (B, C_last, R / prod(strides)) -> (B, code_dim)


class Decoder(nn.Module):
    """(B, state_dim) state -> (B, 3, 256) image; the mirror of :class:`Encoder`."""

    def __init__(self, cfg: ModelConfig):
        super().__init__()
        self.shape = (cfg.channels[-1], cfg.flat // cfg.channels[-1])
        self.fc = nn.Linear(cfg.head or cfg.state_dim, cfg.flat)
        layers = []
        outs = list(cfg.channels[-2::-1]) + [3]
        c_in = cfg.channels[-1]
        for i, (c, k, s) in enumerate(zip(outs, cfg.kernels[::-1], cfg.strides[::-1])):
            layers.append(nn.ConvTranspose1d(c_in, c, k, s, _padding(k, s)))
            if i < len(outs) - 1:
                layers.append(nn.ELU())
            c_in = c
        self.deconv = nn.Sequential(*layers)
        self.squash = torch.sigmoid if cfg.target == "next" else torch.tanh

    def forward(self, z):  # z: (B, state_dim), or (B, head) after an MLP head
        h = nn.functional.elu(self.fc(z)).view(-1, *self.shape)  # (B, C_last, L)
        return self.squash(self.deconv(h))  # (B, 3, R)


class PredictiveModel(nn.Module):
    """Encoder -> LSTM(code + action [+ extra inputs]) -> [MLP head] -> decoder (see the module
    docstring); optionally a change head on the state."""

    def __init__(self, cfg: ModelConfig | None = None):
        super().__init__()
        self.cfg = cfg or ModelConfig()
        c = self.cfg
        self.encoder = Encoder(c)
        self.lstm = nn.LSTM(c.code_dim + c.action_dim + c.extra_dim, c.state_dim, batch_first=True)
        self.decoder = Decoder(c)
        # created after the others, so that a model without them starts from the same weights
        self.mlp = nn.Sequential(nn.Linear(c.state_dim, c.head), nn.ELU(), nn.Linear(c.head, c.head), nn.ELU()) if c.head else None
        self.change = nn.Linear(c.state_dim, 1) if c.change_head else None
        self.skip = nn.Sequential(nn.Conv1d(6, 16, 9, padding=4), nn.ELU(), nn.Conv1d(16, 3, 9, padding=4),
                                  nn.Tanh()) if c.skip else None

    def state(self, codes, inputs):
        """Final LSTM hidden state z (B, state_dim) from codes (B, L, code) and the per-step
        inputs (B, L, action_dim + extra_dim): the scaled action, then any extra inputs."""
        _, (h, _) = self.lstm(torch.cat([codes, inputs], dim=-1))  # h: (1, B, state_dim)
        return h[0]

    def decode(self, z, last=None):
        """The predicted image (B, 3, R) from states z (B, state_dim), through the MLP head if
        any; with the skip, ``last`` (B, 3, R) is o_{n-1} and the prediction is o_{n-1} + change."""
        image = self.decoder(z if self.mlp is None else self.mlp(z))  # (B, 3, R)
        if self.skip is None:
            return image
        return last + self.skip(torch.cat([image, last], dim=1))  # (B, 6, R) -> change (B, 3, R)

    def forward(self, frames, inputs):
        """Naive form: frames (B, L, 3, R) and inputs (B, L, 2 + extra) -> prediction (B, 3, R), z (B, state)."""
        B, L = frames.shape[:2]
        codes = self.encoder(frames.reshape(B * L, *frames.shape[2:])).view(B, L, -1)  # (B, L, code)
        z = self.state(codes, inputs)
        return self.decode(z, frames[:, -1]), z

    def n_parameters(self) -> int:
        return sum(p.numel() for p in self.parameters())


__all__ = ["ModelConfig", "PredictiveModel", "Encoder", "Decoder", "TARGETS"]
