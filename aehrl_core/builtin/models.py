"""Built-in encoders and intra-option policies (the AeHRL networks)."""

from __future__ import annotations

from aehrl_core.markers import hookimpl


@hookimpl
def aehrl_register_encoders(registry) -> None:
    # defers torch: every plugin manager registers the built-ins, and most never build a network
    from aehrl_core.models.encoders.cross_attention import CrossAttentionEncoder  # (defers torch)
    from aehrl_core.models.encoders.hca import HCAEncoder  # (defers torch)
    from aehrl_core.models.encoders.pooling import PoolingEncoder  # (defers torch)

    registry.add("hca", HCAEncoder)
    registry.add("cross_attention", CrossAttentionEncoder)
    registry.add("none", PoolingEncoder)


@hookimpl
def aehrl_register_policies(registry) -> None:
    from aehrl_core.models.policies.gru import GRUPolicy  # defers torch: see aehrl_register_encoders
    from aehrl_core.models.policies.nar import NARPolicy  # (defers torch)

    registry.add("gru", GRUPolicy)
    registry.add("nar", NARPolicy)
