"""Cross-attribute attention (AtRL's encoder; AtHRL's; the first option of AeHRL): HCA without A_pre."""

from __future__ import annotations

from aehrl_core.models.encoders.hca import HCAEncoder


class CrossAttentionEncoder(HCAEncoder):
    """Q from the target attribute, K and V from the fused tokens; no action embedding.

    Shapes: x[a] (B, n_a, d) -> EncoderOut(c[a] (B, n_a, d), c_w (B, d)).
    """

    uses_predecessors = False
    action_value = False
