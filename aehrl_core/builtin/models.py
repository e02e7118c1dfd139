"""Built-in encoders and intra-option policies (the AeHRL networks).

Every plugin manager registers these hooks and most never build a network, so each hook imports its torch modules
when it is called, not here.
"""

from __future__ import annotations

from aehrl_core.markers import hookimpl


@hookimpl
def aehrl_register_encoders(registry) -> None:
    from aehrl_core.models.encoders import cross_attention, hca, pooling  # defers torch: see the module

    registry.add("hca", hca.HCAEncoder)
    registry.add("cross_attention", cross_attention.CrossAttentionEncoder)
    registry.add("none", pooling.PoolingEncoder)


@hookimpl
def aehrl_register_policies(registry) -> None:
    from aehrl_core.models.policies import gru, nar  # defers torch: see the module

    registry.add("gru", gru.GRUPolicy)
    registry.add("nar", nar.NARPolicy)
