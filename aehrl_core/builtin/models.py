"""Built-in encoders and intra-option policies (the AeHRL networks)."""

from __future__ import annotations

from aehrl_core.markers import hookimpl


@hookimpl
def aehrl_register_encoders(registry) -> None:
    from aehrl_core.models.encoders.cross_attention import CrossAttentionEncoder
    from aehrl_core.models.encoders.hca import HCAEncoder
    from aehrl_core.models.encoders.pooling import PoolingEncoder

    registry.add("hca", HCAEncoder)
    registry.add("cross_attention", CrossAttentionEncoder)
    registry.add("none", PoolingEncoder)


@hookimpl
def aehrl_register_policies(registry) -> None:
    from aehrl_core.models.policy import GRUPolicy

    registry.add("gru", GRUPolicy)
