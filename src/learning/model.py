"""The action-conditional predictive model (book chapter "The predictive model and training").

Paper, Fig. 2: each image o_t (3 x 256) goes through a Conv1D encoder to a 3-d code c_t;
[c_t, a_t] enters an LSTM cell whose 3-d hidden state carries over time; after the n - 1
input pairs, the final hidden state z is decoded by a ConvTranspose1D decoder (a mirror
of the encoder) into the predicted image, compared with o_n by MSE.

The paper gives no layer sizes; ours are in :class:`ModelConfig` (all small: 18,302 weights).

The *warp decoder* (``decoder="warp"``, issue 17) is a body that can place an edge to a pixel:
its deconvolution outputs a displacement field and a colour residual, and the prediction is
o_{n-1} resampled by the field (:func:`warp_image`) plus the residual. A forward move shifts
edges by a pixel or so, which a painting decoder cannot place from a small state and a warp
can.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import torch
from torch import nn

from ..errors import InputError
from ..world.camera import RESOLUTION

TARGETS = ("next", "delta")
"""What the decoder predicts: the next image o_n, or the change o_n - o_{n-1}."""
DECODERS = ("paint", "warp")
"""How the decoder makes its image: ``paint`` (the paper's: a deconvolution paints it from the
state) or ``warp`` (the state gives a displacement field that moves o_{n-1}, plus a colour
residual; :func:`warp_image`)."""
WARP_RANGE = {"narrow": 16.0, "panoramic": 72.0}
"""Default largest displacement (px) of the warp decoder's field: 16 px for a camera narrower
than 360 degrees (a 5 px move shifts a near edge by a few pixels), 72 px for the panoramic one
(a turn of up to pi/2 rolls its image by up to 64 px)."""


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
    decoder: str = "paint"
    """'paint' (the paper's deconvolution) or 'warp' (a displacement field that resamples
    o_{n-1}, plus a colour residual; see :func:`warp_image`)"""
    warp_range: float = WARP_RANGE["narrow"]
    """largest displacement (px) of the warp decoder's field"""
    circular: bool = False
    """the warp resamples around the image's ends (a panoramic camera) instead of clamping
    at its edges"""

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
    """(B, state_dim) state -> (B, 3, 256) image; the mirror of :class:`Encoder`. With
    ``out_channels`` other than 3 and ``squash=False`` it is the warp decoder's trunk: raw
    (B, out_channels, 256) maps."""

    def __init__(self, cfg: ModelConfig, out_channels: int = 3, squash: bool = True):
        super().__init__()
        self.shape = (cfg.channels[-1], cfg.flat // cfg.channels[-1])
        self.fc = nn.Linear(cfg.head or cfg.state_dim, cfg.flat)
        layers = []
        outs = list(cfg.channels[-2::-1]) + [out_channels]
        c_in = cfg.channels[-1]
        for i, (c, k, s) in enumerate(zip(outs, cfg.kernels[::-1], cfg.strides[::-1])):
            layers.append(nn.ConvTranspose1d(c_in, c, k, s, _padding(k, s)))
            if i < len(outs) - 1:
                layers.append(nn.ELU())
            c_in = c
        self.deconv = nn.Sequential(*layers)
        self.squash = (torch.sigmoid if cfg.target == "next" else torch.tanh) if squash else _unchanged

    def forward(self, z):  # z: (B, state_dim), or (B, head) after an MLP head
        h = nn.functional.elu(self.fc(z)).view(-1, *self.shape)  # (B, C_last, L)
        return self.squash(self.deconv(h))  # (B, out_channels, R)


def _unchanged(x):
    """The warp decoder's trunk outputs a raw field (no squashing); a named function, not a
    lambda, so that a model pickles (a worker process sends its trained model back)."""
    return x


def warp_image(image, field, circular: bool):
    """Resample ``image`` (B, C, R) by a 1-D displacement ``field`` (B, R) in pixels, with
    linear interpolation:

        out[:, :, i] = (1 - f) image[:, :, j] + f image[:, :, j + 1],  j = floor(i + d_i),  f = i + d_i - j,

    so pixel i shows what o_{n-1} showed at i + d_i. ``circular``: positions wrap around the
    image (a panoramic camera, where pixel R - 1 neighbours pixel 0); else they are clamped to
    [0, R - 1] (the edges of a narrower view repeat). A field of integers is an exact shift:
    ``d = -k`` everywhere reproduces ``torch.roll(image, k, -1)`` when circular.
    """
    B, C, R = image.shape
    pos = torch.arange(R, device=image.device, dtype=image.dtype)[None, :] + field  # (B, R)
    if not circular:
        pos = pos.clamp(0.0, R - 1.0)
    left = torch.floor(pos)
    frac = (pos - left)[:, None, :]  # (B, 1, R): the weight of the right neighbour
    left = left.long()
    if circular:
        left, right = left % R, (left + 1) % R
    else:
        right = (left + 1).clamp(max=R - 1)
    gather = lambda idx: image.gather(2, idx[:, None, :].expand(B, C, R))  # noqa: E731  (B, C, R)
    return (1.0 - frac) * gather(left) + frac * gather(right)


class WarpDecoder(nn.Module):
    """The warp decoder: from the state, a displacement field d (B, R), bounded by
    ``warp_range`` through a tanh, and a colour residual r (B, 3, R) in [-1, 1] (tanh); the
    prediction is warp(o_{n-1}, d) + r (:func:`warp_image`). The trunk is the paint decoder's
    deconvolution with four output maps."""

    def __init__(self, cfg: ModelConfig):
        super().__init__()
        self.trunk = Decoder(cfg, out_channels=4, squash=False)
        self.range, self.circular = float(cfg.warp_range), bool(cfg.circular)

    def parts(self, z, last):
        """``(field (B, R), residual (B, 3, R), warped o_{n-1} (B, 3, R))`` from states z and o_{n-1}."""
        maps = self.trunk(z)  # (B, 4, R): the field's map, then three colour maps
        field = self.range * torch.tanh(maps[:, 0])  # (B, R)
        residual = torch.tanh(maps[:, 1:])  # (B, 3, R)
        return field, residual, warp_image(last, field, self.circular)

    def forward(self, z, last):
        field, residual, warped = self.parts(z, last)
        return warped + residual  # (B, 3, R)


class PredictiveModel(nn.Module):
    """Encoder -> LSTM(code + action [+ extra inputs]) -> [MLP head] -> decoder (see the module
    docstring); optionally a change head on the state."""

    def __init__(self, cfg: ModelConfig | None = None):
        super().__init__()
        self.cfg = cfg or ModelConfig()
        c = self.cfg
        self.encoder = Encoder(c)
        if c.decoder not in DECODERS:
            raise InputError(f"unknown decoder {c.decoder!r}; choose one of: {', '.join(DECODERS)}")
        if c.decoder == "warp" and (c.target != "next" or c.skip):
            raise InputError("the warp decoder predicts o_n from o_{n-1} itself: use it with target 'next' and no skip")
        if c.decoder == "warp" and not c.warp_range > 0:
            raise InputError(f"warp_range must be a positive number of pixels, got {c.warp_range!r}")
        self.lstm = nn.LSTM(c.code_dim + c.action_dim + c.extra_dim, c.state_dim, batch_first=True)
        self.decoder = WarpDecoder(c) if c.decoder == "warp" else Decoder(c)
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
        any; with the skip, ``last`` (B, 3, R) is o_{n-1} and the prediction is o_{n-1} + change;
        with the warp decoder it is o_{n-1} warped by the state's field, plus its residual."""
        h = z if self.mlp is None else self.mlp(z)
        if self.cfg.decoder == "warp":
            return self.decoder(h, last)  # (B, 3, R)
        image = self.decoder(h)  # (B, 3, R)
        if self.skip is None:
            return image
        return last + self.skip(torch.cat([image, last], dim=1))  # (B, 6, R) -> change (B, 3, R)

    def warp_parts(self, z, last):
        """The warp decoder's field (B, R), residual (B, 3, R) and warped o_{n-1} (B, 3, R)."""
        if self.cfg.decoder != "warp":
            raise InputError("warp_parts needs a model with the warp decoder")
        return self.decoder.parts(z if self.mlp is None else self.mlp(z), last)

    def forward(self, frames, inputs):
        """Naive form: frames (B, L, 3, R) and inputs (B, L, 2 + extra) -> prediction (B, 3, R), z (B, state)."""
        B, L = frames.shape[:2]
        codes = self.encoder(frames.reshape(B * L, *frames.shape[2:])).view(B, L, -1)  # (B, L, code)
        z = self.state(codes, inputs)
        return self.decode(z, frames[:, -1]), z

    def n_parameters(self) -> int:
        return sum(p.numel() for p in self.parameters())


__all__ = ["ModelConfig", "PredictiveModel", "Encoder", "Decoder", "WarpDecoder", "warp_image", "TARGETS", "DECODERS",
           "WARP_RANGE"]
