"""The two networks, in plain torch (no torchvision).

``SegNet``: a compact U-Net on RGB, depth and height above the table (stride-2 stem, three more levels, and
a thin full-resolution branch so knives and forks a few pixels wide keep
their own masks).  Three output maps per image pixel (bottom-up instance coding in the spirit
of Panoptic-DeepLab, without its centre heatmap): the foreground logit and the
(dy, dx) offset in pixels from the pixel to its instance's centre.

``AttrNet``: a ResNet-34 (BasicBlocks 3-4-6-3, the torchvision layout) on a
6-channel input (the masked object crop stacked with the whole image), with
``width`` channels in its first stage (64 is the original network; the
small configuration uses fewer), a 3x3 stride-2 stem and max-pool (stride 4 like
the original's 7x7 stem), a feature vector of mask geometry joined after pooling, one
classification head per attribute and a 2-d head for the position residual.
"""
from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

from .labels import ATTRS


def _cbr(cin: int, cout: int, stride: int = 1) -> nn.Sequential:
    return nn.Sequential(nn.Conv2d(cin, cout, 3, stride, 1, bias=False), nn.BatchNorm2d(cout),
                         nn.ReLU(inplace=True))


class SegNet(nn.Module):
    def __init__(self, width: int = 16, in_ch: int = 5):
        super().__init__()
        w = (width, width * 2, width * 4, width * 6)
        self.stem = nn.Sequential(_cbr(in_ch, w[0], 2), _cbr(w[0], w[0]))
        self.down = nn.ModuleList([nn.Sequential(_cbr(w[i], w[i + 1], 2), _cbr(w[i + 1], w[i + 1]))
                                   for i in range(3)])
        self.up = nn.ModuleList([nn.Sequential(_cbr(w[i + 1] + w[i], w[i]), _cbr(w[i], w[i]))
                                 for i in reversed(range(3))])
        half = max(w[0] // 2, 4)
        self.full = _cbr(in_ch, half)
        self.last = _cbr(w[0] + half, half)
        self.head = nn.Conv2d(half, 3, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        skips = [self.stem(x)]
        for d in self.down:
            skips.append(d(skips[-1]))
        y = skips.pop()
        for u in self.up:
            s = skips.pop()
            y = F.interpolate(y, size=s.shape[-2:], mode="nearest")
            y = u(torch.cat([y, s], 1))
        y = F.interpolate(y, size=x.shape[-2:], mode="nearest")
        return self.head(self.last(torch.cat([y, self.full(x)], 1)))


class Block(nn.Module):
    """ResNet BasicBlock."""

    def __init__(self, cin: int, cout: int, stride: int):
        super().__init__()
        self.c1 = nn.Conv2d(cin, cout, 3, stride, 1, bias=False)
        self.b1 = nn.BatchNorm2d(cout)
        self.c2 = nn.Conv2d(cout, cout, 3, 1, 1, bias=False)
        self.b2 = nn.BatchNorm2d(cout)
        self.short = None
        if stride != 1 or cin != cout:
            self.short = nn.Sequential(nn.Conv2d(cin, cout, 1, stride, bias=False), nn.BatchNorm2d(cout))

    def forward(self, x):
        y = F.relu(self.b1(self.c1(x)), inplace=True)
        y = self.b2(self.c2(y))
        return F.relu(y + (x if self.short is None else self.short(x)), inplace=True)


RESNET34 = (3, 4, 6, 3)


class AttrNet(nn.Module):
    def __init__(self, n_classes: dict, width: int = 64, in_ch: int = 6, n_feats: int = 8,
                 blocks: tuple = RESNET34):
        super().__init__()
        self.stem = nn.Sequential(_cbr(in_ch, width, 2), nn.MaxPool2d(3, 2, 1))
        layers, cin = [], width
        for stage, n in enumerate(blocks):
            cout = width * 2 ** stage
            for b in range(n):
                layers.append(Block(cin, cout, 2 if (b == 0 and stage > 0) else 1))
                cin = cout
        self.body = nn.Sequential(*layers)
        self.fuse = nn.Sequential(nn.Linear(cin + n_feats, 256), nn.ReLU(inplace=True))
        self.heads = nn.ModuleDict({a: nn.Linear(256, n_classes[a]) for a in ATTRS})
        self.pos = nn.Linear(256, 2)

    def forward(self, x: torch.Tensor, feats: torch.Tensor) -> dict:
        z = self.body(self.stem(x)).mean((2, 3))
        h = self.fuse(torch.cat([z, feats], 1))
        out = {a: head(h) for a, head in self.heads.items()}
        out["pos"] = self.pos(h) * 0.05  # metres; residual to the geometric estimate
        return out


def n_conv_layers(net: AttrNet) -> int:
    """Weighted layers on the main path (33 convs + the classifier = 34 for ResNet-34)."""
    convs = sum(1 for m in net.body.modules() if isinstance(m, nn.Conv2d) and m.kernel_size == (3, 3))
    return convs + 1 + 1


def crops_float(c: torch.Tensor) -> torch.Tensor:
    """uint8 crops as the network reads them: [0, 255] -> [-0.5, 0.5]."""
    return c.float().div_(255.0).sub_(0.5)


@torch.no_grad()
def predict_attrs(net, crops: torch.Tensor, feats: torch.Tensor, bs: int = 256) -> dict:
    """The attribute network's class per attribute (argmax) and position residual, in batches of ``bs``."""
    net.eval()
    outs = [net(crops_float(crops[i:i + bs]), feats[i:i + bs]) for i in range(0, len(crops), bs)]
    pred = {a: torch.cat([o[a] for o in outs]).argmax(1).numpy() for a in ATTRS}
    pred["pos"] = torch.cat([o["pos"] for o in outs]).numpy()
    return pred
