"""Hierarchical cross-attribute attention (paper Sec. III-C, docs/model.md §6.2).

For each target attribute t (humans, robots, tasks) of an option:
``Q = x_t W_Q``, ``K = x_f W_K``, ``V = concat_features(x_f W_Vf, A_pre W_Ve)`` with
``x_f = concat(x_hf, x_rc, x_ts)`` (F = k + i + j tokens), multi-head scaled dot-product
attention, heads concatenated and projected back to ``d``, then ``c_t = LayerNorm(FFN(attn) + x_t)``.
Separate weights per target attribute and per option.

The projection of ``[Vf_1, Ve_1, ..., Vf_H, Ve_H]`` is computed as ``proj_f(attn Vf) + proj_e(attn Ve)``:
the same linear map with its weight split into the rows that read each Value part. So with
``W_Ve = 0`` (or no ``A_pre``) HCA computes exactly what cross-attribute attention computes from
the same weights -- the ablation AtHRL differs from AeHRL only by ``A_pre``.

Two extensions (docs/model.md §6.2 and §8), on by default and off under a hierarchy's ``paper: true``:
``pre_norm`` layer-normalises the tokens before the Q/K/V projections (the recurrent embedding's
tokens differ across entities by a few hundredths, too little for the softmax to choose), and
``action_keys`` adds ``A_pre W_Ke`` to the Keys, so a token can find the rows upper decisions tie to it.
``tied_init`` starts ``W_K`` equal to ``W_Q`` (orthogonal, scaled): each token then attends mostly to
itself (measured on setting (a): self-weight 0.43 instead of 1/62, entropy 0.79 of ``log F``), so its
own ``A_pre`` row -- a human's committed hours, a task's image quality -- reaches it from the start
instead of as a 1/F share of a common mean; training moves the attention from there. ``log_scale`` multiplies
the logits by ``log F / log 64`` (log-n scaled attention): with it a row's entropy as a share of ``log F`` does not
spread as the team grows, so one model trained across team sizes attends alike at each.
"""

from __future__ import annotations

import math

import torch
from pydantic import Field
from torch import nn

from aehrl_core.domain.base import StrictModel
from aehrl_core.models.batch import ATTRIBUTES
from aehrl_core.models.encoders import EncoderOut, mean_pool
from aehrl_core.models.shapes import check


class AttentionConfig(StrictModel):
    heads: int = Field(2, ge=1, le=64)
    head_dim: int | None = Field(None, ge=1, le=1024)  #: per-head width of Q/K and of each Value part; d/heads
    ffn_mult: int = Field(2, ge=1, le=16)  #: hidden width of the FFN, in units of d
    pre_norm: bool = True  #: LayerNorm on the tokens before the Q/K/V projections
    tied_init: float | None = Field(None, gt=0, le=100)  #: W_K starts as W_Q, both orthogonal x this (None: default)
    action_keys: bool = True  #: A_pre enters the Keys too (HCA only)
    #: blocks stacked per attribute: layer ``l + 1`` reads layer ``l``'s tokens, every layer the same ``A_pre``
    #: (a whole-plan model attends twice, docs/model.md §6.7); the attention returned is the last layer's
    layers: int = Field(1, ge=1, le=8)
    #: the logits times ``log F / log 64`` (1 at 64 tokens, about setting (a)'s 62): log-n scaled attention, which
    #: keeps a row's entropy from spreading as the tokens grow, so that one model attends alike at every team size
    log_scale: bool = False


#: the token count at which :attr:`AttentionConfig.log_scale` multiplies the logits by one
LOG_SCALE_TOKENS = 64


class AttributeAttention(nn.Module):
    """One target attribute's (H)CA block.

    Shapes: x_t (B, n, d), x_f (B, F, d), a_pre (B, F, d) or None -> c_t (B, n, d), weights (B, H, n, F).
    """

    def __init__(self, d: int, config: AttentionConfig, *, action_value: bool) -> None:
        super().__init__()
        self.d, self.h = d, config.heads
        self.dk = config.head_dim or max(1, d // config.heads)
        hd = self.h * self.dk
        self.w_q = nn.Linear(d, hd, bias=False)
        self.w_k = nn.Linear(d, hd, bias=False)
        self.w_vf = nn.Linear(d, hd, bias=False)
        self.proj_f = nn.Linear(hd, d)
        self.w_ve = nn.Linear(d, hd, bias=False) if action_value else None
        self.proj_e = nn.Linear(hd, d, bias=False) if action_value else None
        self.w_ke = nn.Linear(d, hd, bias=False) if action_value and config.action_keys else None
        self.ffn = nn.Sequential(nn.Linear(d, config.ffn_mult * d), nn.ReLU(), nn.Linear(config.ffn_mult * d, d))
        self.norm = nn.LayerNorm(d)
        self.log_scale = config.log_scale
        self.norm_q = nn.LayerNorm(d) if config.pre_norm else None
        self.norm_kv = nn.LayerNorm(d) if config.pre_norm else None
        if config.tied_init is not None:  # every token starts out attending mostly to itself
            with torch.no_grad():
                nn.init.orthogonal_(self.w_q.weight, gain=config.tied_init)
                self.w_k.weight.copy_(self.w_q.weight)

    def _heads(self, t: torch.Tensor) -> torch.Tensor:
        b, n, _ = t.shape
        return t.view(b, n, self.h, self.dk).transpose(1, 2)  # (B, H, n, dk)

    def _merge(self, t: torch.Tensor) -> torch.Tensor:
        b, _, n, _ = t.shape
        return t.transpose(1, 2).reshape(b, n, self.h * self.dk)

    def forward(self, x_t: torch.Tensor, x_f: torch.Tensor, a_pre: torch.Tensor | None
                ) -> tuple[torch.Tensor, torch.Tensor]:
        b, n, d = x_t.shape
        f = x_f.shape[1]
        check(x_f, b, f, d, name="x_f")
        use_pre = a_pre is not None and self.w_ve is not None
        if use_pre:
            check(a_pre, b, f, d, name="a_pre")
        x_q = self.norm_q(x_t) if self.norm_q is not None else x_t
        x_kv = self.norm_kv(x_f) if self.norm_kv is not None else x_f
        keys = self.w_k(x_kv)
        if use_pre and self.w_ke is not None:
            keys = keys + self.w_ke(a_pre)
        q, k = self._heads(self.w_q(x_q)), self._heads(keys)
        scale = 1.0 / math.sqrt(self.dk)
        if self.log_scale:
            scale *= math.log(f) / math.log(LOG_SCALE_TOKENS)
        weights = torch.softmax(q @ k.transpose(-1, -2) * scale, dim=-1)  # (B, H, n, F)
        out = self.proj_f(self._merge(weights @ self._heads(self.w_vf(x_kv))))
        if use_pre:
            out = out + self.proj_e(self._merge(weights @ self._heads(self.w_ve(a_pre))))
        c_t = self.norm(self.ffn(out) + x_t)
        return check(c_t, b, n, d, name="c_t"), weights


class HCAEncoder(nn.Module):
    """The AeHRL encoder: one HCA block per target attribute, A_pre in the Value.

    Shapes: x[a] (B, n_a, d), a_pre (B, F, d) -> EncoderOut(c[a] (B, n_a, d), c_w (B, d)).
    """

    Config = AttentionConfig
    uses_predecessors = True
    action_value = True

    def __init__(self, d: int, config: AttentionConfig | None = None) -> None:
        super().__init__()
        config = config or AttentionConfig()
        self.blocks = nn.ModuleDict({a: AttributeAttention(d, config, action_value=self.action_value)
                                     for a in ATTRIBUTES})
        self.more = nn.ModuleList([nn.ModuleDict({a: AttributeAttention(d, config, action_value=self.action_value)
                                                  for a in ATTRIBUTES}) for _ in range(config.layers - 1)])

    def forward(self, x: dict[str, torch.Tensor], a_pre: torch.Tensor | None = None, *,
                return_attention: bool = False) -> EncoderOut:
        c, attention = x, {}
        for blocks in [self.blocks, *self.more]:
            x_f = torch.cat([c[a] for a in ATTRIBUTES], dim=1)
            out = {}
            for a in ATTRIBUTES:
                out[a], attention[a] = blocks[a](c[a], x_f, a_pre)
            c = out
        return EncoderOut(c=c, c_w=mean_pool(c), attention=attention if return_attention else None)
